/* khsph-run -- run a KHI case from an INI case file.
 *
 *   khsph-run CASE.ini [--set key=value]... [--out DIR] [--restart FILE] [--progress] [--quiet]
 *
 * Writes DIR/amplitude.csv (the library's amplitude history),
 * DIR/snapshots/snap_NNNNNN.h5 with DIR/snapshots.xdmf, DIR/checkpoint.h5
 * (replaced at every snapshot) and DIR/summary.json (the library's measured
 * growth rate).  --restart continues from a checkpoint bit for bit.  Exit: 0
 * ok (also when a stop rule ended the run), 1 the simulation failed (the
 * last good state is written as a snapshot), 2 bad input or output failure,
 * 130 interrupted by SIGINT/SIGTERM (last snapshot and summary written). */
#include "case.h"
#include "files.h"
#include "json.h"
#include "tool.h"

#include <getopt.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static volatile sig_atomic_t stop_signal = 0;

static void on_signal(int sig) { stop_signal = sig; }

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

typedef struct run {
    const char *case_path, *out, *restart;
    char **sets;
    int nsets, show, print_settings;
    run_opts o;
    khsph_system *sys;
    FILE *csv;
    char csvpath[4200];
    size_t csv_rows;        /* history rows written to amplitude.csv */
    double *snap_t;         /* snapshot k (SNAP_NAME): its t* and particle count */
    size_t *snap_n;
    size_t nsnap;
    int snap_taken;         /* the current state is in the last snapshot */
    double wall, next_snap;
    int64_t steps0;
    const char *status;
    char message[1200], err[1200];
} run;

static void usage(FILE *f)
{
    fprintf(f,
            "usage: khsph-run CASE.ini [options]\n"
            "Run a Kelvin-Helmholtz case of libkhsph and write its results into a folder.\n\n"
            "options:\n"
            "  -s, --set KEY=VALUE  override a case key (repeatable)\n"
            "  -o, --out DIR        output folder (default: out)\n"
            "  -r, --restart FILE   continue from a checkpoint (DIR/checkpoint.h5 of an earlier\n"
            "                       run into the same DIR); library parameters come from the\n"
            "                       checkpoint, runner keys from the case file; the result is\n"
            "                       bit for bit that of the uninterrupted run\n"
            "      --print-settings print the case's resolved settings (every library\n"
            "                       parameter with its value and source, the runner keys) as\n"
            "                       JSON and exit without running\n"
            "  -p, --progress       progress line on stderr even when it is not a terminal\n"
            "  -q, --quiet          no progress line\n"
            "  -h, --help           this text\n"
            "  -V, --version        library version\n\n"
            "Output: DIR/amplitude.csv (the library's amplitude history: one row per sample),\n"
            "DIR/snapshots/snap_NNNNNN.h5 with DIR/snapshots.xdmf (open in ParaView/VisIt;\n"
            "a snapshot after the first step at or past each multiple of snapshot_every, so\n"
            "that the run's steps are those of one khsph_advance_to(t_star_end)),\n"
            "DIR/checkpoint.h5 (the state at the last snapshot), DIR/summary.json\n"
            "(parameters and their sources, theory, the measured growth rate, status).\n\n"
            "Case keys: every library parameter (below) and the runner's own:\n");
    run_opts_help(f);
    fprintf(f, "\nLibrary parameters (name [units] default, range):\n");
    for (int p = 0; p < khsph_param_count(); p++) {
        double def, lo, hi;
        khsph_param_info((khsph_param)p, &def, &lo, &hi, NULL);
        fprintf(f, "  %-24s [%s] %g, [%g, %g]: %s\n", khsph_param_name((khsph_param)p),
                khsph_param_units((khsph_param)p), def, lo, hi,
                khsph_param_description((khsph_param)p));
    }
    fprintf(f, "\nExit status: 0 ok (a stop rule may have ended the run), 1 simulation failed,\n"
               "2 bad input or output failure, 130 interrupted.\n");
}

