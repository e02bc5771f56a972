/* khsph-run -- run a KHI case from an INI case file.
 *
 *   khsph-run CASE.ini [--set key=value]... [--out DIR] [--restart FILE] [--progress] [--quiet]
 *
 * Writes DIR/amplitude.csv, DIR/snapshots/snap_NNNNNN.h5 with
 * DIR/snapshots.xdmf, DIR/checkpoint.h5 (replaced at every snapshot) and
 * DIR/summary.json.  --restart continues from a checkpoint bit for bit.  Exit: 0 ok, 1 the simulation
 * failed (the last good state is written as a snapshot), 2 bad input,
 * 130 interrupted by SIGINT/SIGTERM (last snapshot and summary written). */
#include "common.h"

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
            "  -p, --progress       progress line on stderr even when it is not a terminal\n"
            "  -q, --quiet          no progress line\n"
            "  -h, --help           this text\n"
            "  -V, --version        library version\n\n"
            "Output: DIR/amplitude.csv (t, t*, both amplitudes, energies, x-momentum, density\n"
            "deviation per sample), DIR/snapshots/snap_NNNNNN.h5 with DIR/snapshots.xdmf\n"
            "(open in ParaView/VisIt), DIR/checkpoint.h5 (the state at the last snapshot),\n"
            "DIR/summary.json (parameters, theory, growth rates, status, wall time).\n\n"
            "Case keys: every library parameter (below) and the runner's own:\n");
    run_opts_help(f);
    fprintf(f, "\nLibrary parameters (name [units] default, range):\n");
    for (int p = 0; p < khsph_param_count(); p++) {
        double def, lo, hi;
        khsph_param_info((khsph_param)p, &def, &lo, &hi, NULL);
        fprintf(f, "  %-22s [%s] %g, [%g, %g]: %s\n", khsph_param_name((khsph_param)p),
                khsph_param_units((khsph_param)p), def, lo, hi,
                khsph_param_description((khsph_param)p));
    }
    fprintf(f, "\nExit status: 0 ok, 1 simulation failed, 2 bad input, 130 interrupted.\n");
}

/* amplitude.csv's columns (resume_outputs checks the count and names) */
static const char CSV_HEADER[] = "step,t,tstar,amplitude,amplitude_halfheight,kinetic_energy,"
                                 "potential_energy,momentum_x,density_deviation,roughness\n";

typedef struct run {
    const char *case_path, *out;
    run_opts o;
    khsph_system *sys;
    FILE *csv;
    size_t nsamp, capsamp;
    double *ts, *amp;
    char **snap_names;
    double *snap_t;
    size_t *snap_n;
    size_t nsnap;
    double wall;
    double max_dev;       /* largest density deviation sampled */
    double amp_jump;      /* largest relative jump of the amplitude between samples */
    double nb0, nb_max;   /* most neighbours of a particle: at the start, and ever */
    const char *status;
    char message[1200];
    int64_t steps0;
    /* stop_saturated's scan of the series: largest amplitude and whether
     * `need` was reached over the first sat_seen samples */
    double sat_top;
    int sat_reached;
    size_t sat_seen;
    /* fit_roughness: samples before the first whose roughness exceeded it
     * (nsamp until then), and that sample's t* (NAN: not yet) */
    size_t n_smooth;
    double t_rough, dx, rough_last;
    double amp_floor; /* flow_floor(), fixed at set-up */
} run;

/* The growth is over and measured (key stop_saturated): some sample reached
 * `need` (the fit window's top and twice the start, so the fit window is
 * complete and the amplitude has doubled), and the latest sample is `frac`
 * below the largest so far.  The fits and the doubling time read only samples
 * up to the first one above `need`, so stopping here leaves them unchanged;
 * eq. 22 is taken at the first crossing of its level during the growth (a
 * later crossing, after the saturation, is not a linear growth rate).  Each
 * call reads the samples added since the last one; a restarted run, whose
 * series is read back before its first call, decides the same. */
static int saturated(run *r, double need, double frac)
{
    for (; r->sat_seen < r->nsamp; r->sat_seen++) {
        r->sat_top = fmax(r->sat_top, r->amp[r->sat_seen]);
        r->sat_reached |= r->amp[r->sat_seen] >= need;
    }
    return r->sat_reached && r->nsamp > 0 && r->amp[r->nsamp - 1] <= (1.0 - frac) * r->sat_top;
}

