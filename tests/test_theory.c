/* test_theory.c -- unit: the linear theory of a shear layer of finite
 * thickness (khsph_theory_omega_layer) against the two limits it must meet:
 * the vortex sheet with walls, gravity and surface tension (khsph_theory_omega)
 * as the thickness goes to 0, and Michalke's (1964) unbounded tanh layer of
 * one density; Galilean invariance; the argument checks. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <khsph.h>
#include <math.h>

#define TWO_PI 6.283185307179586

/* The vortex-sheet limit: rho1 = 1000 above at +0.5 m/s, rho2 = r rho1 below
 * at -0.5 m/s, walls at H/2 = 0.5 m, k = 2 pi, Ri = 0.3 carried by gravity, by
 * surface tension, and half each (g1, sigma1: one unit of Ri).  The layer's
 * correction is first order in k delta: at k delta = 1e-4 the growth rate and
 * the phase speed are those of the sheet within 1e-3 (relative to |omega|),
 * and ten times the thickness moves them about ten times as far. */
static void test_sheet_limit(void **state)
{
    (void)state;
    const double r[3] = {2, 5, 10}, g1[3] = {4.189, 1.309, 0.635}, s1[3] = {106.1, 132.6, 144.7};
    for (int a = 0; a < 3; a++)
        for (int carrier = 0; carrier < 3; carrier++) {
            const double fg = carrier == 0 ? 1.0 : carrier == 1 ? 0.0 : 0.5;
            const double g = 0.3 * fg * g1[a], sigma = 0.3 * (1.0 - fg) * s1[a];
            double re0, im0, re, im, re10, im10;
            assert_int_equal(khsph_theory_omega(1000, 1000 * r[a], 0.5, -0.5, g, sigma, TWO_PI,
                                                0.5, 0.5, &re0, &im0), KHSPH_OK);
            assert_true(im0 > 0.0);
            const double d = 1e-4 / TWO_PI;
            assert_int_equal(khsph_theory_omega_layer(1000, 1000 * r[a], 0.5, -0.5, g, sigma,
                                                      TWO_PI, 0.5, 0.5, d, &re, &im), KHSPH_OK);
            assert_int_equal(khsph_theory_omega_layer(1000, 1000 * r[a], 0.5, -0.5, g, sigma,
                                                      TWO_PI, 0.5, 0.5, 10 * d, &re10, &im10),
                             KHSPH_OK);
            const double w = hypot(re0, im0);
            const double e1 = hypot(re - re0, im - im0) / w, e10 = hypot(re10 - re0, im10 - im0) / w;
            print_message("r %g carrier %d: sheet %.6f%+.6fi, k delta 1e-4: %.6f%+.6fi "
                          "(%.1e), 1e-3: %.1e\n", r[a], carrier, re0, im0, re, im, e1, e10);
            assert_true(e1 < 1e-3);
            assert_true(e10 > 5.0 * e1 && e10 < 20.0 * e1);
        }
}

/* Michalke (1964): U = tanh(y/d), one density, no walls.  The growth rate
 * peaks at k d = 0.4446 with omega_i = 0.1897 U/d; the layer is stable for
 * k d >= 1. */
static void test_michalke(void **state)
{
    (void)state;
    double re, im, best = 0.0, kbest = 0.0;
    for (double k = 0.40; k <= 0.49 + 1e-12; k += 0.0025) {
        assert_int_equal(khsph_theory_omega_layer(1, 1, 1, -1, 0, 0, k, INFINITY, INFINITY, 1.0,
                                                  &re, &im), KHSPH_OK);
        assert_true(fabs(re) < 1e-12); /* the symmetric layer's mode does not travel */
        if (im > best)
            best = im, kbest = k;
    }
    assert_true(kbest >= 0.44 && kbest <= 0.45);
    assert_int_equal(khsph_theory_omega_layer(1, 1, 1, -1, 0, 0, 0.4446, INFINITY, INFINITY, 1.0,
                                              &re, &im), KHSPH_OK);
    print_message("Michalke: peak near k d = %.4f; omega_i(0.4446) = %.6f (0.1897)\n", kbest, im);
    assert_true(fabs(im - 0.1897) < 1e-4);
    assert_int_equal(khsph_theory_omega_layer(1, 1, 1, -1, 0, 0, 0.9, INFINITY, INFINITY, 1.0,
                                              &re, &im), KHSPH_OK);
    assert_true(im > 0.0 && im < 0.1);
    assert_int_equal(khsph_theory_omega_layer(1, 1, 1, -1, 0, 0, 1.05, INFINITY, INFINITY, 1.0,
                                              &re, &im), KHSPH_OK);
    assert_true(im == 0.0 && isnan(re));
}

/* Walls 30 thicknesses away change nothing that e^{-2 k h} does not; a common
 * velocity V added to both streams moves omega_re by k V and nothing else. */