/* Options into r; -1 to go on, else the exit code. */
static int parse_args(int argc, char **argv, run *r)
{
    enum { O_PRINT = 256 };
    static const struct option longopts[] = {
        {"set", required_argument, NULL, 's'},     {"out", required_argument, NULL, 'o'},
        {"restart", required_argument, NULL, 'r'}, {"print-settings", no_argument, NULL, O_PRINT},
        {"progress", no_argument, NULL, 'p'},      {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},          {"version", no_argument, NULL, 'V'},
        {NULL, 0, NULL, 0}};
    int c, show = isatty(2);
    while ((c = getopt_long(argc, argv, "s:o:r:pqhV", longopts, NULL)) != -1) {
        switch (c) {
        case 's': r->sets[r->nsets++] = optarg; break;
        case 'o': r->out = optarg; break;
        case 'r': r->restart = optarg; break;
        case O_PRINT: r->print_settings = 1; break;
        case 'p': show = 1; break;
        case 'q': show = -1; break;
        case 'h': usage(stdout); return 0;
        case 'V': printf("khsph-run (libkhsph %s)\n", khsph_version_string()); return 0;
        default: fprintf(stderr, "khsph-run: try 'khsph-run --help'\n"); return EXIT_BAD_INPUT;
        }
    }
    if (optind != argc - 1) {
        fprintf(stderr, "khsph-run: expected one case file (try --help)\n");
        return EXIT_BAD_INPUT;
    }
    r->case_path = argv[optind];
    r->show = show > 0;
    return -1;
}

/* ---- outputs ---- */
static int csv_header(FILE *f)
{
    for (int c = 0; khsph_history_column_name(c); c++)
        fprintf(f, "%s%s", c ? "," : "", khsph_history_column_name(c));
    fputc('\n', f);
    return ferror(f) ? -1 : 0;
}

/* History rows [from, to) as CSV lines. */
static int csv_rows(FILE *f, const khsph_system *sys, size_t from, size_t to)
{
    double *col[KHSPH_HIST_COUNT_] = {NULL};
    int rc = 0;
    for (int c = 0; c < KHSPH_HIST_COUNT_ && rc == 0; c++)
        if (!(col[c] = malloc((to - from + 1) * sizeof(double))) ||
            khsph_history(sys, c, from, to - from, col[c]) != KHSPH_OK)
            rc = -1;
    for (size_t i = 0; rc == 0 && i < to - from; i++) {
        fprintf(f, "%lld", (long long)col[KHSPH_HIST_STEP][i]);
        for (int c = 1; c < KHSPH_HIST_COUNT_; c++)
            fprintf(f, ",%.17g", col[c][i]);
        fputc('\n', f);
    }
    for (int c = 0; c < KHSPH_HIST_COUNT_; c++)
        free(col[c]);
    return rc || ferror(f) ? -1 : 0;
}

static int fill_history(FILE *f, const void *sys)
{
    size_t n;
    khsph_history_count(sys, &n);
    return csv_header(f) || csv_rows(f, sys, 0, n);
}

/* Append the samples taken since the last call to amplitude.csv. */
static int append_history(run *r)
{
    size_t n;
    khsph_history_count(r->sys, &n);
    if (n > r->csv_rows && (csv_rows(r->csv, r->sys, r->csv_rows, n) || fflush(r->csv)))
        return -1;
    r->csv_rows = n;
    return 0;
}

/* Snapshot k's file, relative to the output folder. */
#define SNAP_NAME "snapshots/snap_%06zu.h5"

static int add_snapshot(run *r, double ts, size_t n)
{
    double *tt = realloc(r->snap_t, (r->nsnap + 1) * sizeof *tt);
    size_t *nn = tt ? realloc(r->snap_n, (r->nsnap + 1) * sizeof *nn) : NULL;
    if (tt)
        r->snap_t = tt;
    if (!nn)
        return -1;
    r->snap_n = nn;
    r->snap_t[r->nsnap] = ts;
    r->snap_n[r->nsnap++] = n;
    return 0;
}

