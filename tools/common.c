/* common.c -- helpers shared by the khsph tools. */
#include "common.h"

#include <errno.h>
#include <fcntl.h>
#include <ini.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static void fmt_err(char *err, size_t len, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

static void fmt_err(char *err, size_t len, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, len, fmt, ap);
    va_end(ap);
}

int parse_double(const char *s, double *v)
{
    char *end = NULL;
    while (*s == ' ' || *s == '\t')
        s++;
    if (!*s)
        return -1;
    errno = 0;
    double d = strtod(s, &end);
    while (end && (*end == ' ' || *end == '\t' || *end == '\r' || *end == '\n'))
        end++;
    if (end == s || *end != '\0' || errno == ERANGE || !isfinite(d))
        return -1;
    *v = d;
    return 0;
}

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
    {"stop_amplitude", offsetof(run_opts, stop_amplitude), 0.0, 0.0, 1.0,
     "stop once the amplitude exceeds this fraction of H (0: off)"},
    {"stop_saturated", offsetof(run_opts, stop_saturated), 0.0, 0.0, 0.99,
     "stop once the amplitude, past the fit window's top (fit_hi) and twice its start, has "
     "fallen this fraction below its peak: the growth is over and measured (0: off)"},
    {"sample_every", offsetof(run_opts, sample_every), 5, 1, 1e6,
     "steps between rows of amplitude.csv (integer)"},
    {"fit_hi", offsetof(run_opts, fit_hi), 0.05, 1e-6, 1.0,
     "top of the growth-rate fit window, fraction of H"},
    {"eq22_level", offsetof(run_opts, eq22_level), 0.1, 1e-6, 1.0,
     "amplitude (fraction of H) at which the paper's eq. 22 is evaluated"},
    {"fit_roughness", offsetof(run_opts, fit_roughness), 0.0, 0.0, 10.0,
     "the growth fits end before the first sample whose interface roughness (grid-scale "
     "modes, diagnostic 'roughness') exceeds this many dx (0: off)"},
    {"stop_roughness", offsetof(run_opts, stop_roughness), 0.0, 0.0, 10.0,
     "stop once the interface roughness exceeds this many dx (0: off)"},
};
#define NOPT (sizeof opt_defs / sizeof opt_defs[0])

static const char *const scheme_names[] = {"paper", "eigenmode", "flow"};

const char *run_scheme_name(int scheme)
{
    return scheme >= 0 && scheme < 3 ? scheme_names[scheme] : "?";
}

void run_opts_defaults(run_opts *o)
{
    for (size_t k = 0; k < NOPT; k++)
        *(double *)((char *)o + opt_defs[k].offset) = opt_defs[k].def;
    o->scheme = RUN_SCHEME_PAPER;
}

