/* test_kernel.c -- unit: kernel normalisation, compact support, gradient
 * against finite differences, for each kernel. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>

#include "kernel.h"

static const int kernels[] = {KHSPH_KERNEL_QUINTIC, KHSPH_KERNEL_WENDLAND2};

/* Riemann sum of W over a lattice of spacing h/20 approximates the integral
 * of W over the plane, which must be 1.  The sum of a smooth compactly
 * supported function converges faster than any power of dx; 1e-6 is loose. */
static void test_normalisation(void **state)
{
    (void)state;
    for (int k = 0; k < 2; k++) {
        khsph__kernel K;
        assert_int_equal(khsph__kernel_init(&K, kernels[k], 0.7), KHSPH_OK);
        double dx = K.h / 20.0;
        double integral = khsph__lattice_psi(&K, dx) * dx * dx;
        assert_true(fabs(integral - 1.0) < 1e-6);
    }
}

static void test_compact_support(void **state)
{
    (void)state;
    for (int k = 0; k < 2; k++) {
        khsph__kernel K;
        assert_int_equal(khsph__kernel_init(&K, kernels[k], 1.3), KHSPH_OK);
        double R = K.support;
        assert_true(fabs(R - (k == 0 ? 3.0 : 2.0) * 1.3) < 1e-15);
        assert_true(khsph__kernel_w(&K, R) == 0.0);
        assert_true(khsph__kernel_w(&K, R * 1.5) == 0.0);
        assert_true(khsph__kernel_f(&K, R * 1.5) == 0.0);
        assert_true(khsph__kernel_w(&K, R * 0.999) > 0.0);
        /* positive and decreasing inside the support */
        double prev = khsph__kernel_w(&K, 0.0);
        for (int i = 1; i < 100; i++) {
            double w = khsph__kernel_w(&K, R * i / 100.0);
            assert_true(w > 0.0 && w < prev);
            prev = w;
        }
    }
}

/* grad W = r F(r): compare r F(r) with the central difference of W (step
 * 1e-5 h; truncation error ~1e-10 relative), tolerance 1e-7 of max |W'|. */
static void test_gradient(void **state)
{
    (void)state;
    for (int k = 0; k < 2; k++) {
        khsph__kernel K;
        assert_int_equal(khsph__kernel_init(&K, kernels[k], 0.9), KHSPH_OK);
        double e = 1e-5 * K.h, maxd = 0.0;
        for (int i = 1; i < 200; i++) {
            double r = K.support * i / 200.0;
            maxd = fmax(maxd, fabs(r * khsph__kernel_f(&K, r)));
        }
        for (int i = 1; i < 200; i++) {
            double r = K.support * i / 200.0;
            double fd = (khsph__kernel_w(&K, r + e) - khsph__kernel_w(&K, r - e)) / (2 * e);
            assert_true(fabs(fd - r * khsph__kernel_f(&K, r)) < 1e-7 * maxd);
        }
        /* finite at the origin: dW/dr -> 0 linearly */
        assert_true(isfinite(khsph__kernel_f(&K, 0.0)));
        assert_true(isfinite(khsph__kernel_f(&K, 1e-14)));
    }
}

static void test_bad_init(void **state)
{
    (void)state;
    khsph__kernel K;
    assert_int_equal(khsph__kernel_init(&K, 7, 1.0), KHSPH_ERR_RANGE);
    assert_int_equal(khsph__kernel_init(&K, 0, 0.0), KHSPH_ERR_RANGE);
    assert_int_equal(khsph__kernel_init(&K, 0, NAN), KHSPH_ERR_RANGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_normalisation),
        cmocka_unit_test(test_compact_support),
        cmocka_unit_test(test_gradient),
        cmocka_unit_test(test_bad_init),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