/* DIR/snapshots.xdmf over every snapshot so far. */
static int write_xdmf(run *r)
{
    char (*names)[48] = malloc(r->nsnap * sizeof *names);
    const char **list = malloc(r->nsnap * sizeof *list);
    int rc = names && list ? 0 : -1;
    for (size_t k = 0; rc == 0 && k < r->nsnap; k++) {
        snprintf(names[k], sizeof names[k], SNAP_NAME, k);
        list[k] = names[k];
    }
    char path[4300];
    snprintf(path, sizeof path, "%s/snapshots.xdmf", r->out);
    /* the fields of the system's snapshots: all but the geometry, the dye where on */
    khsph_field fields[KHSPH_FIELD_COUNT_];
    size_t nf = 0;
    double dye = 0.0;
    khsph_get(r->sys, KHSPH_P_DYE, &dye);
    for (int f = KHSPH_FIELD_VX; f < KHSPH_FIELD_COUNT_; f++)
        if (f != KHSPH_FIELD_DYE || dye > 0.0)
            fields[nf++] = (khsph_field)f;
    if (rc == 0 && khsph_xdmf_write_fields(path, r->nsnap, list, r->snap_t, r->snap_n, fields,
                                           nf, r->err, sizeof r->err) != KHSPH_OK)
        rc = -1;
    else if (rc)
        snprintf(r->err, sizeof r->err, "out of memory");
    free(names);
    free(list);
    return rc;
}

/* A snapshot of the current state, the XDMF over all of them, and the
 * checkpoint. */
static int snapshot(run *r)
{
    char path[4300];
    snprintf(path, sizeof path, "%s/" SNAP_NAME, r->out, r->nsnap);
    khsph_snapshot *s;
    if (khsph_snapshot_from_system(r->sys, &s) != KHSPH_OK) {
        snprintf(r->err, sizeof r->err, "snapshot: %s", khsph_errmsg(r->sys));
        return -1;
    }
    int rc = khsph_snapshot_write(s, path, r->err, sizeof r->err);
    double ts;
    size_t n;
    khsph_snapshot_get_time(s, NULL, &ts, NULL);
    khsph_snapshot_count(s, &n);
    khsph_snapshot_free(s);
    if (rc != KHSPH_OK)
        return -1;
    if (add_snapshot(r, ts, n) != 0) {
        snprintf(r->err, sizeof r->err, "out of memory");
        return -1;
    }
    if (write_xdmf(r))
        return -1;
    snprintf(path, sizeof path, "%s/checkpoint.h5", r->out);
    if (khsph_checkpoint_write(r->sys, path) != KHSPH_OK) {
        snprintf(r->err, sizeof r->err, "%s", khsph_errmsg(r->sys));
        return -1;
    }
    r->snap_taken = 1;
    return 0;
}

/* --restart: the snapshots of the earlier run up to the checkpoint's step. */
static int resume_snapshots(run *r)
{
    int64_t step0;
    khsph_step_count(r->sys, &step0);
    for (size_t k = 0;; k++) {
        char path[4300], err[16];
        snprintf(path, sizeof path, "%s/" SNAP_NAME, r->out, k);
        khsph_snapshot *s;
        if (khsph_snapshot_read(path, &s, err, sizeof err) != KHSPH_OK)
            return 0;
        double ts;
        int64_t st;
        size_t n;
        khsph_snapshot_get_time(s, NULL, &ts, &st);
        khsph_snapshot_count(s, &n);
        khsph_snapshot_free(s);
        if (st > step0)
            return 0;
        if (add_snapshot(r, ts, n) != 0) {
            snprintf(r->err, sizeof r->err, "out of memory");
            return -1;
        }
    }
}

