/* khsph-amplitude -- interface amplitude history and growth rates of a run,
 * from khsph snapshots or from CSV particle data of any code.
 *
 *   khsph-amplitude [options] FILE...
 */
#include "common.h"

#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: khsph-amplitude [options] FILE...\n"
            "Interface amplitude history and growth rate (paper's eq. 22 and exponential fits)\n"
            "next to linear theory, from khsph snapshots (.h5) or CSV particle files.\n\n"
            "CSV files: a header row naming the columns; x, y and phase (1 light/upper,\n"
            "2 heavy/lower) are required; a t [s] or tstar column groups rows into times, or a\n"
            "file holds one time given by a '# tstar = VALUE' (or '# t = VALUE') line or --time.\n"
            "Other columns: vx, vy, density, pressure, mass, id. With mass and density the\n"
            "particle volume is mass/density, else every particle has volume L H / n.\n\n"
            "options:\n"
            "      --fit-lo A        bottom of the fit window, fraction of H (default: the\n"
            "                        amplitude at the first time)\n"
            "      --fit-hi A        top of the fit window, fraction of H (default 0.05)\n"
            "      --level A         eq. 22 amplitude, fraction of H (default 0.1)\n"
            "      --zeta0 A         zeta0 of eq. 22, fraction of H (default: first amplitude)\n"
            "      --density-ratio R, --richardson RI\n"
            "                        for the theory (default: from the snapshots; required for CSV)\n"
            "      --length L, --height H, --velocity U\n"
            "                        box and U for CSV data (defaults 1, 1, 0.5)\n"
            "      --time TSTAR      t* of a single CSV file without time\n"
            "      --csv | --json    machine-readable output instead of the table\n"
            "  -o, --output FILE     write there instead of standard output\n"
            "  -h, --help, -V, --version\n\n"
            "Amplitude: zeta = (2/L)|sum_{heavy} V_i exp(-i k x_i)|, the first Fourier mode of the\n"
            "interface height (independent of where the crest has drifted); halfheight: half the\n"
            "spread of column heights (columns of 2 dx). Fits: 'cosh' is\n"
            "zeta = a exp(G t*) + b exp(-G t*) (the linear response to a displacement-only\n"
            "start), 'exp' is zeta = a exp(G t*). Theory: G_e = G0 sqrt(1 - Ri) (eq. 20) and with\n"
            "the walls at H/2, G0 sqrt(1 - Ri tanh(kH/2)).\n"
            "Exit status: 0 ok, 2 bad input.\n");
}

enum { O_FITLO = 256, O_FITHI, O_LEVEL, O_ZETA0, O_RATIO, O_RI, O_LEN, O_HEI, O_VEL, O_TIME,
       O_CSV, O_JSON };

static int num_arg(const char *name, const char *s, double *v)
{
    if (parse_double(s, v) != 0) {
        fprintf(stderr, "khsph-amplitude: --%s: '%s' is not a number\n", name, s);
        return -1;
    }
    return 0;
}

typedef struct result {
    size_t n;
    double *ts, *zeta, *hh;
    double ratio, ri, L, H, zeta0, level, lo, hi;
    double ge, gw, g22, t22, gc, gc0, gc1, gex;
    int ok22, okc, oke;
} result;

static void print_table(FILE *f, const result *r)
{
    fprintf(f, "%10s %14s %14s\n", "t*", "zeta/H", "halfheight/H");
    for (size_t i = 0; i < r->n; i++)
        fprintf(f, "%10.5f %14.6f %14.6f\n", r->ts[i], r->zeta[i] / r->H, r->hh[i] / r->H);
    fprintf(f, "\ndensity ratio %g, Ri %g\n", r->ratio, r->ri);
    fprintf(f, "linear theory       G_e = %.4f (unbounded), %.4f (walls at H/2)\n", r->ge, r->gw);
    if (r->okc)
        fprintf(f, "fit cosh            G   = %.4f over t* %.4f..%.4f (zeta %.4f..%.4f H), "
                   "%+.1f%% vs G_e walls\n",
                r->gc, r->gc0, r->gc1, r->lo / r->H, r->hi / r->H, 100 * (r->gc / r->gw - 1));
    else
        fprintf(f, "fit cosh            not enough samples in the window\n");
    if (r->oke)
        fprintf(f, "fit exp             G   = %.4f (same window; biased low for a cosh start)\n",
                r->gex);
    if (r->ok22)
        fprintf(f, "eq. 22 (secant)     G_n = %.4f at t* = %.4f (zeta = %.3f H, zeta0 = %.4f H)\n",
                r->g22, r->t22, r->level / r->H, r->zeta0 / r->H);
    else
        fprintf(f, "eq. 22 (secant)     amplitude never reached %.3f H\n", r->level / r->H);
}

