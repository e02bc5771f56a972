/* khsph-amplitude -- interface amplitude history and growth rate of a run,
 * from khsph snapshots or from CSV particle data of any code.  The growth
 * rate is the library's measurement (khsph_growth_of) with the parameters
 * the snapshots recorded.
 *
 *   khsph-amplitude [options] FILE...
 */
#include "frames.h"
#include "json.h"
#include "tool.h"

#include <getopt.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static void usage(FILE *f)
{
    fprintf(f,
            "usage: khsph-amplitude [options] FILE...\n"
            "Interface amplitude history and the growth rate (libkhsph's measurement, the\n"
            "paper's eq. 22) next to linear theory, from khsph snapshots (.h5) or CSV particle\n"
            "files.\n\n"
            "CSV files: a header row naming the columns; x, y and phase (1 light/upper,\n"
            "2 heavy/lower) are required; a t [s] or tstar column groups rows into times, or a\n"
            "file holds one time given by a '# tstar = VALUE' (or '# t = VALUE') line or --time.\n"
            "Other columns: vx, vy, density, pressure, mass, id. With mass and density the\n"
            "particle volume is mass/density, else every particle has volume L H / n.\n\n"
            "The measurement uses the library parameters the snapshots recorded (scheme,\n"
            "seed, fit_lo, fit_hi, fit_roughness, eq22_level, ...); frames without them (CSV)\n"
            "are measured with scheme = paper (a displacement start: the cosh fit from the\n"
            "first amplitude to 0.05 H). The options change them.\n\n"
            "options:\n"
            "      --set KEY=VALUE   a library parameter of the measurement (repeatable), e.g.\n"
            "                        --set fit_hi=0.04 or --set seed=flow\n"
            "      --fit-lo A        = --set fit_lo=A: bottom of the fit window, fraction of H\n"
            "                        (0: the first amplitude)\n"
            "      --fit-hi A        = --set fit_hi=A: top of the fit window, fraction of H\n"
            "      --level A         = --set eq22_level=A: eq. 22 amplitude, fraction of H\n"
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
            "spread of column heights (columns of 2 dx); roughness: the grid-scale modes\n"
            "(wavelengths 4 to 8 dx). Theory: G_e = G0 sqrt(1 - Ri) (eq. 20) and with the walls\n"
            "at H/2, G0 sqrt(1 - Ri tanh(kH/2)).\n"
            "Exit status: 0 ok, 2 bad input.\n");
}

enum { O_SET = 256, O_FITLO, O_FITHI, O_LEVEL, O_RATIO, O_RI, O_LEN, O_HEI, O_VEL, O_TIME,
       O_CSV, O_JSON };

typedef struct series {
    size_t n;
    double *ts, *zeta, *hh, *rough;
    double v[KHSPH_GROWTH_COUNT_]; /* the measurement by the seed's model */
    double fit[3][KHSPH_GROWTH_COUNT_]; /* by each model */
    int ok;                        /* a rate was measured */
    double ratio, ri, H;
    const khsph_system *settings;
} series;

static void print_table(FILE *f, const series *r)
{
    const double *v = r->v, H = r->H;
    fprintf(f, "%10s %14s %14s %14s\n", "t*", "zeta/H", "halfheight/H", "roughness/H");
    for (size_t i = 0; i < r->n; i++)
        fprintf(f, "%10.5f %14.6f %14.6f %14.3e\n", r->ts[i], r->zeta[i] / H, r->hh[i] / H,
                r->rough[i] / H);
    fprintf(f, "\ndensity ratio %g, Ri %g\n", r->ratio, r->ri);
    fprintf(f, "linear theory       G_e = %.4f (unbounded), %.4f (walls at H/2)\n",
            v[KHSPH_GROWTH_THEORY_UNBOUNDED], v[KHSPH_GROWTH_THEORY]);
    if (r->ok)
        fprintf(f, "fit %-15s G   = %.4f over t* %.4f..%.4f (zeta %.4f..%.4f H), %+.1f%% vs "
                   "G_e walls\n",
                khsph_fit_model_name((int)v[KHSPH_GROWTH_MODEL]), v[KHSPH_GROWTH_RATE],
                v[KHSPH_GROWTH_TSTAR_FROM], v[KHSPH_GROWTH_TSTAR_TO], v[KHSPH_GROWTH_AMP_FROM] / H,
                v[KHSPH_GROWTH_AMP_TO] / H, 100 * (v[KHSPH_GROWTH_RATE] / v[KHSPH_GROWTH_THEORY] - 1));
    else
        fprintf(f, "fit %-15s %s\n", khsph_fit_model_name((int)v[KHSPH_GROWTH_MODEL]),
                khsph_errmsg(r->settings));
    if (isfinite(v[KHSPH_GROWTH_EQ22]))
        fprintf(f, "eq. 22 (secant)     G_n = %.4f at t* = %.4f (zeta = %.3f H, zeta0 = %.4f H)\n",
                v[KHSPH_GROWTH_EQ22], v[KHSPH_GROWTH_EQ22_TSTAR], v[KHSPH_GROWTH_EQ22_LEVEL] / H,
                v[KHSPH_GROWTH_ZETA0] / H);
    else
        fprintf(f, "eq. 22 (secant)     amplitude never reached %.3f H\n",
                v[KHSPH_GROWTH_EQ22_LEVEL] / H);
}