/* seed = flow starts from a flat interface (amplitude 0) and grows as
 * zeta0 (G0 / G) sinh(G t*): the fits start at 0.2 zeta0 H, and amplitude jumps count
 * from there (before, a doubling between samples is the start, not noise).
 * The other seeds start at their amplitude, and fits from it. */
static double flow_floor(const run *r)
{
    double seed = 0.0, z0 = 0.0, H = 0.0;
    khsph_get(r->sys, KHSPH_P_SEED, &seed);
    if (seed != KHSPH_SEED_FLOW)
        return 0.0;
    khsph_get(r->sys, KHSPH_P_ZETA0, &z0);
    khsph_get(r->sys, KHSPH_P_HEIGHT, &H);
    return 0.2 * z0 * H;
}

/* fit_roughness: the growth fits end before the first sample whose
 * grid-scale roughness (KHSPH_DIAG_ROUGHNESS) exceeds fit_roughness dx; from
 * there the vortex sheet's grid-scale modes, grown from round-off, break the
 * interface, and the first mode no longer follows linear theory.  Called
 * after the sample is appended. */
static void note_roughness(run *r, double rough)
{
    r->rough_last = rough;
    if (!isnan(r->t_rough))
        return;
    if (r->o.fit_roughness > 0 && rough > r->o.fit_roughness * r->dx) {
        r->t_rough = r->ts[r->nsamp - 1];
        r->n_smooth = r->nsamp - 1;
    } else {
        r->n_smooth = r->nsamp;
    }
}

/* Append one sample (t*, amplitude) to the series and update what is
 * tracked along it: the largest density deviation, the largest relative
 * amplitude jump (counted from the flow seed's floor up) and the roughness
 * limit.  Used by a new sample and by the rows read back on --restart. */
static int push_sample(run *r, double ts, double amp, double dev, double rough)
{
    if (r->nsamp == r->capsamp) {
        size_t cap = r->capsamp ? 2 * r->capsamp : 1024;
        double *a = realloc(r->ts, cap * sizeof *a);
        if (!a)
            return -1;
        r->ts = a;
        if (!(a = realloc(r->amp, cap * sizeof *a)))
            return -1;
        r->amp = a;
        r->capsamp = cap;
    }
    r->ts[r->nsamp] = ts;
    r->amp[r->nsamp++] = amp;
    r->max_dev = fmax(r->max_dev, dev);
    note_roughness(r, rough);
    if (r->nsamp > 1 && r->amp[r->nsamp - 2] > 0 && r->amp[r->nsamp - 2] >= r->amp_floor)
        r->amp_jump = fmax(r->amp_jump, fabs(amp / r->amp[r->nsamp - 2] - 1.0));
    return 0;
}

static int sample(run *r)
{
    double t, ts, v[7];
    int64_t step;
    khsph_time(r->sys, &t);
    khsph_tstar(r->sys, &ts);
    khsph_step_count(r->sys, &step);
    const khsph_diag d[7] = {KHSPH_DIAG_AMPLITUDE, KHSPH_DIAG_AMPLITUDE_HALFHEIGHT,
                             KHSPH_DIAG_KINETIC_ENERGY, KHSPH_DIAG_POTENTIAL_ENERGY,
                             KHSPH_DIAG_MOMENTUM_X, KHSPH_DIAG_DENSITY_DEVIATION,
                             KHSPH_DIAG_ROUGHNESS};
    for (int k = 0; k < 7; k++)
        if (khsph_get_diag(r->sys, d[k], &v[k]) != KHSPH_OK)
            return -1;
    fprintf(r->csv, "%lld,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n",
            (long long)step, t, ts, v[0], v[1], v[2], v[3], v[4], v[5], v[6]);
    if (fflush(r->csv) != 0 || ferror(r->csv))
        return -1;
    if (push_sample(r, ts, v[0], v[5], v[6]) != 0)
        return -1;
    double nb;
    if (khsph_get_diag(r->sys, KHSPH_DIAG_MAX_NEIGHBOURS, &nb) == KHSPH_OK) {
        if (r->nb0 <= 0)
            r->nb0 = nb;
        r->nb_max = fmax(r->nb_max, nb);
    }
    return 0;
}

