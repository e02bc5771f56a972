/* khsph-dump -- look into snapshot files, export them as CSV, write a case's
 * initial condition, convert CSV particle data into a snapshot.
 *
 *   khsph-dump list FILE.h5...
 *   khsph-dump csv [--fields a,b,..] [--time T] [-o OUT] FILE.h5...
 *   khsph-dump init CASE.ini [--set k=v]... (--csv | --h5) -o OUT
 *   khsph-dump convert IN.csv -o OUT.h5 [--time T] [--length L] [--height H]
 */
#include "case.h"
#include "csv.h"
#include "files.h"
#include "frames.h"
#include "tool.h"

#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: khsph-dump COMMAND [options] FILE...\n\n"
            "commands:\n"
            "  list FILE.h5...        what each snapshot holds: time, step, count, fields,\n"
            "                         parameters\n"
            "  csv FILE.h5...         fields as CSV (columns tstar and the fields); with several\n"
            "                         files every time is written, one after another\n"
            "  init CASE.ini          the case's initial condition, without running it\n"
            "  convert IN.csv         CSV particle data (x, y, phase required) into a snapshot\n\n"
            "options:\n"
            "  -f, --fields LIST      csv: comma-separated fields (default: all present)\n"
            "  -t, --time TSTAR       csv: only the snapshot nearest this t*;\n"
            "                         convert: the t* of a CSV without time\n"
            "  -s, --set KEY=VALUE    init: override a case key (repeatable)\n"
            "      --csv, --h5        init: output format (default: by the -o file's suffix)\n"
            "      --length L, --height H, --velocity U\n"
            "                         convert: box and U of the CSV data (defaults 1, 1, 0.5)\n"
            "  -o, --output FILE      output file (csv: default standard output)\n"
            "  -h, --help, -V, --version\n\n"
            "Numbers are written with 17 significant digits, so CSV -> snapshot -> CSV is exact.\n"
            "Exit status: 0 ok, 2 bad input.\n");
}

static int list_snapshot(const khsph_snapshot *s, const char *path)
{
    size_t n;
    double t, ts, v;
    int64_t step;
    khsph_snapshot_count(s, &n);
    khsph_snapshot_get_time(s, &t, &ts, &step);
    printf("%s\n  particles %zu, t = %.10g s, t* = %.10g, step %lld\n  fields:", path, n, t, ts,
           (long long)step);
    const double *d;
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++)
        if (khsph_snapshot_field(s, (khsph_field)f, &d) == KHSPH_OK)
            printf(" %s", khsph_field_name((khsph_field)f));
    printf("\n  parameters:");
    int any = 0;
    for (int p = 0; p < khsph_param_count(); p++)
        if (khsph_snapshot_param(s, (khsph_param)p, &v) == KHSPH_OK) {
            printf("%s %s=%.10g", any ? "," : "", khsph_param_name((khsph_param)p), v);
            any = 1;
        }
    printf("%s\n", any ? "" : " none");
    return 0;
}

/* fields chosen by --fields, or all the first snapshot has */
static int choose_fields(const char *list, const khsph_snapshot *s, int *sel, int *nsel)
{
    *nsel = 0;
    const double *d;
    if (!list) {
        for (int f = 0; f < KHSPH_FIELD_COUNT_; f++)
            if (khsph_snapshot_field(s, (khsph_field)f, &d) == KHSPH_OK)
                sel[(*nsel)++] = f;
        return 0;
    }
    char buf[256];
    snprintf(buf, sizeof buf, "%s", list);
    for (char *tok = strtok(buf, ","); tok; tok = strtok(NULL, ",")) {
        khsph_field f;
        if (khsph_field_lookup(tok, &f) != KHSPH_OK) {
            fprintf(stderr, "khsph-dump: unknown field '%s' (fields: x, y, vx, vy, density, "
                            "pressure, mass, phase, id)\n", tok);
            return -1;
        }
        if (*nsel >= KHSPH_FIELD_COUNT_) {
            fprintf(stderr, "khsph-dump: too many fields\n");
            return -1;
        }
        sel[(*nsel)++] = (int)f;
    }
    return 0;
}

