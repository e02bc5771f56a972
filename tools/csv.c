/* csv.c -- a strict reader of CSV tables of numbers. */
#include "csv.h"

#include "tool.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/types.h>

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
        tool_error(err, errlen, "%s: cannot open: %s", path, strerror(errno));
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
                tool_error(err, errlen, "out of memory");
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
                    tool_error(err, errlen, "%s:%d: expected a header row of column names, got a "
                                         "number", path, lineno);
                    rc = EXIT_BAD_INPUT;
                    break;
                }
            }
            continue;
        }
        if (!complete && !feof(f)) {
            tool_error(err, errlen, "%s:%d: line too long", path, lineno);
            rc = EXIT_BAD_INPUT;
            break;
        }
        if (t->nrow == rowcap) {
            rowcap = rowcap ? 2 * rowcap : 1024;
            double *d = realloc(t->data, rowcap * (size_t)t->ncol * sizeof *d);
            if (!d) {
                tool_error(err, errlen, "out of memory");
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
                tool_error(err, errlen, "%s:%d: more than the %d columns of the header", path,
                        lineno, t->ncol);
                rc = EXIT_BAD_INPUT;
                break;
            }
            double v;
            if (parse_double(trim(p), &v) != 0) {
                tool_error(err, errlen, "%s:%d: column '%s': '%s' is not a finite number", path,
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
            tool_error(err, errlen, "%s:%d: %d of %d columns (truncated row?)", path, lineno, col,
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
        tool_error(err, errlen, "%s: read error", path);
        rc = EXIT_BAD_INPUT;
    }
    fclose(f);
    if (rc == 0 && t->ncol == 0) {
        tool_error(err, errlen, "%s: empty file (no header row)", path);
        rc = EXIT_BAD_INPUT;
    }
    if (rc == 0 && t->nrow == 0) {
        tool_error(err, errlen, "%s: no data rows", path);
        rc = EXIT_BAD_INPUT;
    }
    if (rc)
        csv_free(t);
    return rc;
}