static int add_snapshot_name(run *r, const char *rel, double ts, size_t n);

static int snapshot(run *r, char *err, size_t errlen)
{
    char rel[64], path[4200], xdmf[4200];
    snprintf(rel, sizeof rel, "snapshots/snap_%06zu.h5", r->nsnap);
    snprintf(path, sizeof path, "%s/%s", r->out, rel);
    khsph_snapshot *s;
    int rc = khsph_snapshot_from_system(r->sys, &s);
    if (rc != KHSPH_OK) {
        snprintf(err, errlen, "snapshot: %s", khsph_errmsg(r->sys));
        return -1;
    }
    rc = khsph_snapshot_write(s, path, err, errlen);
    double ts;
    size_t n;
    khsph_snapshot_get_time(s, NULL, &ts, NULL);
    khsph_snapshot_count(s, &n);
    khsph_snapshot_free(s);
    if (rc != KHSPH_OK)
        return -1;
    if (add_snapshot_name(r, rel, ts, n) != 0) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    snprintf(xdmf, sizeof xdmf, "%s/snapshots.xdmf", r->out);
    if (khsph_xdmf_write(xdmf, r->nsnap, (const char *const *)r->snap_names, r->snap_t,
                         r->snap_n, err, errlen) != KHSPH_OK)
        return -1;
    char ckpt[4200];
    snprintf(ckpt, sizeof ckpt, "%s/checkpoint.h5", r->out);
    return khsph_checkpoint_write(r->sys, ckpt, err, errlen) == KHSPH_OK ? 0 : -1;
}

static int add_snapshot_name(run *r, const char *rel, double ts, size_t n)
{
    char **names = realloc(r->snap_names, (r->nsnap + 1) * sizeof *names);
    double *tt = names ? realloc(r->snap_t, (r->nsnap + 1) * sizeof *tt) : NULL;
    size_t *nn = tt ? realloc(r->snap_n, (r->nsnap + 1) * sizeof *nn) : NULL;
    if (names)
        r->snap_names = names;
    if (tt)
        r->snap_t = tt;
    if (!nn)
        return -1;
    r->snap_n = nn;
    r->snap_names[r->nsnap] = strdup(rel);
    r->snap_t[r->nsnap] = ts;
    r->snap_n[r->nsnap++] = n;
    return 0;
}

/* Rows of amplitude.csv up to the checkpoint's step, for the rewrite. */
typedef struct rows_ctx {
    const csv_table *t;
    size_t keep;
} rows_ctx;

static int fill_rows(FILE *f, const void *ctx)
{
    const rows_ctx *c = ctx;
    fputs(CSV_HEADER, f);
    for (size_t i = 0; i < c->keep; i++) {
        const double *d = c->t->data + i * (size_t)c->t->ncol;
        fprintf(f, "%lld", (long long)d[0]);
        for (int k = 1; k < c->t->ncol; k++)
            fprintf(f, ",%.17g", d[k]);
        fputc('\n', f);
    }
    return ferror(f) ? -1 : 0;
}

/* Continue an earlier run in r->out from the checkpoint now in r->sys: keep
 * its amplitude rows and snapshots up to the checkpoint's step. */
static int resume_outputs(run *r, const char *csvpath, char *err, size_t errlen)
{
    int64_t step0;
    khsph_step_count(r->sys, &step0);
    csv_table t;
    if (csv_read(csvpath, &t, err, errlen) != 0)
        return -1;
    enum { NC = 10 };
    if (t.ncol != NC || csv_column(&t, "tstar") != 2 || csv_column(&t, "amplitude") != 3 ||
        csv_column(&t, "roughness") != 9) {
        csv_free(&t);
        snprintf(err, errlen, "%.900s: not an amplitude.csv of this khsph-run (%d columns, "
                 "the last 'roughness'; a run of an older version cannot be continued)",
                 csvpath, NC);
        return -1;
    }
    rows_ctx c = {&t, 0};
    while (c.keep < t.nrow && t.data[c.keep * NC] <= (double)step0)
        c.keep++;
    int rc = write_atomic(csvpath, fill_rows, &c, err, errlen);
    for (size_t i = 0; rc == 0 && i < c.keep; i++) {
        const double *d = t.data + i * NC;
        if (push_sample(r, d[2], d[3], d[8], d[9]) != 0) {
            snprintf(err, errlen, "out of memory");
            rc = -1;
        }
    }
    csv_free(&t);
    /* snapshots up to the checkpoint's step */
    for (size_t k = 0; rc == 0; k++) {
        char rel[64], path[4200];
        snprintf(rel, sizeof rel, "snapshots/snap_%06zu.h5", k);
        snprintf(path, sizeof path, "%s/%s", r->out, rel);
        khsph_snapshot *s;
        if (khsph_snapshot_read(path, &s, err, errlen) != KHSPH_OK)
            break;
        double ts;
        int64_t st;
        size_t n;
        khsph_snapshot_get_time(s, NULL, &ts, &st);
        khsph_snapshot_count(s, &n);
        khsph_snapshot_free(s);
        if (st > step0)
            break;
        if (add_snapshot_name(r, rel, ts, n) != 0) {
            snprintf(err, errlen, "out of memory");
            rc = -1;
        }
    }
    return rc;
}