static void print_csv(FILE *f, const result *r)
{
    fprintf(f, "tstar,amplitude,amplitude_halfheight\n");
    for (size_t i = 0; i < r->n; i++)
        fprintf(f, "%.17g,%.17g,%.17g\n", r->ts[i], r->zeta[i], r->hh[i]);
}

static void print_json(FILE *f, const result *r)
{
    fprintf(f, "{\n  \"density_ratio\": ");
    json_number(f, r->ratio);
    fprintf(f, ",\n  \"richardson\": ");
    json_number(f, r->ri);
    fprintf(f, ",\n  \"theory\": {\"G_e\": ");
    json_number(f, r->ge);
    fprintf(f, ", \"G_e_walls\": ");
    json_number(f, r->gw);
    fprintf(f, "},\n  \"fit_cosh\": ");
    if (r->okc)
        fprintf(f, "{\"G\": %.17g, \"tstar_from\": %.17g, \"tstar_to\": %.17g, \"amp_from\": "
                   "%.17g, \"amp_to\": %.17g}", r->gc, r->gc0, r->gc1, r->lo, r->hi);
    else
        fprintf(f, "null");
    fprintf(f, ",\n  \"fit_exp\": ");
    if (r->oke)
        fprintf(f, "{\"G\": %.17g}", r->gex);
    else
        fprintf(f, "null");
    fprintf(f, ",\n  \"eq22\": ");
    if (r->ok22)
        fprintf(f, "{\"G_n\": %.17g, \"tstar\": %.17g, \"level\": %.17g, \"zeta0\": %.17g}", r->g22,
                r->t22, r->level, r->zeta0);
    else
        fprintf(f, "null");
    fprintf(f, ",\n  \"samples\": [");
    for (size_t i = 0; i < r->n; i++)
        fprintf(f, "%s\n    {\"tstar\": %.17g, \"amplitude\": %.17g, \"amplitude_halfheight\": %.17g}",
                i ? "," : "", r->ts[i], r->zeta[i], r->hh[i]);
    fprintf(f, "\n  ]\n}\n");
}