typedef struct csv_job {
    khsph_snapshot **fr;
    size_t nf;
    const int *sel;
    int nsel;
    int with_time;
} csv_job;

static int fill_csv(FILE *f, const void *ctx)
{
    const csv_job *j = ctx;
    if (j->with_time)
        fprintf(f, "tstar,");
    for (int k = 0; k < j->nsel; k++)
        fprintf(f, "%s%s", khsph_field_name((khsph_field)j->sel[k]), k + 1 < j->nsel ? "," : "\n");
    for (size_t s = 0; s < j->nf; s++) {
        size_t n;
        double ts;
        khsph_snapshot_count(j->fr[s], &n);
        khsph_snapshot_get_time(j->fr[s], NULL, &ts, NULL);
        const double *col[KHSPH_FIELD_COUNT_];
        for (int k = 0; k < j->nsel; k++)
            if (khsph_snapshot_field(j->fr[s], (khsph_field)j->sel[k], &col[k]) != KHSPH_OK)
                return -2;
        for (size_t i = 0; i < n; i++) {
            if (j->with_time)
                fprintf(f, "%.17g,", ts);
            for (int k = 0; k < j->nsel; k++)
                fprintf(f, "%.17g%s", col[k][i], k + 1 < j->nsel ? "," : "\n");
        }
    }
    return ferror(f) ? -1 : 0;
}