static void json_key(FILE *f, const char *k) { fprintf(f, "  \"%s\": ", k); }

/* One fit of summary.json's "growth": its rate, window and model, or null. */
static void json_fit(FILE *f, const char *name, int ok, double G, double t0, double t1,
                     double lo, double hi, const char *model)
{
    fprintf(f, ",\n    \"%s\": ", name);
    if (ok)
        fprintf(f, "{\"G\": %.17g, \"tstar_from\": %.17g, \"tstar_to\": %.17g, \"amp_from\": "
                   "%.17g, \"amp_to\": %.17g, \"model\": \"%s\"}",
                G, t0, t1, lo, hi, model);
    else
        fprintf(f, "null");
}

static int write_summary(FILE *f, const void *ctx)
{
    const run *r = ctx;
    double v, t, ts, gi = NAN, gw = NAN, zeta0 = r->nsamp ? r->amp[0] : NAN;
    int64_t steps;
    size_t n;
    khsph_time(r->sys, &t);
    khsph_tstar(r->sys, &ts);
    khsph_step_count(r->sys, &steps);
    khsph_particle_count(r->sys, &n);
    khsph_linear_growth(r->sys, &gi, &gw);
    double H;
    khsph_get(r->sys, KHSPH_P_HEIGHT, &H);
    fprintf(f, "{\n");
    json_key(f, "case");
    json_string(f, r->case_path);
    fprintf(f, ",\n");
    json_key(f, "status");
    json_string(f, r->status);
    fprintf(f, ",\n");
    json_key(f, "message");
    json_string(f, r->message);
    fprintf(f, ",\n  \"library_version\": \"%s\",\n", khsph_version_string());
    fprintf(f, "  \"parameters\": {");
    for (int p = 0; p < khsph_param_count(); p++) {
        khsph_get(r->sys, (khsph_param)p, &v);
        fprintf(f, "%s\n    \"%s\": ", p ? "," : "", khsph_param_name((khsph_param)p));
        json_number(f, v);
    }
    fprintf(f, "\n  },\n  \"runner\": {\"t_star_end\": %.17g, \"snapshot_every\": %.17g, "
               "\"stop_amplitude\": %.17g, \"stop_saturated\": %.17g, \"sample_every\": %.17g, "
               "\"fit_hi\": %.17g, \"eq22_level\": %.17g, \"fit_roughness\": %.17g, "
               "\"stop_roughness\": %.17g, \"scheme\": \"%s\"},\n",
            r->o.t_star_end, r->o.snapshot_every, r->o.stop_amplitude, r->o.stop_saturated,
            r->o.sample_every, r->o.fit_hi, r->o.eq22_level, r->o.fit_roughness,
            r->o.stop_roughness, run_scheme_name(r->o.scheme));
    khsph_get(r->sys, KHSPH_P_RICHARDSON, &v);
    json_key(f, "richardson");
    json_number(f, v);
    fprintf(f, ",\n  \"theory\": {\"G_e\": ");
    json_number(f, gi);
    fprintf(f, ", \"G_e_walls\": ");
    json_number(f, gw);
    fprintf(f, ", \"note\": \"G = Im(omega) H / |U1-U2|; G_e for unbounded layers (eq. 20), "
               "G_e_walls with walls at H/2\"},\n");
    /* growth rates */
    double g22 = NAN, t22 = NAN, gc = NAN, ge = NAN, gs = NAN, c0 = NAN, c1 = NAN, s0 = NAN,
           s1 = NAN;
    const double lo = r->amp_floor > 0.0 ? r->amp_floor : zeta0;
    /* the fits read the samples before the roughness limit (all without one) */
    const size_t nf = r->n_smooth;
    int ok22 = r->nsamp > 1 && khsph_growth_eq22(r->ts, r->amp, r->nsamp, zeta0,
                                                 r->o.eq22_level * H, &g22, &t22) == KHSPH_OK;
    int okc = nf > 1 && khsph_fit_growth(r->ts, r->amp, nf, lo, r->o.fit_hi * H,
                                               KHSPH_FIT_COSH, &gc, &c0, &c1) == KHSPH_OK;
    int oke = nf > 1 && khsph_fit_growth(r->ts, r->amp, nf, lo, r->o.fit_hi * H,
                                               KHSPH_FIT_EXP, &ge, NULL, NULL) == KHSPH_OK;
    int oks = r->amp_floor > 0.0 && nf > 1 &&
              khsph_fit_growth(r->ts, r->amp, nf, lo, r->o.fit_hi * H, KHSPH_FIT_SINH, &gs,
                               &s0, &s1) == KHSPH_OK;
    /* the rate that matches the start: cosh for the displacement seed, exp for
     * the mode, sinh for the flow seed */
    double seed = 0.0;
    khsph_get(r->sys, KHSPH_P_SEED, &seed);
    const int use = seed == KHSPH_SEED_EIGENMODE ? 1 : seed == KHSPH_SEED_FLOW ? 2 : 0;
    static const char *const from[] = {"fit_cosh", "fit_exp", "fit_sinh"};
    const int fit_ok[] = {okc, oke, oks};
    const double fit_g[] = {gc, ge, gs};
    const int okr = fit_ok[use];
    const double gref = okr ? fit_g[use] : NAN;
    fprintf(f, "  \"growth\": {\n    \"zeta0\": ");
    json_number(f, zeta0);
    fprintf(f, ",\n    \"eq22\": ");
    if (ok22) {
        fprintf(f, "{\"G_n\": %.17g, \"tstar\": %.17g, \"level\": %.17g}", g22, t22,
                r->o.eq22_level * H);
    } else {
        fprintf(f, "null");
    }
    json_fit(f, "fit_cosh", okc, gc, c0, c1, lo, r->o.fit_hi * H, "a exp(G t*) + b exp(-G t*)");
    fprintf(f, ",\n    \"fit_exp\": ");
    if (oke)
        fprintf(f, "{\"G\": %.17g, \"tstar_from\": %.17g, \"tstar_to\": %.17g, \"model\": "
                   "\"a exp(G t*)\"}", ge, c0, c1);
    else
        fprintf(f, "null");
    json_fit(f, "fit_sinh", oks, gs, s0, s1, lo, r->o.fit_hi * H, "a sinh(G t*)");
    fprintf(f, ",\n    \"roughness_limit\": ");
    if (r->o.fit_roughness > 0) {
        fprintf(f, "{\"level\": %.17g, \"tstar\": ", r->o.fit_roughness * r->dx);
        json_number(f, r->t_rough);
        fprintf(f, ", \"note\": \"the fits read only samples before t*\"}");
    } else {
        fprintf(f, "null");
    }
    fprintf(f, ",\n    \"rate\": ");
    if (okr)
        fprintf(f, "{\"G\": %.17g, \"from\": \"%s\"}", gref, from[use]);
    else
        fprintf(f, "null");
    fprintf(f, "\n  },\n");
    /* stable but wrong?  indicators a user can check */
    int compressible = r->max_dev > 0.01, jumpy = r->amp_jump > 0.05;
    int clumped = r->nb0 > 0 && r->nb_max > 1.5 * r->nb0;
    int off = okr && isfinite(gw) && gw > 0 && fabs(gref / gw - 1.0) > 0.2;
    fprintf(f, "  \"quality\": {\"max_density_deviation\": ");
    json_number(f, r->max_dev);
    fprintf(f, ", \"max_amplitude_jump\": ");
    json_number(f, r->amp_jump);
    fprintf(f, ", \"max_neighbours\": ");
    json_number(f, r->nb_max);
    double flips = 0.0;
    khsph_get_diag(r->sys, KHSPH_DIAG_WALL_REFLECTIONS, &flips);
    fprintf(f, ", \"wall_reflections\": ");
    json_number(f, flips);
    fprintf(f, ", \"warnings\": [");
    int nw = 0;
    if (flips > 0)
        fprintf(f, "%s\"%.0f wall reflections: particles reached a wall (walls = reflect kept "
                   "them in the box)\"", nw++ ? ", " : "", flips);
    if (compressible)
        fprintf(f, "%s\"density deviation %.3g above the weakly-compressible 1 %%\"", nw++ ? ", " : "",
                r->max_dev);
    if (jumpy)
        fprintf(f, "%s\"amplitude jumped by %.0f %% between samples (interface noise)\"",
                nw++ ? ", " : "", 100 * r->amp_jump);
    if (clumped)
        fprintf(f, "%s\"particle clumping: %.0f neighbours for one particle, %.0f at the start\"",
                nw++ ? ", " : "", r->nb_max, r->nb0);
    if (off)
        fprintf(f, "%s\"fitted growth rate %.3g is %+.0f %% from linear theory %.3g\"", nw++ ? ", " : "",
                gref, 100 * (gref / gw - 1.0), gw);
    fprintf(f, "]},\n");
    fprintf(f, "  \"steps\": %lld,\n  \"time\": %.17g,\n  \"tstar\": %.17g,\n  \"particles\": %zu,\n",
            (long long)steps, t, ts, n);
    fprintf(f, "  \"wall_seconds\": %.6g,\n  \"particle_steps_per_second\": ", r->wall);
    json_number(f, r->wall > 0 ? (double)(steps - r->steps0) * (double)n / r->wall : NAN);
    fprintf(f, ",\n  \"snapshots\": [");
    for (size_t k = 0; k < r->nsnap; k++)
        fprintf(f, "%s\"%s\"", k ? ", " : "", r->snap_names[k]);
    fprintf(f, "]\n}\n");
    return ferror(f) ? -1 : 0;
}