/* ---- summary.json ---- */
static void json_parameters(json *j, const khsph_system *sys)
{
    json_object(j, "parameters", 0);
    for (int p = 0; p < khsph_param_count(); p++) {
        double v;
        khsph_get(sys, (khsph_param)p, &v);
        json_number(j, khsph_param_name((khsph_param)p), v);
    }
    json_end(j);
    json_object(j, "sources", 0);
    for (int p = 0; p < khsph_param_count(); p++) {
        khsph_source src;
        khsph_param_source(sys, (khsph_param)p, &src);
        json_string(j, khsph_param_name((khsph_param)p), khsph_param_source_name(src));
    }
    json_end(j);
}

static void json_runner(json *j, const run_opts *o)
{
    json_object(j, "runner", 1);
    json_number(j, "t_star_end", o->t_star_end);
    json_number(j, "snapshot_every", o->snapshot_every);
    json_end(j);
}

/* Every item of a measurement by its library name: the model by name, the
 * flags as a list of names. */
static void json_growth(json *j, const char *key, const double *v, int inline_)
{
    json_object(j, key, inline_);
    for (int k = 0; khsph_growth_item_name(k); k++) {
        const char *name = khsph_growth_item_name(k);
        if (k == KHSPH_GROWTH_MODEL) {
            json_string(j, name, khsph_fit_model_name((int)v[k]));
        } else if (k == KHSPH_GROWTH_FLAGS) {
            json_array(j, name, 1);
            for (int b = 0; khsph_growth_flag_name(b); b++)
                if ((unsigned)v[k] & (1u << b))
                    json_string(j, NULL, khsph_growth_flag_name(b));
            json_end(j);
        } else {
            json_number(j, name, v[k]);
        }
    }
    json_end(j);
}

/* Readable warnings from the measurement's quality flags. */
static void json_warnings(json *j, const double *v)
{
    const unsigned f = (unsigned)v[KHSPH_GROWTH_FLAGS];
    char w[200];
    json_array(j, "warnings", 1);
    if (f & KHSPH_GROWTH_REFLECTED) {
        snprintf(w, sizeof w, "%.0f wall reflections: particles reached a wall (walls = reflect "
                 "kept them in the box)", v[KHSPH_GROWTH_WALL_REFLECTIONS]);
        json_string(j, NULL, w);
    }
    if (f & KHSPH_GROWTH_COMPRESSIBLE) {
        snprintf(w, sizeof w, "density deviation %.3g above the weakly-compressible 1 %%",
                 v[KHSPH_GROWTH_MAX_DENSITY_DEVIATION]);
        json_string(j, NULL, w);
    }
    if (f & KHSPH_GROWTH_NOISY) {
        snprintf(w, sizeof w, "amplitude jumped by %.0f %% between samples (interface noise)",
                 100 * v[KHSPH_GROWTH_MAX_AMPLITUDE_JUMP]);
        json_string(j, NULL, w);
    }
    if (f & KHSPH_GROWTH_CLUMPED) {
        snprintf(w, sizeof w, "particle clumping: %.0f neighbours for one particle, %.0f at the "
                 "start", v[KHSPH_GROWTH_MAX_NEIGHBOURS], v[KHSPH_GROWTH_START_NEIGHBOURS]);
        json_string(j, NULL, w);
    }
    if (f & KHSPH_GROWTH_FAR_FROM_THEORY) {
        snprintf(w, sizeof w, "fitted growth rate %.3g is %+.0f %% from linear theory %.3g",
                 v[KHSPH_GROWTH_RATE], 100 * (v[KHSPH_GROWTH_RATE] / v[KHSPH_GROWTH_THEORY] - 1),
                 v[KHSPH_GROWTH_THEORY]);
        json_string(j, NULL, w);
    }
    json_end(j);
}