int main(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"fit-lo", required_argument, NULL, O_FITLO}, {"fit-hi", required_argument, NULL, O_FITHI},
        {"level", required_argument, NULL, O_LEVEL},  {"zeta0", required_argument, NULL, O_ZETA0},
        {"density-ratio", required_argument, NULL, O_RATIO},
        {"richardson", required_argument, NULL, O_RI},
        {"length", required_argument, NULL, O_LEN},   {"height", required_argument, NULL, O_HEI},
        {"velocity", required_argument, NULL, O_VEL}, {"time", required_argument, NULL, O_TIME},
        {"csv", no_argument, NULL, O_CSV},            {"json", no_argument, NULL, O_JSON},
        {"output", required_argument, NULL, 'o'},     {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'V'},          {NULL, 0, NULL, 0}};
    double fit_lo = NAN, fit_hi = 0.05, level = 0.1, zeta0 = NAN, ratio = NAN, ri = NAN;
    int format = 0, c;
    const char *outpath = NULL;
    frame_opts fo;
    frame_opts_defaults(&fo);
    while ((c = getopt_long(argc, argv, "o:hV", longopts, NULL)) != -1) {
        int bad = 0;
        switch (c) {
        case O_FITLO: bad = num_arg("fit-lo", optarg, &fit_lo); break;
        case O_FITHI: bad = num_arg("fit-hi", optarg, &fit_hi); break;
        case O_LEVEL: bad = num_arg("level", optarg, &level); break;
        case O_ZETA0: bad = num_arg("zeta0", optarg, &zeta0); break;
        case O_RATIO: bad = num_arg("density-ratio", optarg, &ratio); break;
        case O_RI: bad = num_arg("richardson", optarg, &ri); break;
        case O_LEN: bad = num_arg("length", optarg, &fo.length); break;
        case O_HEI: bad = num_arg("height", optarg, &fo.height); break;
        case O_VEL: bad = num_arg("velocity", optarg, &fo.velocity); break;
        case O_TIME: bad = num_arg("time", optarg, &fo.time); break;
        case O_CSV: format = 1; break;
        case O_JSON: format = 2; break;
        case 'o': outpath = optarg; break;
        case 'h': usage(stdout); return 0;
        case 'V': printf("khsph-amplitude (libkhsph %s)\n", khsph_version_string()); return 0;
        default: fprintf(stderr, "khsph-amplitude: try --help\n"); return EXIT_BAD_INPUT;
        }
        if (bad)
            return EXIT_BAD_INPUT;
    }
    if (optind >= argc) {
        fprintf(stderr, "khsph-amplitude: no input files (try --help)\n");
        return EXIT_BAD_INPUT;
    }
    if (!(fo.length > 0) || !(fo.height > 0) || !(fo.velocity > 0) || !(fit_hi > 0) ||
        !(level > 0) || (!isnan(fit_lo) && !(fit_lo > 0 && fit_lo < fit_hi))) {
        fprintf(stderr, "khsph-amplitude: --length, --height, --velocity, --fit-hi and --level "
                        "must be > 0, and 0 < --fit-lo < --fit-hi\n");
        return EXIT_BAD_INPUT;
    }
    khsph_snapshot **fr;
    size_t nf;
    char err[1024];
    if (frames_load(argv + optind, argc - optind, &fo, &fr, &nf, err, sizeof err)) {
        fprintf(stderr, "khsph-amplitude: %s\n", err);
        return EXIT_BAD_INPUT;
    }
    result r = {.n = nf, .level = level};
    r.ts = malloc(nf * sizeof *r.ts);
    r.zeta = malloc(nf * sizeof *r.zeta);
    r.hh = malloc(nf * sizeof *r.hh);
    double v;
    r.L = khsph_snapshot_param(fr[0], KHSPH_P_LENGTH, &v) == KHSPH_OK ? v : fo.length;
    r.H = khsph_snapshot_param(fr[0], KHSPH_P_HEIGHT, &v) == KHSPH_OK ? v : fo.height;
    r.ratio = !isnan(ratio) ? ratio
            : khsph_snapshot_param(fr[0], KHSPH_P_DENSITY_RATIO, &v) == KHSPH_OK ? v : NAN;
    r.ri = !isnan(ri) ? ri : khsph_snapshot_param(fr[0], KHSPH_P_RICHARDSON, &v) == KHSPH_OK ? v : NAN;
    int rc = 0;
    for (size_t i = 0; i < nf && rc == 0; i++) {
        khsph_snapshot_get_time(fr[i], NULL, &r.ts[i], NULL);
        if (khsph_snapshot_amplitude(fr[i], &r.zeta[i], &r.hh[i]) != KHSPH_OK) {
            fprintf(stderr, "khsph-amplitude: cannot compute the amplitude of frame %zu\n", i);
            rc = EXIT_BAD_INPUT;
        }
    }
    if (rc == 0 && (isnan(r.ratio) || isnan(r.ri))) {
        fprintf(stderr, "khsph-amplitude: the density ratio and Ri are unknown (CSV input): "
                        "give --density-ratio and --richardson\n");
        rc = EXIT_BAD_INPUT;
    }
    if (rc == 0 && (khsph_theory_growth_rate(r.ratio, r.ri, 0, &r.ge) != KHSPH_OK ||
                    khsph_theory_growth_rate(r.ratio, r.ri, 1, &r.gw) != KHSPH_OK)) {
        fprintf(stderr, "khsph-amplitude: --density-ratio must be > 0 and --richardson >= 0\n");
        rc = EXIT_BAD_INPUT;
    }
    if (rc == 0) {
        r.zeta0 = !isnan(zeta0) ? zeta0 * r.H : r.zeta[0];
        r.lo = !isnan(fit_lo) ? fit_lo * r.H : r.zeta[0];
        r.hi = fit_hi * r.H;
        r.level = level * r.H;
        r.ok22 = khsph_growth_eq22(r.ts, r.zeta, nf, r.zeta0, r.level, &r.g22, &r.t22) == KHSPH_OK;
        r.okc = khsph_fit_growth(r.ts, r.zeta, nf, r.lo, r.hi, KHSPH_FIT_COSH, &r.gc, &r.gc0,
                                 &r.gc1) == KHSPH_OK;
        r.oke = khsph_fit_growth(r.ts, r.zeta, nf, r.lo, r.hi, KHSPH_FIT_EXP, &r.gex, NULL,
                                 NULL) == KHSPH_OK;
        FILE *out = outpath ? fopen(outpath, "w") : stdout;
        if (!out) {
            fprintf(stderr, "khsph-amplitude: cannot create '%s'\n", outpath);
            rc = EXIT_BAD_INPUT;
        } else {
            if (format == 1)
                print_csv(out, &r);
            else if (format == 2)
                print_json(out, &r);
            else
                print_table(out, &r);
            if (ferror(out) || (outpath && fclose(out) != 0)) {
                fprintf(stderr, "khsph-amplitude: cannot write the output\n");
                rc = EXIT_BAD_INPUT;
            }
        }
    }
    free(r.ts);
    free(r.zeta);
    free(r.hh);
    frames_free(fr, nf);
    return rc;
}