static void print_csv(FILE *f, const series *r)
{
    fprintf(f, "tstar,amplitude,amplitude_halfheight,roughness\n");
    for (size_t i = 0; i < r->n; i++)
        fprintf(f, "%.17g,%.17g,%.17g,%.17g\n", r->ts[i], r->zeta[i], r->hh[i], r->rough[i]);
}

static void json_items(json *j, const char *key, const double *v)
{
    json_object(j, key, 0);
    for (int k = 0; khsph_growth_item_name(k); k++) {
        if (k == KHSPH_GROWTH_MODEL)
            json_string(j, khsph_growth_item_name(k), khsph_fit_model_name((int)v[k]));
        else
            json_number(j, khsph_growth_item_name(k), v[k]);
    }
    json_end(j);
}

static void print_json(FILE *f, const series *r)
{
    json j;
    json_init(&j, f);
    json_object(&j, NULL, 0);
    json_number(&j, "density_ratio", r->ratio);
    json_number(&j, "richardson", r->ri);
    json_object(&j, "theory", 1);
    json_number(&j, "G_e", r->v[KHSPH_GROWTH_THEORY_UNBOUNDED]);
    json_number(&j, "G_e_walls", r->v[KHSPH_GROWTH_THEORY]);
    json_end(&j);
    json_items(&j, "rate", r->v);
    json_object(&j, "fits", 0);
    for (int m = 0; m < 3; m++) {
        json_object(&j, khsph_fit_model_name(m), 1);
        json_number(&j, "rate", r->fit[m][KHSPH_GROWTH_RATE]);
        json_number(&j, "tstar_from", r->fit[m][KHSPH_GROWTH_TSTAR_FROM]);
        json_number(&j, "tstar_to", r->fit[m][KHSPH_GROWTH_TSTAR_TO]);
        json_end(&j);
    }
    json_end(&j);
    json_array(&j, "samples", 0);
    for (size_t i = 0; i < r->n; i++) {
        json_object(&j, NULL, 1);
        json_number(&j, "tstar", r->ts[i]);
        json_number(&j, "amplitude", r->zeta[i]);
        json_number(&j, "amplitude_halfheight", r->hh[i]);
        json_number(&j, "roughness", r->rough[i]);
        json_end(&j);
    }
    json_end(&j);
    json_end(&j);
}

/* The measurement's settings: the parameters the first frame recorded
 * (ri_carrier first; a derived one is skipped), else scheme = paper. */
static int settings_from(khsph_system *sys, const khsph_snapshot *s0)
{
    double v;
    if (khsph_snapshot_param(s0, KHSPH_P_RI_CARRIER, &v) == KHSPH_OK)
        khsph_set(sys, KHSPH_P_RI_CARRIER, v);
    if (khsph_snapshot_param(s0, KHSPH_P_SCHEME, &v) != KHSPH_OK)
        khsph_set(sys, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER);
    for (int p = 0; p < khsph_param_count(); p++) {
        if (khsph_snapshot_param(s0, (khsph_param)p, &v) != KHSPH_OK)
            continue;
        int rc = khsph_set(sys, (khsph_param)p, v);
        if (rc != KHSPH_OK && rc != KHSPH_ERR_DERIVED) {
            fprintf(stderr, "khsph-amplitude: the recorded %s\n", khsph_errmsg(sys));
            return EXIT_BAD_INPUT;
        }
    }
    return 0;
}