static int write_summary(FILE *f, const void *ctx)
{
    const run *r = ctx;
    const khsph_system *sys = r->sys;
    double t, ts, ri, gi = NAN, gw = NAN, v[KHSPH_GROWTH_COUNT_];
    int64_t steps;
    size_t n;
    khsph_stop stop;
    khsph_time(sys, &t);
    khsph_tstar(sys, &ts);
    khsph_step_count(sys, &steps);
    khsph_particle_count(sys, &n);
    khsph_get(sys, KHSPH_P_RICHARDSON, &ri);
    khsph_linear_growth(sys, &gi, &gw);
    khsph_stop_reason(sys, &stop);
    json j;
    json_init(&j, f);
    json_object(&j, NULL, 0);
    json_string(&j, "case", r->case_path);
    json_string(&j, "status", r->status);
    json_string(&j, "message", r->message);
    json_string(&j, "library_version", khsph_version_string());
    json_parameters(&j, sys);
    json_runner(&j, &r->o);
    json_number(&j, "richardson", ri);
    json_object(&j, "theory", 1);
    json_number(&j, "G_e", gi);
    json_number(&j, "G_e_walls", gw);
    json_string(&j, "note", "G = Im(omega) H / |U1-U2|; G_e for unbounded layers (eq. 20), "
                            "G_e_walls with walls at H/2");
    json_end(&j);
    json_object(&j, "growth", 0);
    int rc = khsph_growth(sys, KHSPH_FIT_BY_SEED, v, KHSPH_GROWTH_COUNT_);
    json_string(&j, "message", rc == KHSPH_OK ? "" : khsph_errmsg(sys));
    json_growth(&j, "rate", v, 0);
    json_object(&j, "fits", 0);
    for (int m = KHSPH_FIT_EXP; m <= KHSPH_FIT_SINH; m++) {
        double w[KHSPH_GROWTH_COUNT_];
        khsph_growth(sys, (khsph_fit_model)m, w, KHSPH_GROWTH_COUNT_);
        json_object(&j, khsph_fit_model_name(m), 1);
        json_number(&j, "rate", w[KHSPH_GROWTH_RATE]);
        json_number(&j, "tstar_from", w[KHSPH_GROWTH_TSTAR_FROM]);
        json_number(&j, "tstar_to", w[KHSPH_GROWTH_TSTAR_TO]);
        json_number(&j, "samples", w[KHSPH_GROWTH_SAMPLES]);
        json_end(&j);
    }
    json_end(&j);
    json_end(&j);
    json_object(&j, "quality", 0);
    json_warnings(&j, v);
    json_end(&j);
    json_string(&j, "stop", khsph_stop_name(stop));
    json_integer(&j, "steps", (long long)steps);
    json_number(&j, "time", t);
    json_number(&j, "tstar", ts);
    json_integer(&j, "particles", (long long)n);
    json_number(&j, "wall_seconds", r->wall);
    json_number(&j, "particle_steps_per_second",
                r->wall > 0 ? (double)(steps - r->steps0) * (double)n / r->wall : NAN);
    json_array(&j, "snapshots", 1);
    for (size_t k = 0; k < r->nsnap; k++) {
        char name[48];
        snprintf(name, sizeof name, SNAP_NAME, k);
        json_string(&j, NULL, name);
    }
    json_end(&j);
    json_end(&j);
    return json_finish(&j);
}

static int print_settings(const run *r)
{
    json j;
    json_init(&j, stdout);
    json_object(&j, NULL, 0);
    json_parameters(&j, r->sys);
    json_runner(&j, &r->o);
    json_end(&j);
    return json_finish(&j) || fflush(stdout) ? EXIT_BAD_INPUT : 0;
}

/* ---- the steps of main ---- */
/* The system from the case (or the checkpoint) and the output folder with
 * its first samples and snapshot; 0, or the exit code. */