static void test_walls_and_galilean(void **state)
{
    (void)state;
    double re, im, rw, iw, rv, iv;
    assert_int_equal(khsph_theory_omega_layer(1000, 3000, 1, -1, 0.5, 2.0, 2.0, INFINITY,
                                              INFINITY, 0.05, &re, &im), KHSPH_OK);
    assert_int_equal(khsph_theory_omega_layer(1000, 3000, 1, -1, 0.5, 2.0, 2.0, 30.0, 30.0, 0.05,
                                              &rw, &iw), KHSPH_OK);
    assert_true(im > 0.0);
    assert_true(fabs(rw - re) < 1e-9 && fabs(iw - im) < 1e-9);
    assert_int_equal(khsph_theory_omega_layer(1000, 3000, 1.3, -0.7, 0.5, 2.0, 2.0, INFINITY,
                                              INFINITY, 0.05, &rv, &iv), KHSPH_OK);
    assert_true(fabs(rv - (re + 2.0 * 0.3)) < 1e-8 && fabs(iv - im) < 1e-8);
}

/* Near its stability limit the layer's mode slows steeply with the thickness
 * and with Ri; it is followed there, not lost.  Density ratio 2, walls at
 * H/2, k = 2 pi, delta = 0.05 H, Ri carried by gravity (4.189 m/s^2 per unit
 * Ri): the sheet grows up to Ri = 1, and the layer's rate falls smoothly with
 * Ri, staying positive, from 0.70 to 0.96 (it is 0.093 at Ri 0.74 and 0.048
 * at Ri 0.8, in units of (U1 - U2)/H).  At Ri 0.8 it falls smoothly with the
 * thickness from 0.02 to 0.05 H: no jump to zero on the way. */
static void test_near_stability_limit(void **state)
{
    (void)state;
    double re, im, last = INFINITY;
    for (int j = 0; j <= 13; j++) {
        const double ri = 0.70 + 0.02 * j;
        assert_int_equal(khsph_theory_omega_layer(1000, 2000, 0.5, -0.5, ri * 4.189, 0, TWO_PI,
                                                  0.5, 0.5, 0.05, &re, &im), KHSPH_OK);
        assert_true(im > 0.0 && im < last && isfinite(re));
        /* smooth: no step in Ri changes the rate by more than a third */
        if (isfinite(last))
            assert_true(im > 0.66 * last);
        last = im;
    }
    last = INFINITY;
    for (int j = 0; j <= 30; j++) {
        const double delta = 0.02 + 0.001 * j;
        assert_int_equal(khsph_theory_omega_layer(1000, 2000, 0.5, -0.5, 0.8 * 4.189, 0, TWO_PI,
                                                  0.5, 0.5, delta, &re, &im), KHSPH_OK);
        assert_true(im > 0.0 && im < last && (!isfinite(last) || im > 0.85 * last));
        last = im;
    }
}

static void test_layer_arguments(void **state)
{
    (void)state;
    double re, im, re0, im0;
    assert_int_equal(khsph_theory_omega_layer(1000, 2000, 0.5, -0.5, 1, 0, TWO_PI, 0.5, 0.5, 0.01,
                                              NULL, &im), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_theory_omega_layer(1000, 2000, 0.5, -0.5, 1, 0, TWO_PI, 0.5, 0.5, -0.01,
                                              &re, &im), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_theory_omega_layer(1000, 2000, 0.5, -0.5, 1, 0, TWO_PI, 0.5, 0.5, NAN,
                                              &re, &im), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_theory_omega_layer(1000, 2000, 0.5, -0.5, 1, 0, -1.0, 0.5, 0.5, 0.01,
                                              &re, &im), KHSPH_ERR_RANGE);
    /* a wall within 4 thicknesses of the interface */
    assert_int_equal(khsph_theory_omega_layer(1000, 2000, 0.5, -0.5, 1, 0, TWO_PI, 0.5, 0.5, 0.2,
                                              &re, &im), KHSPH_ERR_RANGE);
    /* thickness 0 is the vortex sheet, bit for bit */
    assert_int_equal(khsph_theory_omega_layer(1000, 2000, 0.5, -0.5, 1, 0, TWO_PI, 0.5, 0.5, 0.0,
                                              &re, &im), KHSPH_OK);
    assert_int_equal(khsph_theory_omega(1000, 2000, 0.5, -0.5, 1, 0, TWO_PI, 0.5, 0.5, &re0, &im0),
                     KHSPH_OK);
    assert_true(re == re0 && im == im0);
    /* Ri = 2: the sheet is stable, so is the layer: no growth, no real part */
    assert_int_equal(khsph_theory_omega_layer(1000, 2000, 0.5, -0.5, 8.378, 0, TWO_PI, 0.5, 0.5,
                                              0.01, &re, &im), KHSPH_OK);
    assert_true(im == 0.0 && isnan(re));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sheet_limit),
        cmocka_unit_test(test_michalke),
        cmocka_unit_test(test_walls_and_galilean),
        cmocka_unit_test(test_near_stability_limit),
        cmocka_unit_test(test_layer_arguments),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