static int write_csv(const char *out, csv_job *j)
{
    /* every snapshot must have every chosen field */
    const double *d;
    for (size_t s = 0; s < j->nf; s++)
        for (int k = 0; k < j->nsel; k++)
            if (khsph_snapshot_field(j->fr[s], (khsph_field)j->sel[k], &d) != KHSPH_OK) {
                fprintf(stderr, "khsph-dump: snapshot %zu has no field '%s'\n", s,
                        khsph_field_name((khsph_field)j->sel[k]));
                return EXIT_BAD_INPUT;
            }
    char err[1024];
    if (!out)
        return fill_csv(stdout, j) == 0 ? 0 : EXIT_BAD_INPUT;
    if (write_atomic(out, fill_csv, j, err, sizeof err) != 0) {
        fprintf(stderr, "khsph-dump: %s\n", err);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

static int write_snapshot_with_xdmf(const khsph_snapshot *s, const char *out)
{
    char err[1024];
    if (khsph_snapshot_write(s, out, err, sizeof err) != KHSPH_OK) {
        fprintf(stderr, "khsph-dump: %s\n", err);
        return EXIT_BAD_INPUT;
    }
    /* a sidecar beside it: OUT.xdmf naming the file by its base name */
    char xdmf[4200];
    const char *base = strrchr(out, '/');
    base = base ? base + 1 : out;
    snprintf(xdmf, sizeof xdmf, "%s", out);
    char *dot = strrchr(xdmf, '.');
    if (dot && !strchr(dot, '/'))
        *dot = '\0';
    strncat(xdmf, ".xdmf", sizeof xdmf - strlen(xdmf) - 1);
    double ts;
    size_t n;
    khsph_snapshot_get_time(s, NULL, &ts, NULL);
    khsph_snapshot_count(s, &n);
    khsph_field fields[KHSPH_FIELD_COUNT_]; /* the fields the file holds */
    size_t nf = 0;
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++) {
        const double *d;
        if (f != KHSPH_FIELD_X && f != KHSPH_FIELD_Y &&
            khsph_snapshot_field(s, (khsph_field)f, &d) == KHSPH_OK)
            fields[nf++] = (khsph_field)f;
    }
    if (khsph_xdmf_write_fields(xdmf, 1, &base, &ts, &n, fields, nf, err, sizeof err) !=
        KHSPH_OK) {
        fprintf(stderr, "khsph-dump: %s\n", err);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t a = strlen(s), b = strlen(suffix);
    return a >= b && strcmp(s + a - b, suffix) == 0;
}

enum { O_CSV = 256, O_H5, O_LEN, O_HEI, O_VEL };

int main(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"fields", required_argument, NULL, 'f'}, {"time", required_argument, NULL, 't'},
        {"set", required_argument, NULL, 's'},    {"csv", no_argument, NULL, O_CSV},
        {"h5", no_argument, NULL, O_H5},          {"length", required_argument, NULL, O_LEN},
        {"height", required_argument, NULL, O_HEI}, {"velocity", required_argument, NULL, O_VEL},
        {"output", required_argument, NULL, 'o'}, {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'V'},      {NULL, 0, NULL, 0}};
    if (argc >= 2 && (strcmp(argv[1], "-h") == 0 || strcmp(argv[1], "--help") == 0)) {
        usage(stdout);
        return 0;
    }
    if (argc >= 2 && (strcmp(argv[1], "-V") == 0 || strcmp(argv[1], "--version") == 0)) {
        printf("khsph-dump (libkhsph %s)\n", khsph_version_string());
        return 0;
    }
    if (argc < 2) {
        fprintf(stderr, "khsph-dump: expected a command: list, csv, init or convert (try --help)\n");
        return EXIT_BAD_INPUT;
    }
    signal(SIGXFSZ, SIG_IGN); /* over a file-size limit: a reported write error */
    const char *cmd = argv[1];
    const char *fields = NULL, *out = NULL;
    double tsel = NAN;
    int fmt = 0, c, nsets = 0;
    char **sets = calloc((size_t)argc, sizeof *sets);
    frame_opts fo;
    frame_opts_defaults(&fo);
    optind = 2;
    while ((c = getopt_long(argc, argv, "f:t:s:o:hV", longopts, NULL)) != -1) {
        double *num = NULL;
        switch (c) {
        case 'f': fields = optarg; break;
        case 't': num = &tsel; break;
        case 's': sets[nsets++] = optarg; break;
        case O_CSV: fmt = 1; break;
        case O_H5: fmt = 2; break;
        case O_LEN: num = &fo.length; break;
        case O_HEI: num = &fo.height; break;
        case O_VEL: num = &fo.velocity; break;
        case 'o': out = optarg; break;
        case 'h': usage(stdout); free(sets); return 0;
        case 'V': printf("khsph-dump (libkhsph %s)\n", khsph_version_string()); free(sets); return 0;
        default: fprintf(stderr, "khsph-dump: try --help\n"); free(sets); return EXIT_BAD_INPUT;
        }
        if (num && parse_double(optarg, num) != 0) {
            fprintf(stderr, "khsph-dump: '%s' is not a number\n", optarg);
            free(sets);
            return EXIT_BAD_INPUT;
        }
    }
    char **files = argv + optind;
    int nfiles = argc - optind, rc = 0;
    char err[1024];
    if (strcmp(cmd, "list") == 0 || strcmp(cmd, "csv") == 0) {
        if (nfiles < 1) {
            fprintf(stderr, "khsph-dump %s: no snapshot files given\n", cmd);
            rc = EXIT_BAD_INPUT;
        }
        for (int k = 0; rc == 0 && k < nfiles; k++)
            if (!ends_with(files[k], ".h5") && !ends_with(files[k], ".hdf5")) {
                fprintf(stderr, "khsph-dump %s: '%s' is not a snapshot (.h5) file\n", cmd,
                        files[k]);
                rc = EXIT_BAD_INPUT;
            }
        if (rc == 0 && strcmp(cmd, "list") == 0) {
            for (int k = 0; rc == 0 && k < nfiles; k++) { /* in the order given */
                khsph_snapshot *s;
                if (khsph_snapshot_read(files[k], &s, err, sizeof err) != KHSPH_OK) {
                    fprintf(stderr, "khsph-dump: %s\n", err);
                    rc = EXIT_BAD_INPUT;
                } else {
                    list_snapshot(s, files[k]);
                    khsph_snapshot_free(s);
                }
            }
            free(sets);
            return rc;
        }
        khsph_snapshot **fr = NULL;
        size_t nf = 0;
        if (rc == 0 && frames_load(files, nfiles, &fo, &fr, &nf, err, sizeof err)) {
            fprintf(stderr, "khsph-dump: %s\n", err);
            rc = EXIT_BAD_INPUT;
        }
        if (rc == 0) {
            size_t first = 0, count = nf;
            if (!isnan(tsel)) { /* nearest snapshot to t* */
                double best = INFINITY, ts;
                for (size_t i = 0; i < nf; i++) {
                    khsph_snapshot_get_time(fr[i], NULL, &ts, NULL);
                    if (fabs(ts - tsel) < best)
                        best = fabs(ts - tsel), first = i;
                }
                count = 1;
            }
            int sel[KHSPH_FIELD_COUNT_], nsel;
            if (choose_fields(fields, fr[first], sel, &nsel) != 0) {
                rc = EXIT_BAD_INPUT;
            } else {
                csv_job j = {fr + first, count, sel, nsel, count > 1};
                rc = write_csv(out, &j);
            }
        }
        frames_free(fr, nf);
    } else if (strcmp(cmd, "init") == 0) {
        khsph_system *sys = NULL;
        run_opts ro;
        run_opts_defaults(&ro);
        if (nfiles != 1 || !out) {
            fprintf(stderr, "khsph-dump init: expected one case file and -o OUT\n");
            rc = EXIT_BAD_INPUT;
        } else if (khsph_create(&sys) != KHSPH_OK) {
            rc = EXIT_BAD_INPUT;
        } else if ((rc = case_load(files[0], sys, &ro, sets, nsets, err, sizeof err)) != 0) {
            fprintf(stderr, "khsph-dump: %s\n", err);
        } else if (khsph_setup_khi(sys) != KHSPH_OK) {
            fprintf(stderr, "khsph-dump: %s: %s\n", files[0], khsph_errmsg(sys));
            rc = EXIT_BAD_INPUT;
        } else {
            khsph_snapshot *s;
            int as_h5 = fmt ? fmt == 2 : (ends_with(out, ".h5") || ends_with(out, ".hdf5"));
            if (khsph_snapshot_from_system(sys, &s) != KHSPH_OK) {
                fprintf(stderr, "khsph-dump: %s\n", khsph_errmsg(sys));
                rc = EXIT_BAD_INPUT;
            } else {
                if (as_h5) {
                    rc = write_snapshot_with_xdmf(s, out);
                } else {
                    int sel[KHSPH_FIELD_COUNT_], nsel;
                    choose_fields(fields, s, sel, &nsel);
                    csv_job j = {&s, 1, sel, nsel, 0};
                    rc = write_csv(out, &j);
                }
                khsph_snapshot_free(s);
            }
        }
        khsph_destroy(sys);
    } else if (strcmp(cmd, "convert") == 0) {
        if (nfiles != 1 || !out) {
            fprintf(stderr, "khsph-dump convert: expected one CSV file and -o OUT.h5\n");
            rc = EXIT_BAD_INPUT;
        } else {
            csv_table t;
            khsph_snapshot **fr = NULL;
            size_t nf = 0;
            fo.time = tsel;
            rc = csv_read(files[0], &t, err, sizeof err);
            if (rc == 0) {
                rc = frames_from_csv(&t, files[0], &fo, &fr, &nf, err, sizeof err);
                csv_free(&t);
            }
            if (rc) {
                fprintf(stderr, "khsph-dump: %s\n", err);
            } else if (nf != 1) {
                fprintf(stderr, "khsph-dump convert: '%s' holds %zu times; convert one time per "
                                "file\n", files[0], nf);
                rc = EXIT_BAD_INPUT;
            } else {
                rc = write_snapshot_with_xdmf(fr[0], out);
            }
            frames_free(fr, nf);
        }
    } else {
        fprintf(stderr, "khsph-dump: unknown command '%s' (list, csv, init, convert)\n", cmd);
        rc = EXIT_BAD_INPUT;
    }
    free(sets);
    return rc;
}