static int set_up(run *r)
{
    if (khsph_create(&r->sys) != KHSPH_OK) {
        fprintf(stderr, "khsph-run: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    run_opts_defaults(&r->o);
    if (case_load(r->case_path, r->sys, &r->o, r->sets, r->nsets, r->err, sizeof r->err)) {
        fprintf(stderr, "khsph-run: %s\n", r->err);
        return EXIT_BAD_INPUT;
    }
    if (r->print_settings)
        return print_settings(r);
    if (r->restart) { /* the checkpoint's parameters replace the case file's library keys */
        khsph_system *fresh = NULL;
        if (khsph_create(&fresh) != KHSPH_OK || khsph_restart(fresh, r->restart) != KHSPH_OK) {
            fprintf(stderr, "khsph-run: --restart: %s\n",
                    fresh ? khsph_errmsg(fresh) : "out of memory");
            khsph_destroy(fresh);
            return EXIT_BAD_INPUT;
        }
        khsph_destroy(r->sys);
        r->sys = fresh;
    } else if (khsph_setup_khi(r->sys) != KHSPH_OK) {
        fprintf(stderr, "khsph-run: %s: %s\n", r->case_path, khsph_errmsg(r->sys));
        return EXIT_BAD_INPUT;
    }
    double ts;
    if (khsph_time_of_tstar(r->sys, r->o.t_star_end, &ts) != KHSPH_OK) {
        fprintf(stderr, "khsph-run: %s: %s\n", r->case_path, khsph_errmsg(r->sys));
        return EXIT_BAD_INPUT;
    }
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    /* a write past a file-size limit fails with EFBIG and is reported,
     * instead of the signal killing the run mid-write */
    signal(SIGXFSZ, SIG_IGN);
    char snapdir[4300];
    snprintf(snapdir, sizeof snapdir, "%s/snapshots", r->out);
    snprintf(r->csvpath, sizeof r->csvpath, "%s/amplitude.csv", r->out);
    if (ensure_dir(r->out, r->err, sizeof r->err) || ensure_dir(snapdir, r->err, sizeof r->err) ||
        (r->restart && (resume_snapshots(r) ||
                        write_atomic(r->csvpath, fill_history, r->sys, r->err, sizeof r->err)))) {
        fprintf(stderr, "khsph-run: %s\n", r->err);
        return EXIT_BAD_INPUT;
    }
    if (!(r->csv = fopen(r->csvpath, r->restart ? "a" : "w"))) {
        fprintf(stderr, "khsph-run: cannot create %s\n", r->csvpath);
        return EXIT_BAD_INPUT;
    }
    khsph_history_count(r->sys, &r->csv_rows);
    if (!r->restart)
        r->csv_rows = 0;
    khsph_step_count(r->sys, &r->steps0);
    khsph_tstar(r->sys, &ts);
    r->next_snap = r->o.snapshot_every > 0 ? r->o.snapshot_every : INFINITY;
    while (r->next_snap <= ts * (1 + 1e-12)) /* a restart: the snapshots before it exist */
        r->next_snap += r->o.snapshot_every;
    r->snap_taken = 1; /* a checkpoint is the state of a snapshot */
    return 0;
}

/* A new run's first rows of amplitude.csv and its first snapshot; 0, or
 * EXIT_BAD_INPUT with the message in r->err. */
static int start_outputs(run *r)
{
    if (r->restart)
        return 0;
    if (csv_header(r->csv) || append_history(r)) {
        snprintf(r->err, sizeof r->err, "cannot write %.1000s", r->csvpath);
        return EXIT_BAD_INPUT;
    }
    return snapshot(r) ? EXIT_BAD_INPUT : 0;
}

static void progress(const run *r, double t0)
{
    double ts, el = now() - t0;
    int64_t st;
    khsph_tstar(r->sys, &ts);
    khsph_step_count(r->sys, &st);
    double frac = r->o.t_star_end > 0 ? ts / r->o.t_star_end : 1.0;
    double rate = el > 0 ? (double)(st - r->steps0) / el : 0.0;
    double left = frac > 0 ? el * (1.0 - frac) / frac : 0.0;
    fprintf(stderr, "\rt* %.3f / %.3f (%5.1f%%)  %.0f steps/s  %d:%02d left   ", ts,
            r->o.t_star_end, 100.0 * frac, rate, (int)(left / 60), (int)fmod(left, 60.0));
}

/* Advance to t_star_end one step per call, so that signals and progress are
 * looked at between steps; a snapshot is taken after the first step at or
 * past each snapshot time.  The run's steps are those of one
 * khsph_advance_to(t_star_end): the snapshots do not change them.  The exit
 * code. */
static int run_case(run *r, double t0)
{
    double last_print = 0.0, t_end, ts;
    khsph_time_of_tstar(r->sys, r->o.t_star_end, &t_end);
    for (;;) {
        int64_t before, after;
        khsph_tstar(r->sys, &ts);
        if (ts >= r->o.t_star_end * (1 - 1e-12))
            return 0;
        if (stop_signal) {
            r->status = "interrupted";
            snprintf(r->message, sizeof r->message, "stopped by signal %d at t* = %.6g",
                     (int)stop_signal, ts);
            return EXIT_INTERRUPTED;
        }
        khsph_step_count(r->sys, &before);
        int rc = khsph_advance(r->sys, t_end, 1);
        khsph_step_count(r->sys, &after);
        r->snap_taken &= after == before;
        if (append_history(r)) {
            snprintf(r->err, sizeof r->err, "cannot write %.1000s", r->csvpath);
            return EXIT_BAD_INPUT;
        }
        if (rc < 0) {
            r->status = "unstable";
            snprintf(r->message, sizeof r->message, "%s: %s", khsph_errname(rc),
                     khsph_errmsg(r->sys));
            return EXIT_SIM_FAILED;
        }
        khsph_tstar(r->sys, &ts);
        if (ts >= r->next_snap * (1 - 1e-12)) {
            if (snapshot(r))
                return EXIT_BAD_INPUT;
            while (r->next_snap <= ts * (1 + 1e-12))
                r->next_snap += r->o.snapshot_every;
        }
        if (rc == KHSPH_STOPPED) {
            snprintf(r->message, sizeof r->message, "%s", khsph_errmsg(r->sys));
            return 0;
        }
        if (r->show && now() - last_print > 0.5) {
            progress(r, t0);
            last_print = now();
        }
    }
}

/* The last state in a snapshot, summary.json, the closing message; the
 * exit code. */
static int finish(run *r, int code)
{
    if (r->show)
        fprintf(stderr, "\n");
    int io_failed = code == EXIT_BAD_INPUT;
    if (!io_failed && !r->snap_taken && snapshot(r))
        io_failed = 1;
    if (io_failed) {
        r->status = "output_failed";
        snprintf(r->message, sizeof r->message, "%s", r->err);
        fprintf(stderr, "khsph-run: output: %s\n", r->err);
    }
    if (fclose(r->csv) != 0 && !io_failed) {
        fprintf(stderr, "khsph-run: cannot write %s\n", r->csvpath);
        io_failed = 1;
    }
    r->csv = NULL;
    char sumpath[4300];
    snprintf(sumpath, sizeof sumpath, "%s/summary.json", r->out);
    if (write_atomic(sumpath, write_summary, r, r->err, sizeof r->err) != 0) {
        fprintf(stderr, "khsph-run: %s\n", r->err);
        io_failed = 1;
    }
    if (code == EXIT_SIM_FAILED)
        fprintf(stderr, "khsph-run: simulation failed: %s\n", r->message);
    else if (code == 0 && !io_failed && r->show)
        fprintf(stderr, "khsph-run: done, results in %s\n", r->out);
    return io_failed ? EXIT_BAD_INPUT : code;
}

static void release(run *r)
{
    free(r->snap_t);
    free(r->snap_n);
    free(r->sets);
    if (r->csv)
        fclose(r->csv);
    khsph_destroy(r->sys);
}

int main(int argc, char **argv)
{
    run r = {.out = "out", .status = "ok", .sets = calloc((size_t)argc, sizeof(char *))};
    if (!r.sets)
        return EXIT_BAD_INPUT;
    int code = parse_args(argc, argv, &r);
    if (code < 0)
        code = set_up(&r);
    if (code == 0 && !r.print_settings) {
        double t0 = now();
        code = start_outputs(&r);
        if (code == 0)
            code = run_case(&r, t0);
        r.wall = now() - t0;
        code = finish(&r, code);
    }
    release(&r);
    return code;
}
