/* frames.c -- particle data of one time each, from snapshots or CSV. */
#include "frames.h"

#include "csv.h"
#include "tool.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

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
            tool_error(err, errlen, "%s: unknown column '%s' (allowed: x, y, vx, vy, density, "
                                 "pressure, mass, phase, id, t, tstar)", path, t->names[c]);
            return EXIT_BAD_INPUT;
        }
    }
    if (col[KHSPH_FIELD_X] < 0 || col[KHSPH_FIELD_Y] < 0 || col[KHSPH_FIELD_PHASE] < 0) {
        tool_error(err, errlen, "%s: columns x, y and phase are required", path);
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
        tool_error(err, errlen, "out of memory");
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
            tool_error(err, errlen, "out of memory");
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
                tool_error(err, errlen, "%s: data row %zu: %s = %g is invalid%s", path, r0 + bad + 1,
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
                tool_error(err, errlen, "%s: data row %zu: particle (%g, %g) outside the box [0, %g) "
                                     "x [0, %g] (set --length/--height or '# length = ...')",
                        path, r0 + i + 1, x[i], y[i], L, H);
                rc = EXIT_BAD_INPUT;
            }
        khsph_snapshot_set_time(s, ts * H / (2.0 * U), ts, 0);
        khsph_snapshot_set_param(s, KHSPH_P_LENGTH, L);
        khsph_snapshot_set_param(s, KHSPH_P_HEIGHT, H);
        khsph_snapshot_set_param(s, KHSPH_P_VELOCITY, U);
        if (rc == 0 && push_frame(out, nout, s) != 0) {
            tool_error(err, errlen, "out of memory");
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
                tool_error(err, errlen, "%s", e2);
                rc = EXIT_BAD_INPUT;
            } else if (push_frame(out, nout, s) != 0) {
                khsph_snapshot_free(s);
                tool_error(err, errlen, "out of memory");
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
            tool_error(err, errlen, "two frames at t* = %g: give each file a t or tstar column or a "
                                 "'# tstar = VALUE' line (or --time for a single file)", ts);
            frames_free(*out, *nout);
            *out = NULL;
            *nout = 0;
            return EXIT_BAD_INPUT;
        }
    return 0;
}
