/* quickstart.c -- the README's C example: the recommended preset on density ratio 2, Ri 0.3 by gravity, nx = 80 */
#include <khsph.h>
#include <stdio.h>

int main(void)
{
    khsph_system *sys;
    if (khsph_create(&sys) != KHSPH_OK)
        return 1;
    khsph_set_text(sys, "scheme", "growth_rate");    /* the preset for growth rates */
    khsph_set(sys, KHSPH_P_NX, 80);
    khsph_set(sys, KHSPH_P_DENSITY_RATIO, 2.0);
    khsph_set_text(sys, "ri_carrier", "gravity");     /* Ri carried by gravity alone */
    khsph_set(sys, KHSPH_P_RICHARDSON, 0.3);
    khsph_set(sys, KHSPH_P_THREADS, 2);
    double t_end, g[KHSPH_GROWTH_COUNT_];
    int rc = khsph_setup_khi(sys);
    if (rc == KHSPH_OK)
        rc = khsph_time_of_tstar(sys, 2.0, &t_end);  /* t* = t |U1-U2| / H */
    if (rc == KHSPH_OK)  /* the preset's stop rule ends it once the measurement is over */
        rc = khsph_advance_to(sys, t_end);
    if (rc >= 0)         /* KHSPH_STOPPED (> 0) is not an error */
        rc = khsph_growth(sys, KHSPH_FIT_BY_SEED, g, KHSPH_GROWTH_COUNT_);
    if (rc != KHSPH_OK) {
        fprintf(stderr, "%s: %s\n", khsph_strerror(rc), khsph_errmsg(sys));
    } else {
        printf("measured G = %.17g (%s fit over t* %.3f..%.3f)\n", g[KHSPH_GROWTH_RATE],
               khsph_fit_model_name((int)g[KHSPH_GROWTH_MODEL]), g[KHSPH_GROWTH_TSTAR_FROM],
               g[KHSPH_GROWTH_TSTAR_TO]);
        printf("linear theory G_e = %.4f, error %+.2f %%\n", g[KHSPH_GROWTH_THEORY],
               100.0 * (g[KHSPH_GROWTH_RATE] / g[KHSPH_GROWTH_THEORY] - 1.0));
    }
    khsph_destroy(sys);
    return rc == KHSPH_OK ? 0 : 1;
}
