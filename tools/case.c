/* case.c -- INI case files (inih): library parameters and runner keys. */
#include "case.h"

#include "tool.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* ---- runner keys ---- */
typedef struct opt_def {
    const char *name;
    size_t offset;
    double def, min, max;
    const char *help;
} opt_def;

static const opt_def opt_defs[] = {
    {"t_star_end", offsetof(run_opts, t_star_end), 4.0, 0.0, 1e6,
     "stop at this dimensionless time t* = t |U1-U2| / H"},
    {"snapshot_every", offsetof(run_opts, snapshot_every), 0.5, 0.0, 1e6,
     "snapshot cadence in t* (0: first and last state only)"},
};
#define NOPT (sizeof opt_defs / sizeof opt_defs[0])

void run_opts_defaults(run_opts *o)
{
    for (size_t k = 0; k < NOPT; k++)
        *(double *)((char *)o + opt_defs[k].offset) = opt_defs[k].def;
}

void run_opts_help(FILE *f)
{
    for (size_t k = 0; k < NOPT; k++)
        fprintf(f, "  %-16s %s (default %g, range [%g, %g])\n", opt_defs[k].name,
                opt_defs[k].help, opt_defs[k].def, opt_defs[k].min, opt_defs[k].max);
}

/* ---- case files ---- */
typedef struct entry {
    char key[64];
    char value[256];
    int line;          /* 0 for --set */
} entry;

typedef struct parse_ctx {
    entry *e;
    int n, cap;
    int line;          /* current line, counted by the reader */
    int bad_section;   /* line of the first key inside a [section] */
    char section[64], section_key[64];
} parse_ctx;

static char *counting_reader(char *str, int num, void *stream)
{
    parse_ctx *c = ((void **)stream)[1];
    char *r = fgets(str, num, ((void **)stream)[0]);
    if (r)
        c->line++;
    return r;
}

static int add_entry(parse_ctx *c, const char *key, const char *value, int line)
{
    if (c->n == c->cap) {
        int cap = c->cap ? 2 * c->cap : 32;
        entry *e = realloc(c->e, (size_t)cap * sizeof *e);
        if (!e)
            return -1;
        c->e = e, c->cap = cap;
    }
    entry *e = &c->e[c->n++];
    snprintf(e->key, sizeof e->key, "%s", key);
    snprintf(e->value, sizeof e->value, "%s", value);
    e->line = line;
    return 0;
}

static int case_handler(void *user, const char *section, const char *name, const char *value)
{
    parse_ctx *c = user;
    if (section && *section) {
        if (!c->bad_section) {
            c->bad_section = c->line;
            snprintf(c->section, sizeof c->section, "%s", section);
            snprintf(c->section_key, sizeof c->section_key, "%s", name);
        }
        return 1;
    }
    return add_entry(c, name, value, c->line) == 0;
}

/* Edit distance, for "did you mean". */
static int distance(const char *a, const char *b)
{
    int la = (int)strlen(a), lb = (int)strlen(b);
    if (la > 63 || lb > 63)
        return 99;
    int d[64][64];
    for (int i = 0; i <= la; i++)
        d[i][0] = i;
    for (int j = 0; j <= lb; j++)
        d[0][j] = j;
    for (int i = 1; i <= la; i++)
        for (int j = 1; j <= lb; j++) {
            int s = d[i - 1][j - 1] + (a[i - 1] != b[j - 1]);
            int x = d[i - 1][j] + 1, y = d[i][j - 1] + 1;
            d[i][j] = s < x ? (s < y ? s : y) : (x < y ? x : y);
        }
    return d[la][lb];
}

static const char *suggest(const char *key)
{
    const char *best = NULL;
    int bd = 3;
    for (int p = 0; p < khsph_param_count(); p++) {
        int d = distance(key, khsph_param_name((khsph_param)p));
        if (d < bd)
            bd = d, best = khsph_param_name((khsph_param)p);
    }
    for (size_t k = 0; k < NOPT; k++) {
        int d = distance(key, opt_defs[k].name);
        if (d < bd)
            bd = d, best = opt_defs[k].name;
    }
    return best;
}

static void where(char *buf, size_t len, const char *path, const entry *e)
{
    if (e->line > 0)
        snprintf(buf, len, "%s:%d", path ? path : "?", e->line);
    else
        snprintf(buf, len, "--set");
}