void run_opts_help(FILE *f)
{
    for (size_t k = 0; k < NOPT; k++)
        fprintf(f, "  %-16s %s (default %g, range [%g, %g])\n", opt_defs[k].name,
                opt_defs[k].help, opt_defs[k].def, opt_defs[k].min, opt_defs[k].max);
    fprintf(f, "  %-16s preset: paper (the library's defaults, cosh fit), eigenmode (seed =\n"
               "  %-16s eigenmode, zeta0 = max(0.01, 1.2/nx), fit_hi = min(3 zeta0, 0.05),\n"
               "  %-16s exponential fit) or flow (seed = flow, zeta0 = 0.01, fit_hi =\n"
               "  %-16s 2 zeta0, fit_roughness = 0.001, signed sinh fit from 0.2 zeta0,\n"
               "  %-16s hydrostatic_compression = max_density_deviation / 2,\n"
               "  %-16s background_pressure_rule = positive, background_pressure = 0\n"
               "  %-16s unless the case sets either, hydrostatic_reference = light,\n"
               "  %-16s alpha = 0); keys the case sets itself win (default paper)\n",
            "scheme", "", "", "", "", "", "", "");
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

/* One of the flow preset's settings; EXIT_BAD_INPUT with the library's
 * message if the library refuses it. */
static int flow_set(khsph_system *sys, khsph_param p, double v, const char *path, char *err,
                    size_t errlen)
{
    if (khsph_set(sys, p, v) == KHSPH_OK)
        return 0;
    fmt_err(err, errlen, "%s: scheme flow: %s", path, khsph_errmsg(sys));
    return EXIT_BAD_INPUT;
}

/* Whether the case (file or --set) gives this key. */
static int has_key(const parse_ctx *c, const char *key)
{
    for (int i = 0; i < c->n; i++)
        if (strcmp(c->e[i].key, key) == 0)
            return 1;
    return 0;
}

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
    if (strcmp(e->key, "scheme") == 0) {
        for (int k = 0; k < 3; k++)
            if (strcmp(e->value, scheme_names[k]) == 0) {
                o->scheme = k;
                return 0;
            }
        fmt_err(err, errlen, "%s: key 'scheme': '%s' is not a preset; allowed: paper, eigenmode, flow",
                at, e->value);
        return EXIT_BAD_INPUT;
    }
    for (size_t k = 0; k < NOPT; k++) {
        if (strcmp(e->key, opt_defs[k].name) != 0)
            continue;
        double v;
        if (parse_double(e->value, &v) != 0) {
            fmt_err(err, errlen, "%s: key '%s': '%s' is not a number; allowed range [%g, %g]", at,
                    e->key, e->value, opt_defs[k].min, opt_defs[k].max);
            return EXIT_BAD_INPUT;
        }
        if (v < opt_defs[k].min || v > opt_defs[k].max ||
            (strcmp(e->key, "sample_every") == 0 && v != floor(v))) {
            fmt_err(err, errlen, "%s: key '%s': %s is out of range; allowed range [%g, %g]%s", at,
                    e->key, e->value, opt_defs[k].min, opt_defs[k].max,
                    strcmp(e->key, "sample_every") == 0 ? ", integer" : "");
            return EXIT_BAD_INPUT;
        }
        *(double *)((char *)o + opt_defs[k].offset) = v;
        return 0;
    }
    khsph_param p;
    if (khsph_param_lookup(e->key, &p) != KHSPH_OK) {
        const char *s = suggest(e->key);
        fmt_err(err, errlen, "%s: unknown key '%s'%s%s%s (allowed: library parameters, see "
                             "khsph-run --help, and the runner keys)",
                at, e->key, s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
        return EXIT_BAD_INPUT;
    }
    int rc = khsph_set_text(sys, e->key, e->value);
    if (rc != KHSPH_OK) {
        fmt_err(err, errlen, "%s: key '%s': %s", at, e->key, khsph_errmsg(sys));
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
        FILE *f = fopen(path, "r");
        if (!f) {
            fmt_err(err, errlen, "%s: cannot open case file: %s", path, strerror(errno));
            return EXIT_BAD_INPUT;
        }
        void *stream[2] = {f, &c};
        int bad = ini_parse_stream(counting_reader, stream, case_handler, &c);
        fclose(f);
        if (bad != 0) {
            if (bad < 0)
                fmt_err(err, errlen, "%s: cannot read case file", path);
            else
                fmt_err(err, errlen, "%s:%d: malformed line (expected 'key = value', at most "
                                     "%d characters)", path, bad, INI_MAX_LINE - 2);
            rc = EXIT_BAD_INPUT;
        } else if (c.bad_section) {
            fmt_err(err, errlen, "%s:%d: key '%s' is inside section [%s]; case files use no "
                                 "sections, write plain 'key = value' lines", path, c.bad_section,
                    c.section_key, c.section);
            rc = EXIT_BAD_INPUT;
        }
        for (int i = 0; rc == 0 && i < c.n; i++)
            for (int j = 0; j < i; j++)
                if (strcmp(c.e[i].key, c.e[j].key) == 0) {
                    fmt_err(err, errlen, "%s:%d: duplicate key '%s' (first set on line %d)", path,
                            c.e[i].line, c.e[i].key, c.e[j].line);
                    rc = EXIT_BAD_INPUT;
                    break;
                }
    }
    int nfile = c.n;
    for (int k = 0; rc == 0 && k < nsets; k++) {
        const char *eq = strchr(sets[k], '=');
        if (!eq || eq == sets[k] || (size_t)(eq - sets[k]) >= sizeof c.e[0].key) {
            fmt_err(err, errlen, "--set: expected key=value, got '%s'", sets[k]);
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
            fmt_err(err, errlen, "out of memory");
            rc = EXIT_BAD_INPUT;
        }
    }
    /* ri_carrier decides which of richardson/gravity/sigma may be set: first */
    for (int pass = 0; pass < 2 && rc == 0; pass++)
        for (int i = 0; i < c.n && rc == 0; i++)
            if ((strcmp(c.e[i].key, "ri_carrier") == 0) == (pass == 0))
                rc = apply_entry(&c.e[i], path, sys, o, err, errlen);
    if (rc == 0 && o->scheme != RUN_SCHEME_PAPER) {
        const int flow = o->scheme == RUN_SCHEME_FLOW;
        const int has_p0 = has_key(&c, "background_pressure") ||
                           has_key(&c, "background_pressure_rule");
        const int has_hc = has_key(&c, "hydrostatic_compression");
        const int has_ref = has_key(&c, "hydrostatic_reference");
        const int has_alpha = has_key(&c, "alpha");
        const int has_seed = has_key(&c, "seed"), has_zeta = has_key(&c, "zeta0");
        const int has_fit = has_key(&c, "fit_hi"), has_rough = has_key(&c, "fit_roughness");
        double nx, z0;
        khsph_get(sys, KHSPH_P_NX, &nx);
        if (!has_seed)
            khsph_set(sys, KHSPH_P_SEED, flow ? KHSPH_SEED_FLOW : KHSPH_SEED_EIGENMODE);
        /* the flow seed's interface is flat: no lattice row to reach across */
        if (!has_zeta)
            khsph_set(sys, KHSPH_P_ZETA0, flow ? 0.01 : fmax(0.01, 1.2 / nx));
        khsph_get(sys, KHSPH_P_ZETA0, &z0);
        if (!has_fit)
            o->fit_hi = flow ? 2.0 * z0 : fmin(3.0 * z0, 0.05);
        if (flow && !has_rough)
            o->fit_roughness = 0.001;
        /* strong gravity would spend much of the density bound on the rest
         * state's compression (ratio 2 at Ri = 2: g H / (20 U)^2 = 8.4 %) */
        if (flow && !has_hc) {
            double bound, hmax;
            khsph_get(sys, KHSPH_P_MAX_DENSITY_DEVIATION, &bound);
            khsph_param_info(KHSPH_P_HYDROSTATIC_COMPRESSION, NULL, NULL, &hmax, NULL);
            rc = flow_set(sys, KHSPH_P_HYDROSTATIC_COMPRESSION, fmin(0.5 * bound, hmax), path,
                          err, errlen);
        }
        /* the pressure the pair force sees at the sheared interface costs
         * accuracy (G^2 rises with it): the least that keeps the force
         * pressure positive, unless the case sets p0 itself, and the light
         * fluid's head out of the pair force, so that it stays rho1 U^2 at
         * any g; and no artificial viscosity, which lowered G^2 on the
         * vortex sheet by 1.7 % of G0^2 and is not needed in the linear
         * window (docs/VALIDATION.md, "The third flow preset") */
        if (flow && !has_p0 && rc == 0) {
            rc = flow_set(sys, KHSPH_P_BACKGROUND_PRESSURE_RULE, KHSPH_PRESSURE_POSITIVE, path, err,
                          errlen);
            if (rc == 0)
                rc = flow_set(sys, KHSPH_P_BACKGROUND_PRESSURE, 0.0, path, err, errlen);
        }
        if (flow && !has_ref && rc == 0)
            rc = flow_set(sys, KHSPH_P_HYDROSTATIC_REFERENCE, KHSPH_REFERENCE_LIGHT, path, err,
                          errlen);
        if (flow && !has_alpha && rc == 0)
            rc = flow_set(sys, KHSPH_P_ALPHA, 0.0, path, err, errlen);
    }
    free(c.e);
    return rc;
}

/* ---- CSV ---- */
void csv_free(csv_table *t)
{
    for (int i = 0; i < t->ncol; i++)
        free(t->names[i]);
    for (int i = 0; i < t->nattr; i++)
        free(t->attr_names[i]);
    free(t->names);
    free(t->data);
    free(t->attr_names);
    free(t->attr_values);
    memset(t, 0, sizeof *t);
}

int csv_column(const csv_table *t, const char *name)
{
    for (int i = 0; i < t->ncol; i++)
        if (strcmp(t->names[i], name) == 0)
            return i;
    return -1;
}

int csv_attr(const csv_table *t, const char *name, double *v)
{
    for (int i = 0; i < t->nattr; i++)
        if (strcmp(t->attr_names[i], name) == 0) {
            *v = t->attr_values[i];
            return 0;
        }
    return -1;
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t')
        s++;
    char *e = s + strlen(s);
    while (e > s && (e[-1] == ' ' || e[-1] == '\t' || e[-1] == '\r' || e[-1] == '\n'))
        *--e = '\0';
    return s;
}

/* "# name = value" comment lines become attributes */
static int csv_comment(csv_table *t, char *line)
{
    char *eq = strchr(line, '=');
    if (!eq)
        return 0;
    *eq = '\0';
    char *name = trim(line + 1);
    double v;
    if (!*name || parse_double(trim(eq + 1), &v) != 0)
        return 0;
    char **an = realloc(t->attr_names, (size_t)(t->nattr + 1) * sizeof *an);
    if (!an)
        return -1;
    t->attr_names = an;
    double *av = realloc(t->attr_values, (size_t)(t->nattr + 1) * sizeof *av);
    if (!av)
        return -1;
    t->attr_values = av;
    t->attr_names[t->nattr] = strdup(name);
    t->attr_values[t->nattr++] = v;
    return 0;
}

int csv_read(const char *path, csv_table *t, char *err, size_t errlen)
{
    memset(t, 0, sizeof *t);
    FILE *f = fopen(path, "r");
    if (!f) {
        fmt_err(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return EXIT_BAD_INPUT;
    }
    char *line = NULL;
    size_t cap = 0, rowcap = 0;
    ssize_t len;
    int lineno = 0, rc = 0;
    while (rc == 0 && (len = getline(&line, &cap, f)) >= 0) {
        lineno++;
        int complete = len > 0 && line[len - 1] == '\n';
        char *s = trim(line);
        if (!*s)
            continue;
        if (*s == '#') {
            if (csv_comment(t, s) != 0) {
                fmt_err(err, errlen, "out of memory");
                rc = EXIT_BAD_INPUT;
            }
            continue;
        }
        if (t->ncol == 0) { /* header */
            for (char *tok = strtok(s, ","); tok; tok = strtok(NULL, ",")) {
                char **nn = realloc(t->names, (size_t)(t->ncol + 1) * sizeof *nn);
                if (!nn) {
                    rc = EXIT_BAD_INPUT;
                    break;
                }
                t->names = nn;
                t->names[t->ncol++] = strdup(trim(tok));
                double dummy;
                if (parse_double(t->names[t->ncol - 1], &dummy) == 0) {
                    fmt_err(err, errlen, "%s:%d: expected a header row of column names, got a "
                                         "number", path, lineno);
                    rc = EXIT_BAD_INPUT;
                    break;
                }
            }
            continue;
        }
        if (!complete && !feof(f)) {
            fmt_err(err, errlen, "%s:%d: line too long", path, lineno);
            rc = EXIT_BAD_INPUT;
            break;
        }
        if (t->nrow == rowcap) {
            rowcap = rowcap ? 2 * rowcap : 1024;
            double *d = realloc(t->data, rowcap * (size_t)t->ncol * sizeof *d);
            if (!d) {
                fmt_err(err, errlen, "out of memory");
                rc = EXIT_BAD_INPUT;
                break;
            }
            t->data = d;
        }
        int col = 0;
        char *p = s;
        for (;;) {
            char *comma = strchr(p, ',');
            if (comma)
                *comma = '\0';
            if (col >= t->ncol) {
                fmt_err(err, errlen, "%s:%d: more than the %d columns of the header", path,
                        lineno, t->ncol);
                rc = EXIT_BAD_INPUT;
                break;
            }
            double v;
            if (parse_double(trim(p), &v) != 0) {
                fmt_err(err, errlen, "%s:%d: column '%s': '%s' is not a finite number", path,
                        lineno, t->names[col], trim(p));
                rc = EXIT_BAD_INPUT;
                break;
            }
            t->data[t->nrow * (size_t)t->ncol + (size_t)col++] = v;
            if (!comma)
                break;
            p = comma + 1;
        }
        if (rc == 0 && col != t->ncol) {
            fmt_err(err, errlen, "%s:%d: %d of %d columns (truncated row?)", path, lineno, col,
                    t->ncol);
            rc = EXIT_BAD_INPUT;
        }
        if (rc == 0)
            t->nrow++;
        if (rc == 0 && !complete) /* a last line without newline is fine if whole */
            break;
    }
    free(line);
    if (rc == 0 && ferror(f)) {
        fmt_err(err, errlen, "%s: read error", path);
        rc = EXIT_BAD_INPUT;
    }
    fclose(f);
    if (rc == 0 && t->ncol == 0) {
        fmt_err(err, errlen, "%s: empty file (no header row)", path);
        rc = EXIT_BAD_INPUT;
    }
    if (rc == 0 && t->nrow == 0) {
        fmt_err(err, errlen, "%s: no data rows", path);
        rc = EXIT_BAD_INPUT;
    }
    if (rc)
        csv_free(t);
    return rc;
}

/* ---- files ---- */
int write_atomic(const char *path, int (*fill)(FILE *f, const void *ctx), const void *ctx,
                 char *err, size_t errlen)
{
    char tmp[4200];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    FILE *f = fopen(tmp, "w");
    if (!f) {
        fmt_err(err, errlen, "cannot create '%s': %s", tmp, strerror(errno));
        return -1;
    }
    int bad = fill(f, ctx) != 0;
    bad |= fflush(f) != 0;
    bad |= fsync(fileno(f)) != 0;
    int e = errno;
    bad |= fclose(f) != 0;
    if (bad) {
        unlink(tmp);
        fmt_err(err, errlen, "cannot write '%s': %s", tmp, strerror(e ? e : EIO));
        return -1;
    }
    if (rename(tmp, path) != 0) {
        e = errno;
        unlink(tmp);
        fmt_err(err, errlen, "cannot rename '%s' to '%s': %s", tmp, path, strerror(e));
        return -1;
    }
    return 0;
}

int ensure_dir(const char *path, char *err, size_t errlen)
{
    /* create the parents first, as mkdir -p */
    char parent[4096];
    snprintf(parent, sizeof parent, "%s", path);
    char *slash = strrchr(parent, '/');
    while (slash && slash > parent && slash[1] == '\0') { /* trailing slashes */
        *slash = '\0';
        slash = strrchr(parent, '/');
    }
    if (slash && slash > parent) {
        *slash = '\0';
        struct stat ps;
        if (stat(parent, &ps) != 0 && ensure_dir(parent, err, errlen) != 0)
            return -1;
    }
    struct stat st;
    if (stat(path, &st) == 0) {
        if (S_ISDIR(st.st_mode))
            return 0;
        fmt_err(err, errlen, "'%s' exists and is not a folder", path);
        return -1;
    }
    if (mkdir(path, 0777) != 0) {
        fmt_err(err, errlen, "cannot create folder '%s': %s", path, strerror(errno));
        return -1;
    }
    return 0;
}

void json_number(FILE *f, double v)
{
    if (isfinite(v))
        fprintf(f, "%.17g", v);
    else
        fputs("null", f);
}

void json_string(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        unsigned char ch = (unsigned char)*s;
        if (ch == '"' || ch == '\\')
            fprintf(f, "\\%c", ch);
        else if (ch < 0x20)
            fprintf(f, "\\u%04x", ch);
        else
            fputc(ch, f);
    }
    fputc('"', f);
}

/* ---- frames ---- */
void frame_opts_defaults(frame_opts *o)
{
    o->length = 1.0;
    o->height = 1.0;
    o->velocity = 0.5;
    o->time = NAN;
}

void frames_free(khsph_snapshot **f, size_t n)
{
    for (size_t i = 0; i < n; i++)
        khsph_snapshot_free(f[i]);
    free(f);
}

static int push_frame(khsph_snapshot ***list, size_t *n, khsph_snapshot *s)
{
    khsph_snapshot **l = realloc(*list, (*n + 1) * sizeof *l);
    if (!l)
        return -1;
    l[(*n)++] = s;
    *list = l;
    return 0;
}

int frames_from_csv(const csv_table *t, const char *path, const frame_opts *o,
                    khsph_snapshot ***out, size_t *nout, char *err, size_t errlen)
{
    int col[KHSPH_FIELD_COUNT_];
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++)
        col[f] = csv_column(t, khsph_field_name((khsph_field)f));
    int ct = csv_column(t, "t"), cts = csv_column(t, "tstar");
    for (int c = 0; c < t->ncol; c++) {
        khsph_field f;
        if (c != ct && c != cts && khsph_field_lookup(t->names[c], &f) != KHSPH_OK) {
            fmt_err(err, errlen, "%s: unknown column '%s' (allowed: x, y, vx, vy, density, "
                                 "pressure, mass, phase, id, t, tstar)", path, t->names[c]);
            return EXIT_BAD_INPUT;
        }
    }
    if (col[KHSPH_FIELD_X] < 0 || col[KHSPH_FIELD_Y] < 0 || col[KHSPH_FIELD_PHASE] < 0) {
        fmt_err(err, errlen, "%s: columns x, y and phase are required", path);
        return EXIT_BAD_INPUT;
    }
    double L = o->length, H = o->height, U = o->velocity, v;
    if (csv_attr(t, "length", &v) == 0)
        L = v;
    if (csv_attr(t, "height", &v) == 0)
        H = v;
    if (csv_attr(t, "velocity", &v) == 0)
        U = v;
    double file_ts = o->time;
    if (csv_attr(t, "tstar", &v) == 0)
        file_ts = v;
    else if (csv_attr(t, "t", &v) == 0)
        file_ts = v * 2.0 * U / H;
    size_t r0 = 0;
    double *buf = malloc(t->nrow * sizeof *buf);
    if (!buf) {
        fmt_err(err, errlen, "out of memory");
        return EXIT_BAD_INPUT;
    }
    int rc = 0;
    while (r0 < t->nrow && rc == 0) {
        /* a frame: the rows that share the time value of row r0 */
        size_t r1 = r0 + 1;
        int tc = cts >= 0 ? cts : ct;
        if (tc >= 0)
            while (r1 < t->nrow && t->data[r1 * t->ncol + tc] == t->data[r0 * t->ncol + tc])
                r1++;
        else
            r1 = t->nrow;
        double ts = tc < 0 ? file_ts
                  : cts >= 0 ? t->data[r0 * t->ncol + cts]
                             : t->data[r0 * t->ncol + ct] * 2.0 * U / H;
        if (isnan(ts))
            ts = 0.0;
        size_t n = r1 - r0;
        khsph_snapshot *s = NULL;
        if (khsph_snapshot_new(n, &s) != KHSPH_OK) {
            fmt_err(err, errlen, "out of memory");
            rc = EXIT_BAD_INPUT;
            break;
        }
        for (int f = 0; f < KHSPH_FIELD_COUNT_ && rc == 0; f++) {
            if (col[f] < 0)
                continue;
            for (size_t i = 0; i < n; i++)
                buf[i] = t->data[(r0 + i) * t->ncol + col[f]];
            if (khsph_snapshot_set_field(s, (khsph_field)f, buf) != KHSPH_OK) {
                size_t bad = 0;
                while (bad < n && (f != KHSPH_FIELD_PHASE || buf[bad] == 1.0 || buf[bad] == 2.0) &&
                       (f != KHSPH_FIELD_ID || buf[bad] == floor(buf[bad])))
                    bad++;
                fmt_err(err, errlen, "%s: data row %zu: %s = %g is invalid%s", path, r0 + bad + 1,
                        khsph_field_name((khsph_field)f), bad < n ? buf[bad] : NAN,
                        f == KHSPH_FIELD_PHASE ? " (phase must be 1 or 2)" : "");
                rc = EXIT_BAD_INPUT;
            }
        }
        const double *x, *y;
        khsph_snapshot_field(s, KHSPH_FIELD_X, &x);
        khsph_snapshot_field(s, KHSPH_FIELD_Y, &y);
        for (size_t i = 0; rc == 0 && i < n; i++)
            if (!(x[i] >= 0 && x[i] < L && y[i] >= 0 && y[i] <= H)) {
                fmt_err(err, errlen, "%s: data row %zu: particle (%g, %g) outside the box [0, %g) "
                                     "x [0, %g] (set --length/--height or '# length = ...')",
                        path, r0 + i + 1, x[i], y[i], L, H);
                rc = EXIT_BAD_INPUT;
            }
        khsph_snapshot_set_time(s, ts * H / (2.0 * U), ts, 0);
        khsph_snapshot_set_param(s, KHSPH_P_LENGTH, L);
        khsph_snapshot_set_param(s, KHSPH_P_HEIGHT, H);
        khsph_snapshot_set_param(s, KHSPH_P_VELOCITY, U);
        if (rc == 0 && push_frame(out, nout, s) != 0) {
            fmt_err(err, errlen, "out of memory");
            rc = EXIT_BAD_INPUT;
        }
        if (rc)
            khsph_snapshot_free(s);
        r0 = r1;
    }
    free(buf);
    return rc;
}