/* The command line's parameters (text "key=value"), after the recorded ones. */
static int settings_set(khsph_system *sys, char *const *sets, int nsets)
{
    for (int k = 0; k < nsets; k++) {
        char key[64];
        const char *eq = strchr(sets[k], '=');
        if (!eq || eq == sets[k] || (size_t)(eq - sets[k]) >= sizeof key) {
            fprintf(stderr, "khsph-amplitude: --set: expected key=value, got '%s'\n", sets[k]);
            return EXIT_BAD_INPUT;
        }
        memcpy(key, sets[k], (size_t)(eq - sets[k]));
        key[eq - sets[k]] = '\0';
        if (strcmp(key, "richardson") == 0 && khsph_set_text(sys, "ri_carrier", "sigma") != 0)
            return EXIT_BAD_INPUT;
        if (khsph_set_text(sys, key, eq + 1) != KHSPH_OK) {
            fprintf(stderr, "khsph-amplitude: %s\n", khsph_errmsg(sys));
            return EXIT_BAD_INPUT;
        }
    }
    return 0;
}

static int measure(series *r, khsph_snapshot **fr, size_t nf, khsph_system *sys)
{
    r->n = nf;
    r->ts = malloc(nf * sizeof *r->ts);
    r->zeta = malloc(nf * sizeof *r->zeta);
    r->hh = malloc(nf * sizeof *r->hh);
    r->rough = malloc(nf * sizeof *r->rough);
    if (!r->ts || !r->zeta || !r->hh || !r->rough) {
        fprintf(stderr, "khsph-amplitude: out of memory\n");
        return EXIT_BAD_INPUT;
    }
    for (size_t i = 0; i < nf; i++) {
        khsph_snapshot_get_time(fr[i], NULL, &r->ts[i], NULL);
        if (khsph_snapshot_amplitude(fr[i], &r->zeta[i], &r->hh[i]) != KHSPH_OK ||
            khsph_snapshot_roughness(fr[i], &r->rough[i]) != KHSPH_OK) {
            fprintf(stderr, "khsph-amplitude: cannot compute the amplitude of frame %zu\n", i);
            return EXIT_BAD_INPUT;
        }
    }
    for (int m = 0; m < 3; m++)
        khsph_growth_of(sys, nf, r->ts, r->zeta, r->rough, (khsph_fit_model)m, r->fit[m],
                        KHSPH_GROWTH_COUNT_);
    /* last, so that the handle's message is this measurement's */
    int rc = khsph_growth_of(sys, nf, r->ts, r->zeta, r->rough, KHSPH_FIT_BY_SEED, r->v,
                             KHSPH_GROWTH_COUNT_);
    if (rc != KHSPH_OK && rc != KHSPH_ERR_NODATA) {
        fprintf(stderr, "khsph-amplitude: %s\n", khsph_errmsg(sys));
        return EXIT_BAD_INPUT;
    }
    r->ok = rc == KHSPH_OK;
    khsph_get(sys, KHSPH_P_DENSITY_RATIO, &r->ratio);
    khsph_get(sys, KHSPH_P_RICHARDSON, &r->ri);
    khsph_get(sys, KHSPH_P_HEIGHT, &r->H);
    r->settings = sys;
    return 0;
}