static int apply_entry(const entry *e, const char *path, khsph_system *sys, run_opts *o,
                       char *err, size_t errlen)
{
    char at[300];
    where(at, sizeof at, path, e);
    for (size_t k = 0; k < NOPT; k++) {
        if (strcmp(e->key, opt_defs[k].name) != 0)
            continue;
        double v;
        if (parse_double(e->value, &v) != 0) {
            tool_error(err, errlen, "%s: key '%s': '%s' is not a number; allowed range [%g, %g]", at,
                    e->key, e->value, opt_defs[k].min, opt_defs[k].max);
            return EXIT_BAD_INPUT;
        }
        if (v < opt_defs[k].min || v > opt_defs[k].max) {
            tool_error(err, errlen, "%s: key '%s': %s is out of range; allowed range [%g, %g]", at,
                    e->key, e->value, opt_defs[k].min, opt_defs[k].max);
            return EXIT_BAD_INPUT;
        }
        *(double *)((char *)o + opt_defs[k].offset) = v;
        return 0;
    }
    khsph_param p;
    if (khsph_param_lookup(e->key, &p) != KHSPH_OK) {
        const char *s = suggest(e->key);
        tool_error(err, errlen, "%s: unknown key '%s'%s%s%s (allowed: library parameters, see "
                             "khsph-run --help, and the runner keys)",
                at, e->key, s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
        return EXIT_BAD_INPUT;
    }
    int rc = khsph_set_text(sys, e->key, e->value);
    if (rc != KHSPH_OK) {
        tool_error(err, errlen, "%s: key '%s': %s", at, e->key, khsph_errmsg(sys));
        return EXIT_BAD_INPUT;
    }
    return 0;
}

int case_load(const char *path, khsph_system *sys, run_opts *o, char *const *sets, int nsets,
              char *err, size_t errlen)
{
    parse_ctx c = {0};
    int rc = 0;
    if (path) {
        struct stat st;
        if (stat(path, &st) == 0 && S_ISDIR(st.st_mode)) {
            tool_error(err, errlen, "%s: is a folder, not a case file", path);
            return EXIT_BAD_INPUT;
        }
        FILE *f = fopen(path, "r");
        if (!f) {
            tool_error(err, errlen, "%s: cannot open case file: %s", path, strerror(errno));
            return EXIT_BAD_INPUT;
        }
        void *stream[2] = {f, &c};
        int bad = ini_parse_stream(counting_reader, stream, case_handler, &c);
        if (bad == 0 && ferror(f))
            bad = -1;
        fclose(f);
        if (bad != 0) {
            if (bad < 0)
                tool_error(err, errlen, "%s: cannot read case file", path);
            else
                tool_error(err, errlen, "%s:%d: malformed line (expected 'key = value', at most "
                                     "%d characters)", path, bad, INI_MAX_LINE - 2);
            rc = EXIT_BAD_INPUT;
        } else if (c.bad_section) {
            tool_error(err, errlen, "%s:%d: key '%s' is inside section [%s]; case files use no "
                                 "sections, write plain 'key = value' lines", path, c.bad_section,
                    c.section_key, c.section);
            rc = EXIT_BAD_INPUT;
        }
        for (int i = 0; rc == 0 && i < c.n; i++)
            for (int j = 0; j < i; j++)
                if (strcmp(c.e[i].key, c.e[j].key) == 0) {
                    tool_error(err, errlen, "%s:%d: duplicate key '%s' (first set on line %d)", path,
                            c.e[i].line, c.e[i].key, c.e[j].line);
                    rc = EXIT_BAD_INPUT;
                    break;
                }
    }
    int nfile = c.n;
    for (int k = 0; rc == 0 && k < nsets; k++) {
        const char *eq = strchr(sets[k], '=');
        if (!eq || eq == sets[k] || (size_t)(eq - sets[k]) >= sizeof c.e[0].key) {
            tool_error(err, errlen, "--set: expected key=value, got '%s'", sets[k]);
            rc = EXIT_BAD_INPUT;
            break;
        }
        char key[64];
        memcpy(key, sets[k], (size_t)(eq - sets[k]));
        key[eq - sets[k]] = '\0';
        /* an override replaces the file's entry in place, keeping its order */
        int found = 0;
        for (int i = 0; i < nfile; i++)
            if (strcmp(c.e[i].key, key) == 0) {
                snprintf(c.e[i].value, sizeof c.e[i].value, "%s", eq + 1);
                c.e[i].line = 0;
                found = 1;
            }
        if (!found && add_entry(&c, key, eq + 1, 0) != 0) {
            tool_error(err, errlen, "out of memory");
            rc = EXIT_BAD_INPUT;
        }
    }
    /* ri_carrier decides which of richardson/gravity/sigma may be set: first */
    for (int pass = 0; pass < 2 && rc == 0; pass++)
        for (int i = 0; i < c.n && rc == 0; i++)
            if ((strcmp(c.e[i].key, "ri_carrier") == 0) == (pass == 0))
                rc = apply_entry(&c.e[i], path, sys, o, err, errlen);
    free(c.e);
    return rc;
}
