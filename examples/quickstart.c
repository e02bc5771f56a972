/* quickstart.c -- the README's C example, verbatim (tests/readme_example.sh checks). */
#include <khsph.h>
#include <stdio.h>

int main(void)
{
    khsph_system *sys;
    if (khsph_create(&sys) != KHSPH_OK)
        return 1;
    khsph_set(sys, KHSPH_P_NX, 40);
    khsph_set_by_name(sys, "density_ratio", 2.0);
    khsph_set_text(sys, "ri_carrier", "gravity");   /* Ri carried by gravity alone */
    khsph_set(sys, KHSPH_P_RICHARDSON, 0.3);
    khsph_set(sys, KHSPH_P_THREADS, 2);
    int rc = khsph_setup_khi(sys);
    if (rc == KHSPH_OK)
        rc = khsph_advance_to(sys, 0.5);             /* seconds; t* = t |U1-U2| / H */
    if (rc != KHSPH_OK) {
        fprintf(stderr, "%s: %s\n", khsph_strerror(rc), khsph_errmsg(sys));
    } else {
        double zeta, ge;
        khsph_get_diag(sys, KHSPH_DIAG_AMPLITUDE, &zeta);
        khsph_linear_growth(sys, NULL, &ge);
        printf("amplitude %.4f H, linear theory G_e = %.3f\n", zeta, ge);
    }
    khsph_destroy(sys);
    return rc == KHSPH_OK ? 0 : 1;
}