int main(int argc, char **argv)
{
    static const struct option longopts[] = {
        {"set", required_argument, NULL, O_SET},
        {"fit-lo", required_argument, NULL, O_FITLO}, {"fit-hi", required_argument, NULL, O_FITHI},
        {"level", required_argument, NULL, O_LEVEL},
        {"density-ratio", required_argument, NULL, O_RATIO},
        {"richardson", required_argument, NULL, O_RI},
        {"length", required_argument, NULL, O_LEN},   {"height", required_argument, NULL, O_HEI},
        {"velocity", required_argument, NULL, O_VEL}, {"time", required_argument, NULL, O_TIME},
        {"csv", no_argument, NULL, O_CSV},            {"json", no_argument, NULL, O_JSON},
        {"output", required_argument, NULL, 'o'},     {"help", no_argument, NULL, 'h'},
        {"version", no_argument, NULL, 'V'},          {NULL, 0, NULL, 0}};
    /* the options that name a library parameter become "key=value" sets */
    static const char *const as_param[] = {[O_FITLO - O_SET] = "fit_lo",
                                           [O_FITHI - O_SET] = "fit_hi",
                                           [O_LEVEL - O_SET] = "eq22_level",
                                           [O_RATIO - O_SET] = "density_ratio",
                                           [O_RI - O_SET] = "richardson"};
    char **sets = calloc((size_t)argc, sizeof *sets);
    char (*texts)[300] = calloc((size_t)argc, sizeof *texts);
    int nsets = 0, format = 0, c, have_ratio = 0, have_ri = 0;
    const char *outpath = NULL;
    frame_opts fo;
    frame_opts_defaults(&fo);
    if (!sets || !texts)
        return EXIT_BAD_INPUT;
    int rc = 0;
    while (rc == 0 && (c = getopt_long(argc, argv, "o:hV", longopts, NULL)) != -1) {
        double *num = c == O_LEN ? &fo.length : c == O_HEI ? &fo.height
                    : c == O_VEL ? &fo.velocity : c == O_TIME ? &fo.time : NULL;
        if (num && parse_double(optarg, num) != 0) {
            fprintf(stderr, "khsph-amplitude: --%s: '%s' is not a number\n",
                    longopts[c - O_SET].name, optarg);
            rc = EXIT_BAD_INPUT;
        } else if (c == O_SET) {
            sets[nsets++] = optarg;
        } else if (c > O_SET && c <= O_RI) {
            snprintf(texts[nsets], sizeof texts[nsets], "%s=%s", as_param[c - O_SET], optarg);
            sets[nsets] = texts[nsets];
            nsets++;
            have_ratio |= c == O_RATIO;
            have_ri |= c == O_RI;
        } else if (c == O_CSV || c == O_JSON) {
            format = c == O_CSV ? 1 : 2;
        } else if (c == 'o') {
            outpath = optarg;
        } else if (c == 'h') {
            usage(stdout);
            rc = -1;
        } else if (c == 'V') {
            printf("khsph-amplitude (libkhsph %s)\n", khsph_version_string());
            rc = -1;
        } else if (!num) {
            fprintf(stderr, "khsph-amplitude: try --help\n");
            rc = EXIT_BAD_INPUT;
        }
    }
    if (rc == 0 && optind >= argc) {
        fprintf(stderr, "khsph-amplitude: no input files (try --help)\n");
        rc = EXIT_BAD_INPUT;
    }
    if (rc == 0 && (!(fo.length > 0) || !(fo.height > 0) || !(fo.velocity > 0))) {
        fprintf(stderr, "khsph-amplitude: --length, --height and --velocity must be > 0\n");
        rc = EXIT_BAD_INPUT;
    }
    khsph_snapshot **fr = NULL;
    size_t nf = 0;
    char err[1024];
    if (rc == 0 && frames_load(argv + optind, argc - optind, &fo, &fr, &nf, err, sizeof err)) {
        fprintf(stderr, "khsph-amplitude: %s\n", err);
        rc = EXIT_BAD_INPUT;
    }
    double v;
    if (rc == 0 && ((!have_ratio && khsph_snapshot_param(fr[0], KHSPH_P_DENSITY_RATIO, &v)) ||
                    (!have_ri && khsph_snapshot_param(fr[0], KHSPH_P_RICHARDSON, &v)))) {
        fprintf(stderr, "khsph-amplitude: the density ratio and Ri are unknown (CSV input): "
                        "give --density-ratio and --richardson\n");
        rc = EXIT_BAD_INPUT;
    }
    khsph_system *sys = NULL;
    series r = {0};
    if (rc == 0 && khsph_create(&sys) != KHSPH_OK)
        rc = EXIT_BAD_INPUT;
    if (rc == 0)
        rc = settings_from(sys, fr[0]);
    if (rc == 0)
        rc = settings_set(sys, sets, nsets);
    if (rc == 0)
        rc = measure(&r, fr, nf, sys);
    if (rc == 0) {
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
    free(r.rough);
    khsph_destroy(sys);
    frames_free(fr, nf);
    free(sets);
    free(texts);
    return rc < 0 ? 0 : rc;
}