static int by_time(const void *a, const void *b)
{
    double ta, tb;
    khsph_snapshot_get_time(*(khsph_snapshot *const *)a, NULL, &ta, NULL);
    khsph_snapshot_get_time(*(khsph_snapshot *const *)b, NULL, &tb, NULL);
    return (ta > tb) - (ta < tb);
}

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

int frames_load(char *const *files, int nfiles, const frame_opts *o, khsph_snapshot ***out,
                size_t *nout, char *err, size_t errlen)
{
    *out = NULL;
    *nout = 0;
    int rc = 0;
    for (int k = 0; k < nfiles && rc == 0; k++) {
        if (ends_with(files[k], ".h5") || ends_with(files[k], ".hdf5")) {
            khsph_snapshot *s;
            char e2[700];
            if (khsph_snapshot_read(files[k], &s, e2, sizeof e2) != KHSPH_OK) {
                fmt_err(err, errlen, "%s", e2);
                rc = EXIT_BAD_INPUT;
            } else if (push_frame(out, nout, s) != 0) {
                khsph_snapshot_free(s);
                fmt_err(err, errlen, "out of memory");
                rc = EXIT_BAD_INPUT;
            }
        } else {
            csv_table t;
            rc = csv_read(files[k], &t, err, errlen);
            if (rc == 0) {
                rc = frames_from_csv(&t, files[k], o, out, nout, err, errlen);
                csv_free(&t);
            }
        }
    }
    if (rc) {
        frames_free(*out, *nout);
        *out = NULL;
        *nout = 0;
        return rc;
    }
    qsort(*out, *nout, sizeof **out, by_time);
    for (size_t i = 1; i < *nout; i++)
        if (by_time(&(*out)[i - 1], &(*out)[i]) == 0) {
            double ts;
            khsph_snapshot_get_time((*out)[i], NULL, &ts, NULL);
            fmt_err(err, errlen, "two frames at t* = %g: give each file a t or tstar column or a "
                                 "'# tstar = VALUE' line (or --time for a single file)", ts);
            frames_free(*out, *nout);
            *out = NULL;
            *nout = 0;
            return EXIT_BAD_INPUT;
        }
    return 0;
}
