/* khi_growth.c -- run the paper's KHI case and compare the growth rate with
 * linear theory.  Usage: khi_growth [nx] [density_ratio] [richardson] [t*_end]
 *
 * It samples the first-Fourier-mode amplitude every few steps, prints the
 * history, and reports the fitted rate (zeta = a e^{G t*} + b e^{-G t*}
 * below fit_hi, default 0.05 H), the paper's eq. 22 measure and linear theory G_e. */
#include <khsph.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define CHECK(call)                                                             \
    do {                                                                        \
        int rc_ = (call);                                                       \
        if (rc_ != KHSPH_OK) {                                                  \
            fprintf(stderr, "%s failed: %s: %s\n", #call, khsph_strerror(rc_),  \
                    khsph_errmsg(sys));                                         \
            khsph_destroy(sys);                                                 \
            return 1;                                                           \
        }                                                                       \
    } while (0)

int main(int argc, char **argv)
{
    int nx = argc > 1 ? atoi(argv[1]) : 60;
    double ratio = argc > 2 ? atof(argv[2]) : 2.0;
    double ri = argc > 3 ? atof(argv[3]) : 0.01;
    double tend = argc > 4 ? atof(argv[4]) : 1.0;

    khsph_system *sys = NULL;
    if (khsph_create(&sys) != KHSPH_OK)
        return 1;
    CHECK(khsph_set(sys, KHSPH_P_NX, nx));
    CHECK(khsph_set(sys, KHSPH_P_DENSITY_RATIO, ratio));
    CHECK(khsph_set_text(sys, "ri_carrier", "gravity"));
    CHECK(khsph_set(sys, KHSPH_P_RICHARDSON, ri));
    CHECK(khsph_set(sys, KHSPH_P_THREADS, 2));
    double hi = 0.05; /* top of the fit window, in units of H */
    for (int a = 5; a < argc; a++) { /* extra key=value parameters */
        char key[64];
        const char *eq = strchr(argv[a], '=');
        if (!eq || eq - argv[a] >= (long)sizeof key) {
            fprintf(stderr, "expected key=value, got '%s'\n", argv[a]);
            khsph_destroy(sys);
            return 2;
        }
        memcpy(key, argv[a], (size_t)(eq - argv[a]));
        key[eq - argv[a]] = '\0';
        if (strcmp(key, "fit_hi") == 0)
            hi = atof(eq + 1);
        else
            CHECK(khsph_set_text(sys, key, eq + 1));
    }
    CHECK(khsph_setup_khi(sys));

    enum { MAXS = 100000 };
    static double ts[MAXS], amp[MAXS];
    size_t n = 0;
    double tstar = 0.0;
    printf("%8s %12s %12s %12s\n", "t*", "zeta/H", "halfheight/H", "density_dev");
    while (tstar < tend && n < MAXS) {
        double a, hh, dev;
        CHECK(khsph_tstar(sys, &tstar));
        CHECK(khsph_get_diag(sys, KHSPH_DIAG_AMPLITUDE, &a));
        CHECK(khsph_get_diag(sys, KHSPH_DIAG_AMPLITUDE_HALFHEIGHT, &hh));
        CHECK(khsph_get_diag(sys, KHSPH_DIAG_DENSITY_DEVIATION, &dev));
        ts[n] = tstar;
        amp[n++] = a;
        if (n % 20 == 1)
            printf("%8.4f %12.5f %12.5f %12.3e\n", tstar, a, hh, dev);
        CHECK(khsph_step(sys, 5));
    }
    double ge = 0, gw = 0, gfit = 0, gexp = 0, gn = 0, t0 = 0, t1 = 0;
    CHECK(khsph_linear_growth(sys, &ge, &gw));
    int rc = khsph_fit_growth(ts, amp, n, 0.0 + amp[0] * 0.999, hi, KHSPH_FIT_COSH, &gfit, &t0, &t1);
    int rc2 = khsph_fit_growth(ts, amp, n, 0.0 + amp[0] * 0.999, hi, KHSPH_FIT_EXP, &gexp, NULL, NULL);
    int rc3 = khsph_growth_eq22(ts, amp, n, amp[0], 0.1, &gn, NULL);
    printf("linear theory G_e = %.4f (walls: %.4f)\n", ge, gw);
    printf("fit (a e^Gt + b e^-Gt, t* %.3f..%.3f): G = %.4f (%s), error %+.1f%%\n", t0, t1, gfit,
           khsph_strerror(rc), 100.0 * (gfit / gw - 1.0));
    printf("pure exponential fit: G = %.4f (%s)\n", gexp, khsph_strerror(rc2));
    printf("eq. 22 at zeta = 0.1H: G_n = %.4f (%s)\n", gn, khsph_strerror(rc3));
    khsph_destroy(sys);
    return 0;
}