static void progress(const run *r, double t0, int64_t steps0)
{
    double ts, el = now() - t0;
    int64_t st;
    khsph_tstar(r->sys, &ts);
    khsph_step_count(r->sys, &st);
    double frac = r->o.t_star_end > 0 ? ts / r->o.t_star_end : 1.0;
    double rate = el > 0 ? (double)(st - steps0) / el : 0.0;
    double left = frac > 0 ? el * (1.0 - frac) / frac : 0.0;
    fprintf(stderr, "\rt* %.3f / %.3f (%5.1f%%)  %.0f steps/s  %d:%02d left   ", ts,
            r->o.t_star_end, 100.0 * frac, rate, (int)(left / 60), (int)fmod(left, 60.0));
}

int main(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"set", required_argument, NULL, 's'}, {"out", required_argument, NULL, 'o'},
        {"restart", required_argument, NULL, 'r'},
        {"progress", no_argument, NULL, 'p'},  {"quiet", no_argument, NULL, 'q'},
        {"help", no_argument, NULL, 'h'},      {"version", no_argument, NULL, 'V'},
        {NULL, 0, NULL, 0}};
    char **sets = calloc((size_t)argc, sizeof *sets);
    int nsets = 0, show = isatty(2), c;
    run r = {.out = "out", .status = "ok"};
    const char *restart = NULL;
    while ((c = getopt_long(argc, argv, "s:o:r:pqhV", longopts, NULL)) != -1) {
        switch (c) {
        case 's': sets[nsets++] = optarg; break;
        case 'o': r.out = optarg; break;
        case 'r': restart = optarg; break;
        case 'p': show = 1; break;
        case 'q': show = -1; break;
        case 'h': usage(stdout); free(sets); return 0;
        case 'V': printf("khsph-run (libkhsph %s)\n", khsph_version_string()); free(sets); return 0;
        default:
            fprintf(stderr, "khsph-run: try 'khsph-run --help'\n");
            free(sets);
            return EXIT_BAD_INPUT;
        }
    }
    if (optind != argc - 1) {
        fprintf(stderr, "khsph-run: expected one case file (try --help)\n");
        free(sets);
        return EXIT_BAD_INPUT;
    }
    show = show > 0;
    r.case_path = argv[optind];
    char err[1024];
    run_opts_defaults(&r.o);
    if (khsph_create(&r.sys) != KHSPH_OK) {
        fprintf(stderr, "khsph-run: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    int rc = case_load(r.case_path, r.sys, &r.o, sets, nsets, err, sizeof err);
    free(sets);
    if (rc) {
        fprintf(stderr, "khsph-run: %s\n", err);
        khsph_destroy(r.sys);
        return rc;
    }
    if (restart) {
        /* the checkpoint's parameters replace the case file's library keys */
        khsph_system *fresh = NULL;
        if (khsph_create(&fresh) != KHSPH_OK ||
            khsph_restart(fresh, restart, err, sizeof err) != KHSPH_OK) {
            fprintf(stderr, "khsph-run: --restart: %s\n", fresh ? err : "out of memory");
            khsph_destroy(fresh);
            khsph_destroy(r.sys);
            return EXIT_BAD_INPUT;
        }
        khsph_destroy(r.sys);
        r.sys = fresh;
    } else if (khsph_setup_khi(r.sys) != KHSPH_OK) {
        fprintf(stderr, "khsph-run: %s: %s\n", r.case_path, khsph_errmsg(r.sys));
        khsph_destroy(r.sys);
        return EXIT_BAD_INPUT;
    }
    double nx_, L_;
    khsph_get(r.sys, KHSPH_P_NX, &nx_);
    khsph_get(r.sys, KHSPH_P_LENGTH, &L_);
    r.dx = L_ / nx_;
    r.t_rough = NAN;
    r.amp_floor = flow_floor(&r);
    char snapdir[4200], csvpath[4200], sumpath[4200];
    snprintf(snapdir, sizeof snapdir, "%s/snapshots", r.out);
    snprintf(csvpath, sizeof csvpath, "%s/amplitude.csv", r.out);
    snprintf(sumpath, sizeof sumpath, "%s/summary.json", r.out);
    if (restart && resume_outputs(&r, csvpath, err, sizeof err) != 0) {
        fprintf(stderr, "khsph-run: --restart: %s\n", err);
        khsph_destroy(r.sys);
        return EXIT_BAD_INPUT;
    }
    if (ensure_dir(r.out, err, sizeof err) || ensure_dir(snapdir, err, sizeof err) ||
        !(r.csv = fopen(csvpath, restart ? "a" : "w"))) {
        fprintf(stderr, "khsph-run: %s\n", r.csv || *err ? err : "cannot create amplitude.csv");
        khsph_destroy(r.sys);
        return EXIT_BAD_INPUT;
    }
    if (!restart)
        fputs(CSV_HEADER, r.csv);
    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);
    /* a write past a file-size limit fails with EFBIG and is reported,
     * instead of the signal killing the run mid-write */
    signal(SIGXFSZ, SIG_IGN);

    double U, H;
    khsph_get(r.sys, KHSPH_P_VELOCITY, &U);
    khsph_get(r.sys, KHSPH_P_HEIGHT, &H);
    const double t_of_tstar = U > 0 ? H / (2.0 * U) : NAN; /* t = t* H / |U1-U2| */
    if (!(t_of_tstar > 0)) {
        fprintf(stderr, "khsph-run: %s: velocity must be > 0 to run to a t*\n", r.case_path);
        khsph_destroy(r.sys);
        fclose(r.csv);
        return EXIT_BAD_INPUT;
    }
    double t0 = now();
    int exit_code = 0, io_failed = 0;
    khsph_step_count(r.sys, &r.steps0);
    double next_snap = r.o.snapshot_every > 0 ? r.o.snapshot_every : INFINITY;
    if (restart) { /* the checkpoint is the state right after a sample and a snapshot */
        double ts0;
        khsph_tstar(r.sys, &ts0);
        while (next_snap <= ts0 * (1 + 1e-12))
            next_snap += r.o.snapshot_every;
    } else if (sample(&r) || snapshot(&r, err, sizeof err)) {
        fprintf(stderr, "khsph-run: output: %s\n", *err ? err : "cannot write amplitude.csv");
        io_failed = 1;
    }
    double last_print = 0.0;
    int snap_taken = 1;
    while (!io_failed) {
        double ts, t;
        khsph_tstar(r.sys, &ts);
        if (ts >= r.o.t_star_end * (1 - 1e-12))
            break;
        if (stop_signal) {
            r.status = "interrupted";
            snprintf(r.message, sizeof r.message, "stopped by signal %d at t* = %.6g",
                     (int)stop_signal, ts);
            exit_code = EXIT_INTERRUPTED;
            break;
        }
        /* advance up to sample_every steps, landing exactly on the next event */
        double target = fmin(next_snap, r.o.t_star_end) * t_of_tstar;
        int srv = KHSPH_OK;
        for (int k = 0; k < (int)r.o.sample_every && srv == KHSPH_OK; k++) {
            double dt;
            khsph_time(r.sys, &t);
            khsph_dt(r.sys, &dt);
            if (t + dt >= target * (1 - 1e-12)) {
                srv = khsph_advance_to(r.sys, target);
                break;
            }
            srv = khsph_step(r.sys, 1);
        }
        if (srv != KHSPH_OK) {
            r.status = "unstable";
            snprintf(r.message, sizeof r.message, "%s: %s", khsph_errname(srv),
                     khsph_errmsg(r.sys));
            exit_code = EXIT_SIM_FAILED;
            snap_taken = 0;
            break;
        }
        if (sample(&r)) {
            fprintf(stderr, "khsph-run: cannot write %s\n", csvpath);
            io_failed = 1;
            break;
        }
        snap_taken = 0;
        khsph_tstar(r.sys, &ts);
        if (ts >= next_snap * (1 - 1e-12)) {
            if (snapshot(&r, err, sizeof err)) {
                fprintf(stderr, "khsph-run: output: %s\n", err);
                io_failed = 1;
                break;
            }
            snap_taken = 1;
            next_snap += r.o.snapshot_every;
        }
        if (r.o.stop_amplitude > 0 && r.amp[r.nsamp - 1] > r.o.stop_amplitude * H) {
            snprintf(r.message, sizeof r.message, "amplitude %.4g reached stop_amplitude = %g H",
                     r.amp[r.nsamp - 1], r.o.stop_amplitude);
            break;
        }
        if (r.o.stop_roughness > 0 && r.rough_last > r.o.stop_roughness * r.dx) {
            snprintf(r.message, sizeof r.message,
                     "interface roughness %.3g dx reached stop_roughness = %g dx",
                     r.rough_last / r.dx, r.o.stop_roughness);
            break;
        }
        if (r.o.stop_saturated > 0 &&
            saturated(&r, fmax(r.o.fit_hi * H, 2.0 * r.amp[0]), r.o.stop_saturated)) {
            snprintf(r.message, sizeof r.message,
                     "amplitude %.4g saturated: %g below its peak %.4g after passing fit_hi = %g H "
                     "and twice its start (stop_saturated)",
                     r.amp[r.nsamp - 1], r.o.stop_saturated, r.sat_top, r.o.fit_hi);
            break;
        }
        if (show && now() - last_print > 0.5) {
            progress(&r, t0, r.steps0);
            last_print = now();
        }
    }
    if (show)
        fprintf(stderr, "\n");
    /* the last (good) state always ends up in a snapshot */
    if (!io_failed && !snap_taken && snapshot(&r, err, sizeof err)) {
        fprintf(stderr, "khsph-run: output: %s\n", err);
        io_failed = 1;
    }
    r.wall = now() - t0;
    if (io_failed) {
        r.status = "output_failed";
        snprintf(r.message, sizeof r.message, "%s", err);
    }
    if (fclose(r.csv) != 0 && !io_failed) {
        fprintf(stderr, "khsph-run: cannot write %s\n", csvpath);
        io_failed = 1;
    }
    if (write_atomic(sumpath, write_summary, &r, err, sizeof err) != 0) {
        fprintf(stderr, "khsph-run: %s\n", err);
        io_failed = 1;
    }
    if (exit_code == EXIT_SIM_FAILED)
        fprintf(stderr, "khsph-run: simulation failed: %s\n", r.message);
    else if (exit_code == 0 && !io_failed && show)
        fprintf(stderr, "khsph-run: done, results in %s\n", r.out);
    for (size_t k = 0; k < r.nsnap; k++)
        free(r.snap_names[k]);
    free(r.snap_names);
    free(r.snap_t);
    free(r.snap_n);
    free(r.ts);
    free(r.amp);
    khsph_destroy(r.sys);
    return io_failed ? EXIT_BAD_INPUT : exit_code;
}
