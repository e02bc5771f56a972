/* test_api.c -- api: every public error path (NULL, out of range, NaN, wrong
 * stage, wrong type) returns its code and a message that names what was
 * wrong; parameter listing, round trips, Ri derivation; the linear-theory and
 * fit helpers against closed forms.  Links the public library only. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unistd.h>

#include "khsph.h"

#define TWO_PI 6.283185307179586

#define KHSPH__TEST_PI 3.14159265358979323846

static khsph_system *new_sys(void)
{
    khsph_system *s = NULL;
    assert_int_equal(khsph_create(&s), KHSPH_OK);
    assert_non_null(s);
    return s;
}

static void assert_msg_has(const khsph_system *s, const char *needle)
{
    const char *m = khsph_errmsg(s);
    if (!strstr(m, needle))
        fail_msg("message '%s' lacks '%s'", m, needle);
}

static khsph_system *small_khi(void)
{
    khsph_system *s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 20), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    return s;
}

static void test_version_and_errors(void **state)
{
    (void)state;
    assert_int_equal(khsph_version_number(), KHSPH_VERSION_NUMBER);
    assert_string_equal(khsph_version_string(), KHSPH_VERSION_STRING);
    assert_string_equal(khsph_strerror(KHSPH_OK), "success");
    int codes[] = {
#define X(name, code, text) code,
        KHSPH_ERRNO_MAP(X)
#undef X
    };
    size_t nc = sizeof codes / sizeof codes[0];
    for (size_t i = 0; i < nc; i++) {
        assert_true(codes[i] < 0);
        assert_string_not_equal(khsph_strerror(codes[i]), "unknown error code");
        assert_string_not_equal(khsph_errname(codes[i]), "KHSPH_ERR_UNKNOWN");
        for (size_t j = 0; j < i; j++)
            assert_int_not_equal(codes[i], codes[j]);
    }
    assert_string_equal(khsph_strerror(-9999), "unknown error code");
    assert_string_equal(khsph_errname(KHSPH_ERR_RANGE), "KHSPH_ERR_RANGE");
    assert_int_equal(khsph_has_feature(NULL), 0);
    assert_int_equal(khsph_has_feature("no-such-feature"), 0);
}

static void test_null_args(void **state)
{
    (void)state;
    double v;
    assert_int_equal(khsph_create(NULL), KHSPH_ERR_NULL_ARG);
    khsph_destroy(NULL); /* accepted */
    assert_string_equal(khsph_errmsg(NULL), "NULL system handle");
    assert_int_equal(khsph_set(NULL, KHSPH_P_NX, 10), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_get(NULL, KHSPH_P_NX, &v), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_step(NULL, 1), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_advance_to(NULL, 1.0), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_setup_khi(NULL), KHSPH_ERR_NULL_ARG);
    khsph_system *s = new_sys();
    assert_int_equal(khsph_get(s, KHSPH_P_NX, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_set_by_name(s, NULL, 1.0), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_set_text(s, "nx", NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_time(s, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_tstar(s, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_dt(s, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_step_count(s, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_particle_count(s, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_generation(s, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_MASS, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_field_f64(s, KHSPH_FIELD_X, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_field_i32(s, KHSPH_FIELD_ID, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_copy_field(s, KHSPH_FIELD_X, NULL, 10), KHSPH_ERR_NULL_ARG);
    double a[1] = {0};
    int32_t ph[1] = {1};
    assert_int_equal(khsph_set_particles(s, 1, NULL, a, a, a, ph, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_set_particles(s, 1, a, a, a, a, NULL, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_param_lookup(NULL, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_linear_growth(NULL, &v, &v), KHSPH_ERR_NULL_ARG);
    khsph_destroy(s);
}

static void test_param_table(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    assert_int_equal(khsph_param_count(), KHSPH_P_COUNT_);
    const char *required[] = {"nx", "density_ratio", "velocity", "zeta0", "richardson",
                              "gravity", "sigma", "alpha", "xsph_epsilon",
                              "sound_speed_factor", "background_pressure", "kernel",
                              "h_over_dx", "cfl", "threads"};
    for (size_t i = 0; i < sizeof required / sizeof *required; i++) {
        khsph_param p;
        assert_int_equal(khsph_param_lookup(required[i], &p), KHSPH_OK);
    }
    for (int i = 0; i < khsph_param_count(); i++) {
        khsph_param p = (khsph_param)i, q;
        const char *name = khsph_param_name(p);
        assert_non_null(name);
        assert_non_null(khsph_param_units(p));
        assert_non_null(khsph_param_description(p));
        assert_int_equal(khsph_param_lookup(name, &q), KHSPH_OK);
        assert_int_equal(q, p);
        double def, lo, hi, v;
        unsigned flags;
        assert_int_equal(khsph_param_info(p, &def, &lo, &hi, &flags), KHSPH_OK);
        assert_true(lo <= def && def <= hi);
        assert_int_equal(khsph_get(s, p, &v), KHSPH_OK);
        if (!(flags & KHSPH_PFLAG_DERIVABLE))
            assert_true(v == def);
        assert_int_equal(khsph_get_by_name(s, name, &v), KHSPH_OK);
    }
    /* the defaults: the growth_rate preset's and the paper's own */
    double v;
    assert_int_equal(khsph_get_by_name(s, "scheme", &v), KHSPH_OK);
    assert_true(v == KHSPH_SCHEME_GROWTH_RATE);
    assert_int_equal(khsph_get_by_name(s, "alpha", &v), KHSPH_OK);
    assert_true(v == 0.0);
    assert_int_equal(khsph_get_by_name(s, "xsph_epsilon", &v), KHSPH_OK);
    assert_true(v == 0.1);
    assert_int_equal(khsph_get_by_name(s, "sound_speed_factor", &v), KHSPH_OK);
    assert_true(v == 20.0);
    assert_int_equal(khsph_get_by_name(s, "kernel", &v), KHSPH_OK);
    assert_true(v == KHSPH_KERNEL_QUINTIC);
    assert_null(khsph_param_name((khsph_param)-1));
    assert_null(khsph_param_name(KHSPH_P_COUNT_));
    assert_int_equal(khsph_param_info(KHSPH_P_COUNT_, NULL, NULL, NULL, NULL), KHSPH_ERR_PARAM);
    assert_string_equal(khsph_param_choice(KHSPH_P_KERNEL, 1), "wendland2");
    assert_string_equal(khsph_param_choice(KHSPH_P_RI_CARRIER, 3), "split");
    assert_null(khsph_param_choice(KHSPH_P_KERNEL, 2));
    assert_null(khsph_param_choice(KHSPH_P_ALPHA, 0));
    khsph_destroy(s);
}

static void test_param_errors(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    double v;
    /* every parameter: above its maximum, below its minimum, NaN, inf */
    for (int i = 0; i < khsph_param_count(); i++) {
        khsph_param p = (khsph_param)i;
        double def, lo, hi, before;
        unsigned flags;
        khsph_param_info(p, &def, &lo, &hi, &flags);
        if (flags & KHSPH_PFLAG_DERIVABLE)
            continue; /* tested below */
        khsph_get(s, p, &before);
        assert_int_equal(khsph_set(s, p, hi + 1.0 + fabs(hi)), KHSPH_ERR_RANGE);
        assert_msg_has(s, khsph_param_name(p));
        assert_msg_has(s, "out of range");
        assert_int_equal(khsph_set(s, p, lo - 1.0 - fabs(lo)), KHSPH_ERR_RANGE);
        assert_int_equal(khsph_set(s, p, NAN), KHSPH_ERR_RANGE);
        assert_msg_has(s, "not finite");
        assert_int_equal(khsph_set(s, p, INFINITY), KHSPH_ERR_RANGE);
        khsph_get(s, p, &v);
        assert_true(v == before); /* nothing changed */
        assert_int_equal(khsph_set(s, p, def), KHSPH_OK);
        assert_string_equal(khsph_errmsg(s), "");
    }
    assert_int_equal(khsph_set(s, KHSPH_P_ALPHA, 11.0), KHSPH_ERR_RANGE);
    assert_msg_has(s, "alpha = 11 is out of range; allowed range [0, 10]");
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 40.5), KHSPH_ERR_RANGE);
    assert_msg_has(s, "must be an integer");
    assert_int_equal(khsph_set(s, (khsph_param)99, 1.0), KHSPH_ERR_PARAM);
    assert_int_equal(khsph_set_by_name(s, "alpah", 1.0), KHSPH_ERR_PARAM);
    assert_msg_has(s, "unknown parameter 'alpah'");
    assert_int_equal(khsph_get_by_name(s, "nope", &v), KHSPH_ERR_PARAM);
    /* text */
    assert_int_equal(khsph_set_text(s, "kernel", "wendland2"), KHSPH_OK);
    khsph_get(s, KHSPH_P_KERNEL, &v);
    assert_true(v == KHSPH_KERNEL_WENDLAND2);
    assert_int_equal(khsph_set_text(s, "kernel", "cubic"), KHSPH_ERR_RANGE);
    assert_msg_has(s, "quintic, wendland2");
    assert_int_equal(khsph_set_text(s, "alpha", "0.01x"), KHSPH_ERR_RANGE);
    assert_msg_has(s, "not a number");
    assert_int_equal(khsph_set_text(s, "alpha", "0.02 "), KHSPH_OK);
    khsph_get(s, KHSPH_P_ALPHA, &v);
    assert_true(v == 0.02);
    assert_int_equal(khsph_set_text(s, "alpha", "nan"), KHSPH_ERR_RANGE);
    khsph_destroy(s);
}

/* docs/theory.md: one unit of Ri is g1 = 4.189, 1.309, 0.635 m/s^2 or
 * sigma1 = 106.1, 132.6, 144.7 N/m for density ratios 2, 5, 10. */
static void test_richardson(void **state)
{
    (void)state;
    const double r[3] = {2, 5, 10}, g1[3] = {4.189, 1.309, 0.635}, s1[3] = {106.1, 132.6, 144.7};
    for (int k = 0; k < 3; k++) {
        khsph_system *s = new_sys();
        double v, ri;
        assert_int_equal(khsph_set(s, KHSPH_P_DENSITY_RATIO, r[k]), KHSPH_OK);
        /* given: richardson is derived */
        assert_int_equal(khsph_set(s, KHSPH_P_RICHARDSON, 0.5), KHSPH_ERR_DERIVED);
        assert_msg_has(s, "richardson is derived");
        assert_int_equal(khsph_set(s, KHSPH_P_GRAVITY, g1[k]), KHSPH_OK);
        khsph_get(s, KHSPH_P_RICHARDSON, &ri);
        assert_true(fabs(ri - 1.0) < 2e-3);
        assert_int_equal(khsph_set(s, KHSPH_P_SIGMA, s1[k]), KHSPH_OK);
        khsph_get(s, KHSPH_P_RICHARDSON, &ri);
        assert_true(fabs(ri - 2.0) < 4e-3);
        /* gravity carries Ri */
        assert_int_equal(khsph_set_text(s, "ri_carrier", "gravity"), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_RICHARDSON, 0.5), KHSPH_OK);
        khsph_get(s, KHSPH_P_GRAVITY, &v);
        assert_true(fabs(v - 0.5 * g1[k]) < 1e-3);
        khsph_get(s, KHSPH_P_SIGMA, &v);
        assert_true(v == 0.0);
        assert_int_equal(khsph_set(s, KHSPH_P_GRAVITY, 1.0), KHSPH_ERR_DERIVED);
        assert_msg_has(s, "ri_carrier = given");
        /* sigma carries Ri */
        assert_int_equal(khsph_set_text(s, "ri_carrier", "sigma"), KHSPH_OK);
        khsph_get(s, KHSPH_P_SIGMA, &v);
        assert_true(fabs(v - 0.5 * s1[k]) < 0.1);
        khsph_get(s, KHSPH_P_GRAVITY, &v);
        assert_true(v == 0.0);
        /* split */
        assert_int_equal(khsph_set_text(s, "ri_carrier", "split"), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_RI_GRAVITY_FRACTION, 0.25), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_RICHARDSON, 0.8), KHSPH_OK);
        khsph_get(s, KHSPH_P_GRAVITY, &v);
        assert_true(fabs(v - 0.2 * g1[k]) < 1e-3);
        khsph_get(s, KHSPH_P_SIGMA, &v);
        assert_true(fabs(v - 0.6 * s1[k]) < 0.1);
        assert_int_equal(khsph_theory_richardson(1000, 1000 * r[k], 1.0, 0.2 * g1[k],
                                                 0.6 * s1[k], TWO_PI, &ri),
                         KHSPH_OK);
        assert_true(fabs(ri - 0.8) < 2e-3);
        khsph_destroy(s);
    }
    /* impossible combinations are refused and leave the system unchanged */
    khsph_system *s = new_sys();
    double v;
    assert_int_equal(khsph_set_text(s, "ri_carrier", "gravity"), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_RICHARDSON, 0.3), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_DENSITY_RATIO, 1.0), KHSPH_ERR_RANGE);
    assert_msg_has(s, "no buoyancy");
    khsph_get(s, KHSPH_P_DENSITY_RATIO, &v);
    assert_true(v == 2.0);
    assert_int_equal(khsph_set(s, KHSPH_P_VELOCITY, 0.0), KHSPH_ERR_RANGE);
    assert_msg_has(s, "velocity = 0");
    khsph_destroy(s);
}

static void test_stages(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    const double *d;
    const int32_t *ip;
    double v;
    assert_int_equal(khsph_step(s, 1), KHSPH_ERR_STAGE);
    assert_msg_has(s, "no particles yet");
    assert_int_equal(khsph_advance_to(s, 1.0), KHSPH_ERR_STAGE);
    assert_int_equal(khsph_field_f64(s, KHSPH_FIELD_X, &d), KHSPH_ERR_STAGE);
    assert_null(d);
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_MASS, &v), KHSPH_ERR_STAGE);
    assert_int_equal(khsph_dt(s, &v), KHSPH_OK);
    assert_true(v == 0.0);
    khsph_destroy(s);

    s = small_khi();
    size_t n;
    assert_int_equal(khsph_particle_count(s, &n), KHSPH_OK);
    assert_int_equal(n, 400);
    /* structural parameters are locked, physics ones are not */
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 32), KHSPH_ERR_STAGE);
    assert_msg_has(s, "nx is structural");
    assert_int_equal(khsph_set_text(s, "kernel", "wendland2"), KHSPH_ERR_STAGE);
    assert_int_equal(khsph_set(s, KHSPH_P_H_OVER_DX, 1.5), KHSPH_ERR_STAGE);
    assert_int_equal(khsph_set(s, KHSPH_P_LENGTH, 2.0), KHSPH_ERR_STAGE);
    assert_int_equal(khsph_set(s, KHSPH_P_ALPHA, 0.01), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_THREADS, 2), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_ERR_STAGE);
    assert_msg_has(s, "already has particles");
    double a[1] = {0.5};
    int32_t ph[1] = {1};
    assert_int_equal(khsph_set_particles(s, 1, a, a, a, a, ph, NULL), KHSPH_ERR_STAGE);
    /* stepping arguments */
    assert_int_equal(khsph_step(s, -1), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_advance_to(s, NAN), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_step(s, 3), KHSPH_OK);
    assert_int_equal(khsph_time(s, &v), KHSPH_OK);
    assert_true(v > 0.0);
    assert_int_equal(khsph_advance_to(s, v / 2), KHSPH_ERR_RANGE);
    assert_msg_has(s, "not before the current time");
    double t_end = v + 0.01;
    assert_int_equal(khsph_advance_to(s, t_end), KHSPH_OK);
    assert_int_equal(khsph_time(s, &v), KHSPH_OK);
    assert_true(fabs(v - t_end) < 1e-12);
    /* fields: types, capacity, ids */
    assert_int_equal(khsph_field_f64(s, KHSPH_FIELD_PHASE, &d), KHSPH_ERR_ARG);
    assert_msg_has(s, "khsph_field_i32");
    assert_int_equal(khsph_field_i32(s, KHSPH_FIELD_X, &ip), KHSPH_ERR_ARG);
    assert_int_equal(khsph_field_f64(s, (khsph_field)42, &d), KHSPH_ERR_PARAM);
    double *buf = malloc(n * sizeof *buf);
    assert_int_equal(khsph_copy_field(s, KHSPH_FIELD_X, buf, n - 1), KHSPH_ERR_ARG);
    assert_msg_has(s, "destination holds 399 values");
    /* this system has no dye: its field and measures say so */
    assert_int_equal(khsph_field_f64(s, KHSPH_FIELD_DYE, &d), KHSPH_ERR_NODATA);
    assert_msg_has(s, "dye = 0");
    assert_int_equal(khsph_copy_field(s, KHSPH_FIELD_DYE, buf, n), KHSPH_ERR_NODATA);
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++) {
        if (f == KHSPH_FIELD_DYE)
            continue;
        assert_int_equal(khsph_copy_field(s, (khsph_field)f, buf, n), KHSPH_OK);
        if (khsph_field_is_int((khsph_field)f)) {
            assert_int_equal(khsph_field_i32(s, (khsph_field)f, &ip), KHSPH_OK);
            for (size_t i = 0; i < n; i++)
                assert_true(buf[i] == (double)ip[i]);
        } else {
            assert_int_equal(khsph_field_f64(s, (khsph_field)f, &d), KHSPH_OK);
            assert_memory_equal(buf, d, n * sizeof *d);
        }
        khsph_field g;
        assert_int_equal(khsph_field_lookup(khsph_field_name((khsph_field)f), &g), KHSPH_OK);
        assert_int_equal(g, f);
    }
    assert_int_equal(khsph_field_i32(s, KHSPH_FIELD_ID, &ip), KHSPH_OK);
    char *seen = calloc(n, 1);
    for (size_t i = 0; i < n; i++) {
        assert_true(ip[i] >= 0 && (size_t)ip[i] < n);
        seen[ip[i]]++;
    }
    for (size_t i = 0; i < n; i++)
        assert_int_equal(seen[i], 1);
    free(seen);
    free(buf);
    uint64_t g0, g1;
    khsph_generation(s, &g0);
    assert_int_equal(khsph_step(s, 1), KHSPH_OK);
    khsph_generation(s, &g1);
    assert_true(g1 == g0 + 1);
    assert_int_equal(khsph_get_diag(s, (khsph_diag)-1, &v), KHSPH_ERR_PARAM);
    for (int k = 0; k < KHSPH_DIAG_COUNT_; k++) {
        if (k == KHSPH_DIAG_DYE_AMPLITUDE || k == KHSPH_DIAG_DYE_MIXING_THICKNESS) {
            assert_int_equal(khsph_get_diag(s, (khsph_diag)k, &v), KHSPH_ERR_NODATA);
            assert_msg_has(s, "dye = 1");
            assert_non_null(khsph_diag_name((khsph_diag)k));
            continue;
        }
        assert_int_equal(khsph_get_diag(s, (khsph_diag)k, &v), KHSPH_OK);
        assert_true(isfinite(v));
        assert_non_null(khsph_diag_name((khsph_diag)k));
    }
    khsph_destroy(s);
}

static void test_setup_errors(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 8), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_ZETA0, 0.1), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_H_OVER_DX, 1.5), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_ERR_RANGE);
    assert_msg_has(s, "too large for the box");
    assert_int_equal(khsph_set(s, KHSPH_P_ZETA0, 0.03), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_H_OVER_DX, 1.0), KHSPH_OK);
    /* 0.03 H does not reach across a row at nx = 16: refused, not run flat */
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 16), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_ERR_RANGE);
    assert_msg_has(s, "zeta0 = 0.03 gives a flat interface");
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 20), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_HEIGHT, 1.03), KHSPH_OK); /* 20.6 rows */
    assert_int_equal(khsph_setup_khi(s), KHSPH_ERR_RANGE);
    assert_msg_has(s, "must be an integer");
    assert_int_equal(khsph_set(s, KHSPH_P_HEIGHT, 1.0), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_VELOCITY, 0.0), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_ERR_RANGE);
    assert_msg_has(s, "sound speed undefined");
    assert_int_equal(khsph_set(s, KHSPH_P_SOUND_SPEED, 10.0), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    khsph_destroy(s);

    /* caller-supplied particles */
    s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 20), KHSPH_OK);
    enum { N = 400 };
    double x[N], y[N], v0[N] = {0};
    int32_t ph[N];
    for (int i = 0; i < N; i++) {
        x[i] = (i % 20 + 0.5) / 20.0;
        y[i] = (i / 20 + 0.5) / 20.0;
        ph[i] = y[i] < 0.5 ? 2 : 1;
    }
    assert_int_equal(khsph_set_particles(s, 0, x, y, v0, v0, ph, NULL), KHSPH_ERR_RANGE);
    ph[7] = 3;
    assert_int_equal(khsph_set_particles(s, N, x, y, v0, v0, ph, NULL), KHSPH_ERR_RANGE);
    assert_msg_has(s, "particle 7 has phase 3");
    ph[7] = 2;
    y[9] = 1.0;
    assert_int_equal(khsph_set_particles(s, N, x, y, v0, v0, ph, NULL), KHSPH_ERR_RANGE);
    assert_msg_has(s, "particle 9 at (0.475, 1) is outside the box");
    y[9] = NAN;
    assert_int_equal(khsph_set_particles(s, N, x, y, v0, v0, ph, NULL), KHSPH_ERR_RANGE);
    assert_msg_has(s, "non-finite");
    y[9] = 0.025;
    double mass[N];
    for (int i = 0; i < N; i++)
        mass[i] = 1.0;
    mass[3] = -1.0;
    assert_int_equal(khsph_set_particles(s, N, x, y, v0, v0, ph, mass), KHSPH_ERR_RANGE);
    assert_msg_has(s, "particle 3 has mass -1");
    /* no flow, no forces: no reference speed for c */
    assert_int_equal(khsph_set_particles(s, N, x, y, v0, v0, ph, NULL), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_set(s, KHSPH_P_SOUND_SPEED, 5.0), KHSPH_OK);
    assert_int_equal(khsph_set_particles(s, N, x, y, v0, v0, ph, NULL), KHSPH_OK);
    /* mass from the positions: density equals rho0 of each phase at t = 0 */
    double dev, m;
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_DENSITY_DEVIATION, &dev), KHSPH_OK);
    assert_true(dev < 1e-12);
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_MASS, &m), KHSPH_OK);
    assert_true(fabs(m - (0.5 * 1000 + 0.5 * 2000)) < 0.5); /* rho V over the unit box */
    khsph_destroy(s);
}

static void test_theory(void **state)
{
    (void)state;
    /* docs/theory.md: G0 = 2.962, 2.342, 1.806 for density ratios 2, 5, 10 */
    const double r[3] = {2, 5, 10}, G0[3] = {2.962, 2.342, 1.806};
    double G, re, im;
    for (int k = 0; k < 3; k++) {
        assert_int_equal(khsph_theory_growth_rate(r[k], 0.0, 0, &G), KHSPH_OK);
        assert_true(fabs(G - G0[k]) < 1e-3);
        /* critical Ri = coth(pi) = 1.0037 with the walls */
        assert_int_equal(khsph_theory_growth_rate(r[k], 1.0036, 1, &G), KHSPH_OK);
        assert_true(G > 0.0);
        assert_int_equal(khsph_theory_growth_rate(r[k], 1.0038, 1, &G), KHSPH_OK);
        assert_true(G == 0.0);
        /* the general dispersion relation agrees: Ri = 0.5 by gravity, walls at H/2 */
        double g, ri;
        assert_int_equal(khsph_theory_richardson(1000, 1000 * r[k], 1.0, 1.0, 0.0, TWO_PI, &ri),
                         KHSPH_OK);
        g = 0.5 / ri;
        assert_int_equal(khsph_theory_omega(1000, 1000 * r[k], 0.5, -0.5, g, 0.0, TWO_PI, 0.5,
                                            0.5, &re, &im),
                         KHSPH_OK);
        assert_int_equal(khsph_theory_growth_rate(r[k], 0.5, 1, &G), KHSPH_OK);
        assert_true(fabs(im - G) < 1e-9); /* H = |dU| = 1: Im(w) = G */
        /* phase speed V = -0.167, -0.333, -0.409 m/s */
        const double V[3] = {-0.1667, -0.3333, -0.4091};
        assert_true(fabs(re / (TWO_PI) - V[k]) < 1e-3);
        /* stable side: Omega* = G0 sqrt(Ri - 1), unbounded layers, Ri = 2 */
        assert_int_equal(khsph_theory_omega(1000, 1000 * r[k], 0.5, -0.5, 2.0 / ri, 0.0,
                                            TWO_PI, INFINITY, INFINITY, &re, &im),
                         KHSPH_OK);
        assert_true(im == 0.0);
        assert_true(fabs(re - TWO_PI * V[k] - G0[k]) < 2e-3);
    }
    assert_int_equal(khsph_theory_growth_rate(-1, 0, 0, &G), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_theory_growth_rate(2, NAN, 0, &G), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_theory_growth_rate(2, 0, 0, NULL), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_theory_richardson(1000, 500, 1, 1, 0, 1, &G), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_theory_omega(1000, 2000, 0, 0, 0, 0, -1, 1, 1, &re, &im),
                     KHSPH_ERR_RANGE);
    khsph_system *s = new_sys();
    double gi, gw;
    assert_int_equal(khsph_linear_growth(s, &gi, &gw), KHSPH_OK);
    assert_true(fabs(gi - 2.962) < 1e-3 && fabs(gw - 2.962) < 1e-3); /* Ri = 0 */
    assert_int_equal(khsph_set(s, KHSPH_P_VELOCITY, 0.0), KHSPH_OK);
    assert_int_equal(khsph_linear_growth(s, &gi, &gw), KHSPH_ERR_RANGE);
    assert_msg_has(s, "velocity > 0");
    khsph_destroy(s);
}

static void test_fits(void **state)
{
    (void)state;
    enum { N = 60 };
    double t[N], a[N], b[N], c[N], G, t0, t1;
    for (int i = 0; i < N; i++) {
        t[i] = 0.02 * i;
        a[i] = 0.01 * exp(2.0 * t[i]);
        b[i] = 0.03 * cosh(1.5 * t[i]);
        c[i] = 0.01 * sinh(1.2 * t[i]);
    }
    assert_int_equal(khsph_fit_growth(t, a, N, 0.01, 0.05, KHSPH_FIT_EXP, &G, &t0, &t1), KHSPH_OK);
    assert_true(fabs(G - 2.0) < 1e-9);
    assert_true(t0 == 0.0 && a[(int)lround(t1 / 0.02)] <= 0.05);
    assert_int_equal(khsph_fit_growth(t, b, N, 0.03, 0.09, KHSPH_FIT_COSH, &G, NULL, NULL),
                     KHSPH_OK);
    assert_true(fabs(G - 1.5) < 1e-6);
    /* the exponential fit of a cosh start is low: the reason for the cosh model */
    assert_int_equal(khsph_fit_growth(t, b, N, 0.03, 0.09, KHSPH_FIT_EXP, &G, NULL, NULL),
                     KHSPH_OK);
    assert_true(G < 1.2);
    /* the flow seed's start, zeta0 sinh(G t) from zeta = 0: the sinh model
     * from 0.2 zeta0 recovers G; the cosh model's clock starts at the
     * window, where a free b must take the place of the known start */
    assert_int_equal(khsph_fit_growth(t, c, N, 0.002, 0.02, KHSPH_FIT_SINH, &G, &t0, &t1),
                     KHSPH_OK);
    assert_true(fabs(G - 1.2) < 1e-6);
    assert_true(c[(int)lround(t0 / 0.02)] >= 0.002 && c[(int)lround(t1 / 0.02)] <= 0.02);
    assert_int_equal(khsph_fit_growth(t, c, N, 0.002, 0.02, KHSPH_FIT_COSH, &G, NULL, NULL),
                     KHSPH_OK);
    assert_true(fabs(G - 1.2) < 1e-3);
    /* its stable side, zeta0 sin(Omega t): the signed rate is -Omega */
    double d[N];
    for (int i = 0; i < N; i++)
        d[i] = 0.01 * sin(0.9 * t[i]);
    assert_int_equal(khsph_fit_growth(t, d, 40, 0.002, 0.02, KHSPH_FIT_SINH, &G, NULL, NULL),
                     KHSPH_OK);
    assert_true(fabs(G + 0.9) < 1e-6);
    assert_int_equal(khsph_fit_growth(t, c, N, 0.002, 0.02, (khsph_fit_model)3, &G, NULL, NULL),
                     KHSPH_ERR_RANGE);
    assert_int_equal(khsph_fit_growth(t, a, 3, 0.01, 0.05, KHSPH_FIT_EXP, &G, NULL, NULL),
                     KHSPH_ERR_NODATA);
    assert_int_equal(khsph_fit_growth(t, a, N, 0.05, 0.01, KHSPH_FIT_EXP, &G, NULL, NULL),
                     KHSPH_ERR_RANGE);
    assert_int_equal(khsph_fit_growth(t, a, N, 0.01, 0.05, (khsph_fit_model)5, &G, NULL, NULL),
                     KHSPH_ERR_RANGE);
    /* eq. 22 on zeta = zeta0 (1 + 3 t*): G_n = 3 at any level */
    for (int i = 0; i < N; i++)
        a[i] = 0.03 * (1.0 + 3.0 * t[i]);
    double gn, ta;
    assert_int_equal(khsph_growth_eq22(t, a, N, 0.03, 0.1, &gn, &ta), KHSPH_OK);
    assert_true(fabs(gn - 3.0) < 1e-9);
    assert_true(fabs(ta - (0.1 / 0.03 - 1.0) / 3.0) < 1e-9);
    assert_int_equal(khsph_growth_eq22(t, a, N, 0.03, 10.0, &gn, &ta), KHSPH_ERR_NODATA);
}

/* Snapshots: a system's state survives a write and a read bit for bit; every
 * error path returns its code and says what was wrong. */
static double get(const khsph_system *s, khsph_param p)
{
    double v = NAN;
    assert_int_equal(khsph_get(s, p, &v), KHSPH_OK);
    return v;
}

static khsph_source source(const khsph_system *s, khsph_param p)
{
    khsph_source src = (khsph_source)-1;
    assert_int_equal(khsph_param_source(s, p, &src), KHSPH_OK);
    return src;
}

/* Presets work like zstd's compression level: the preset fills in every
 * parameter it governs (flag KHSPH_PFLAG_PRESET) unless the caller set it,
 * before or after choosing the preset; khsph_get returns the effective
 * value and khsph_param_source where it came from. */
/* The mixing-layer thickness sum_j 4 f_j (1 - f_j) band of known distributions:
 * a flat interface on a band edge gives 0, an interface H/2 + zeta sin(kx)
 * gives zeta * int_{-1}^{1} 4 f (1 - f) ds with f = arccos(s)/pi, 1.6211 zeta
 * (within 1 % for bands of zeta/40), fully mixed bands give H; and the
 * system's diagnostic is the function of its particles. */
static void test_mixing_thickness(void **state)
{
    (void)state;
    enum { N = 400 };
    const double dx = 1.0 / N, zeta = 0.1;
    double *y = malloc(N * N * sizeof *y), *vol = malloc(N * N * sizeof *vol), t = -1.0;
    int32_t *ph = malloc(N * N * sizeof *ph);
    assert_non_null(y);
    assert_non_null(ph);
    assert_non_null(vol);
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++) {
            y[i * N + j] = (j + 0.5) * dx;
            ph[i * N + j] = y[i * N + j] < 0.5 ? 2 : 1;
            vol[i * N + j] = dx * dx;
        }
    assert_int_equal(khsph_mixing_thickness_of(N * N, y, ph, NULL, 1, 1, dx, &t), KHSPH_OK);
    assert_true(t == 0.0);
    for (int i = 0; i < N; i++)
        for (int j = 0; j < N; j++)
            ph[i * N + j] = y[i * N + j] < 0.5 + zeta * sin(2 * KHSPH__TEST_PI * (i + 0.5) * dx)
                                ? 2 : 1;
    assert_int_equal(khsph_mixing_thickness_of(N * N, y, ph, vol, 1, 1, dx, &t), KHSPH_OK);
    assert_true(fabs(t / zeta / 1.6211389 - 1.0) < 0.01);
    for (int k = 0; k < N * N; k++)
        ph[k] = 1 + ((k / N) % 2); /* every band alternates along x */
    assert_int_equal(khsph_mixing_thickness_of(N * N, y, ph, NULL, 1, 1, 0, &t), KHSPH_OK);
    assert_true(fabs(t - 1.0) < 1e-12);
    assert_int_equal(khsph_mixing_thickness_of(N * N, NULL, ph, NULL, 1, 1, 0, &t),
                     KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_mixing_thickness_of(N * N, y, ph, NULL, 1, 1, 0, NULL),
                     KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_mixing_thickness_of(N * N, y, ph, NULL, 0, 1, 0, &t), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_mixing_thickness_of(N * N, y, ph, NULL, 1, 1, NAN, &t),
                     KHSPH_ERR_RANGE);
    assert_int_equal(khsph_mixing_thickness_of(0, y, ph, NULL, 1, 1, 0, &t), KHSPH_ERR_RANGE);
    free(y), free(ph), free(vol);
    /* the diagnostic: a flat interface set up on the lattice, then displaced */
    khsph_system *s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 24), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_MIXING_THICKNESS, &t), KHSPH_OK);
    assert_true(t == 0.0);
    khsph_destroy(s);
    s = new_sys();
    assert_int_equal(khsph_set_text(s, "scheme", "paper"), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 24), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_MIXING_THICKNESS, &t), KHSPH_OK);
    assert_true(t > 0.03 && t < 3 * 0.03);
    khsph_destroy(s);
}

/* shear_layer_rate is shear_layer with four values of its own (zeta0 0.0002,
 * the same fit top 0.02 H, equal_stiffness, fit_roughness 0.01): every other
 * parameter, the derived ones and surface tension's settings included, is
 * shear_layer's, whatever carries Ri; a caller's value still wins. */
static void test_shear_layer_rate_preset(void **state)
{
    (void)state;
    const char *carrier[3] = {"gravity", "sigma", "split"};
    for (int c = 0; c < 3; c++) {
        khsph_system *a = new_sys(), *b = new_sys();
        assert_int_equal(khsph_set_text(a, "scheme", "shear_layer_rate"), KHSPH_OK);
        assert_int_equal(khsph_set_text(b, "scheme", "shear_layer"), KHSPH_OK);
        assert_int_equal(khsph_set(b, KHSPH_P_ZETA0, 0.0002), KHSPH_OK);
        assert_int_equal(khsph_set(b, KHSPH_P_FIT_ROUGHNESS, 0.01), KHSPH_OK);
        assert_int_equal(khsph_set_text(b, "sound_speed_rule", "equal_stiffness"), KHSPH_OK);
        for (int k = 0; k < 2; k++) {
            khsph_system *x = k ? b : a;
            assert_int_equal(khsph_set(x, KHSPH_P_DENSITY_RATIO, 5.0), KHSPH_OK);
            assert_int_equal(khsph_set_text(x, "ri_carrier", carrier[c]), KHSPH_OK);
            assert_int_equal(khsph_set(x, KHSPH_P_RICHARDSON, 0.3), KHSPH_OK);
        }
        for (int i = 0; i < khsph_param_count(); i++)
            if (i != KHSPH_P_SCHEME)
                assert_true(get(a, (khsph_param)i) == get(b, (khsph_param)i));
        assert_true(get(a, KHSPH_P_SOUND_SPEED_RULE) == KHSPH_SOUND_EQUAL_STIFFNESS &&
                    get(a, KHSPH_P_FIT_ROUGHNESS) == 0.01 && get(a, KHSPH_P_ZETA0) == 0.0002 &&
                    get(a, KHSPH_P_FIT_HI) == 0.02 && get(a, KHSPH_P_SHEAR_THICKNESS) == 0.05);
        assert_int_equal(source(a, KHSPH_P_SOUND_SPEED_RULE), KHSPH_SOURCE_PRESET);
        /* surface tension's settings, as shear_layer's, where it carries Ri */
        assert_true(get(a, KHSPH_P_H_OVER_DX) == (c ? 2.0 : 1.0));
        khsph_destroy(b);
        /* the caller's rule wins over the preset's */
        assert_int_equal(khsph_set_text(a, "sound_speed_rule", "common"), KHSPH_OK);
        assert_true(get(a, KHSPH_P_SOUND_SPEED_RULE) == KHSPH_SOUND_COMMON);
        assert_int_equal(source(a, KHSPH_P_SOUND_SPEED_RULE), KHSPH_SOURCE_CALLER);
        khsph_destroy(a);
    }
}

/* layer_reynolds: nu = U delta H / Re, the caller's nu wins over a preset's
 * Re, both from the caller is an error, and a caller's Re needs a layer */
static void test_layer_reynolds(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    assert_true(get(s, KHSPH_P_LAYER_REYNOLDS) == 0.0 &&
                get(s, KHSPH_P_KINEMATIC_VISCOSITY) == 0.0);
    assert_int_equal(khsph_set_text(s, "scheme", "shear_layer"), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_LAYER_REYNOLDS, 100.0), KHSPH_OK);
    /* U = 0.5 m/s, delta = 0.05 H, H = 1 m: nu = 2.5e-4 m^2/s */
    assert_true(fabs(get(s, KHSPH_P_KINEMATIC_VISCOSITY) / 2.5e-4 - 1.0) < 1e-12);
    assert_int_equal(source(s, KHSPH_P_KINEMATIC_VISCOSITY), KHSPH_SOURCE_DERIVED);
    assert_int_equal(khsph_set(s, KHSPH_P_HEIGHT, 2.0), KHSPH_OK); /* nu follows H */
    assert_true(fabs(get(s, KHSPH_P_KINEMATIC_VISCOSITY) / 5e-4 - 1.0) < 1e-12);
    assert_int_equal(khsph_set(s, KHSPH_P_HEIGHT, 1.0), KHSPH_OK);
    /* both from the caller: rejected, and nothing changes */
    assert_int_equal(khsph_set(s, KHSPH_P_KINEMATIC_VISCOSITY, 1e-3), KHSPH_ERR_PARAM);
    assert_msg_has(s, "both set");
    assert_true(fabs(get(s, KHSPH_P_KINEMATIC_VISCOSITY) / 2.5e-4 - 1.0) < 1e-12);
    assert_int_equal(khsph_set(s, KHSPH_P_LAYER_REYNOLDS, 0.0), KHSPH_OK);
    assert_true(get(s, KHSPH_P_KINEMATIC_VISCOSITY) == 0.0);
    assert_int_equal(khsph_set(s, KHSPH_P_KINEMATIC_VISCOSITY, 1e-3), KHSPH_OK);
    khsph_destroy(s);
    /* the preset's Re (surface tension carries Ri) gives way to the caller's nu */
    s = new_sys();
    assert_int_equal(khsph_set_text(s, "scheme", "shear_layer"), KHSPH_OK);
    assert_int_equal(khsph_set_text(s, "ri_carrier", "sigma"), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_RICHARDSON, 0.5), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_KINEMATIC_VISCOSITY, 0.0), KHSPH_OK);
    assert_true(get(s, KHSPH_P_KINEMATIC_VISCOSITY) == 0.0 &&
                get(s, KHSPH_P_LAYER_REYNOLDS) == 250.0);
    khsph_destroy(s);
    /* a caller's Re on a vortex sheet: the set-up says why it cannot run */
    s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 24), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_LAYER_REYNOLDS, 250.0), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_ERR_PARAM);
    assert_msg_has(s, "shear_thickness > 0");
    assert_int_equal(khsph_set(s, KHSPH_P_SHEAR_THICKNESS, 0.05), KHSPH_OK); /* order free */
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    assert_true(fabs(get(s, KHSPH_P_KINEMATIC_VISCOSITY) / 1e-4 - 1.0) < 1e-12);
    khsph_destroy(s);
}

/* The dye's parameters: D = U delta H / Pe from layer_peclet, D and Pe both
 * set (D > 0) is an error, a dye parameter without dye = 1 and a Peclet
 * number without a layer are refused at set-up with the reason, and
 * caller-supplied particles take only the indicator's start. */
/* Particle shifting: off by default; refused where the pair list does not
 * reach the shift's kernel (1.95 dx), with the reach in the message; its
 * explicit step bounds dt by cfl 0.8 dx^2 / (shifting h U). */
static void test_shifting_params(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    assert_true(get(s, KHSPH_P_SHIFTING) == 0.0);
    assert_int_equal(khsph_set(s, KHSPH_P_SHIFTING, -1.0), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_set(s, KHSPH_P_SHIFTING, 2.0), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_H_OVER_DX, 0.6), KHSPH_ERR_PARAM); /* 1.8 dx */
    assert_msg_has(s, "reach 1.95 dx");
    assert_msg_has(s, "it reaches 1.8 dx");
    assert_true(get(s, KHSPH_P_H_OVER_DX) == 1.0); /* the refused value is not kept */
    assert_int_equal(khsph_set(s, KHSPH_P_KERNEL, KHSPH_KERNEL_WENDLAND2), KHSPH_OK); /* 2 dx */
    assert_int_equal(khsph_set(s, KHSPH_P_H_OVER_DX, 0.9), KHSPH_ERR_PARAM);          /* 1.8 dx */
    assert_int_equal(khsph_set(s, KHSPH_P_KERNEL, KHSPH_KERNEL_QUINTIC), KHSPH_OK);
    /* the time step: 0.25 * 0.8 dx^2 / (100 dx 0.5 m/s) = dx / 250 s/m at nx = 24 */
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 24), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SHIFTING, 100.0), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    double dt, dx = 1.0 / 24.0;
    assert_int_equal(khsph_dt(s, &dt), KHSPH_OK);
    assert_true(fabs(dt / (dx / 250.0) - 1.0) < 1e-12);
    assert_int_equal(khsph_step(s, 5), KHSPH_OK);
    khsph_destroy(s);
}

static void test_bulk_pressure_params(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    assert_true(get(s, KHSPH_P_BULK_PRESSURE) == 0.0 && get(s, KHSPH_P_BULK_BAND) == 0.15);
    assert_int_equal(khsph_set(s, KHSPH_P_BULK_PRESSURE, -1.0), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_set(s, KHSPH_P_BULK_BAND, 0.3), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 24), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_BULK_PRESSURE, 30.0), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_BULK_BAND, 0.25), KHSPH_OK); /* the ramp to the walls */
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    assert_int_equal(khsph_step(s, 5), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_BULK_PRESSURE, 10.0), KHSPH_ERR_STAGE); /* structural */
    khsph_destroy(s);
    /* caller particles have no KHI rest state to take it from */
    s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_BULK_PRESSURE, 30.0), KHSPH_OK);
    const double x[2] = {0.2, 0.6}, y[2] = {0.3, 0.7}, v[2] = {0.0, 0.0};
    const int32_t ph[2] = {2, 1};
    assert_int_equal(khsph_set_particles(s, 2, x, y, v, v, ph, NULL), KHSPH_ERR_PARAM);
    assert_msg_has(s, "bulk_pressure = 30 needs the KHI set-up");
    khsph_destroy(s);
}

static void test_dye_params(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    assert_true(get(s, KHSPH_P_DYE) == 0.0 && get(s, KHSPH_P_DYE_DIFFUSIVITY) == 0.0);
    assert_int_equal(khsph_set_text(s, "scheme", "shear_layer"), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_LAYER_PECLET, 100.0), KHSPH_OK);
    /* U = 0.5 m/s, delta = 0.05 H, H = 1 m: D = 2.5e-4 m^2/s */
    assert_true(fabs(get(s, KHSPH_P_DYE_DIFFUSIVITY) / 2.5e-4 - 1.0) < 1e-12);
    assert_int_equal(source(s, KHSPH_P_DYE_DIFFUSIVITY), KHSPH_SOURCE_DERIVED);
    assert_int_equal(khsph_set(s, KHSPH_P_DYE_DIFFUSIVITY, 1e-3), KHSPH_ERR_PARAM);
    assert_msg_has(s, "both set");
    assert_true(fabs(get(s, KHSPH_P_DYE_DIFFUSIVITY) / 2.5e-4 - 1.0) < 1e-12);
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 24), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_ERR_PARAM); /* no dye to diffuse */
    assert_msg_has(s, "dye_diffusivity is set but dye = 0");
    assert_int_equal(khsph_set(s, KHSPH_P_DYE, 1), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    double v;
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_DYE_AMPLITUDE, &v), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_DYE, 0), KHSPH_ERR_STAGE); /* structural */
    khsph_destroy(s);
    /* a Peclet number on a vortex sheet */
    s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 24), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_DYE, 1), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_LAYER_PECLET, 100.0), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_ERR_PARAM);
    assert_msg_has(s, "layer_peclet = 100 needs a shear layer");
    khsph_destroy(s);
    /* a profile without the dye; a profile with caller-supplied particles */
    s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 24), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_DYE_THICKNESS, 0.05), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_ERR_PARAM);
    assert_msg_has(s, "dye_thickness is set but dye = 0");
    assert_int_equal(khsph_set(s, KHSPH_P_DYE, 1), KHSPH_OK);
    double a[2] = {0.25, 0.75}, b[2] = {0.25, 0.75}, z[2] = {0.0, 0.0};
    int32_t ph[2] = {2, 1};
    assert_int_equal(khsph_set_particles(s, 2, a, b, z, z, ph, NULL), KHSPH_ERR_PARAM);
    assert_msg_has(s, "dye_thickness = 0.05 needs the KHI set-up");
    assert_int_equal(khsph_set(s, KHSPH_P_DYE_THICKNESS, 0.0), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SOUND_SPEED, 10.0), KHSPH_OK);
    assert_int_equal(khsph_set_particles(s, 2, a, b, z, z, ph, NULL), KHSPH_OK);
    const double *c;
    const int32_t *pp;
    assert_int_equal(khsph_field_f64(s, KHSPH_FIELD_DYE, &c), KHSPH_OK);
    assert_int_equal(khsph_field_i32(s, KHSPH_FIELD_PHASE, &pp), KHSPH_OK);
    for (int i = 0; i < 2; i++)
        assert_true(c[i] == (pp[i] == 2 ? 1.0 : 0.0));
    khsph_destroy(s);
    /* the measures' arguments */
    double x[2] = {0.1, 0.6}, d[2] = {1.0, 0.5};
    assert_int_equal(khsph_dye_amplitude_of(2, x, NULL, NULL, 1.0, 1.0, &v), KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_dye_amplitude_of(0, x, d, NULL, 1.0, 1.0, &v), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_dye_mixing_thickness_of(2, x, d, NULL, -1.0, 1.0, 0.0, &v),
                     KHSPH_ERR_RANGE);
    assert_int_equal(khsph_dye_mixing_thickness_of(2, x, NULL, NULL, 1.0, 1.0, 0.0, &v),
                     KHSPH_ERR_NULL_ARG);
    assert_int_equal(khsph_snapshot_dye_measures(NULL, &v, &v), KHSPH_ERR_NULL_ARG);
}

static void test_presets(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    /* a new system: the default preset, growth_rate, governs */
    assert_true(get(s, KHSPH_P_SCHEME) == KHSPH_SCHEME_GROWTH_RATE);
    assert_int_equal(source(s, KHSPH_P_SCHEME), KHSPH_SOURCE_DEFAULT);
    int governed = 0;
    for (int i = 0; i < khsph_param_count(); i++) {
        khsph_param p = (khsph_param)i;
        unsigned flags;
        double def;
        assert_int_equal(khsph_param_info(p, &def, NULL, NULL, &flags), KHSPH_OK);
        khsph_source want = (flags & KHSPH_PFLAG_PRESET) ? KHSPH_SOURCE_PRESET
                          : p == KHSPH_P_RICHARDSON ? KHSPH_SOURCE_DERIVED
                                                      : KHSPH_SOURCE_DEFAULT;
        governed += (flags & KHSPH_PFLAG_PRESET) != 0;
        assert_int_equal(source(s, p), want);
        assert_true(get(s, p) == def || p == KHSPH_P_RICHARDSON);
    }
    assert_int_equal(governed, 17);
    assert_true(get(s, KHSPH_P_SEED) == KHSPH_SEED_FLOW && get(s, KHSPH_P_ALPHA) == 0.0 &&
                get(s, KHSPH_P_ZETA0) == 0.01 && get(s, KHSPH_P_FIT_HI) == 0.02 &&
                get(s, KHSPH_P_FIT_LO) == 0.2 * 0.01 &&
                get(s, KHSPH_P_HYDROSTATIC_COMPRESSION) == 0.05 &&
                get(s, KHSPH_P_HYDROSTATIC_REFERENCE) == KHSPH_REFERENCE_LIGHT &&
                get(s, KHSPH_P_STOP_ROUGHNESS) == 0.5);
    /* a value set before the preset is chosen wins over it */
    assert_int_equal(khsph_set(s, KHSPH_P_ALPHA, 0.002), KHSPH_OK);
    assert_int_equal(khsph_set_text(s, "scheme", "paper"), KHSPH_OK);
    assert_true(get(s, KHSPH_P_ALPHA) == 0.002);
    assert_int_equal(source(s, KHSPH_P_ALPHA), KHSPH_SOURCE_CALLER);
    assert_true(get(s, KHSPH_P_BACKGROUND_PRESSURE) == 0.005 && get(s, KHSPH_P_ZETA0) == 0.03 &&
                get(s, KHSPH_P_SEED) == KHSPH_SEED_DISPLACEMENT && get(s, KHSPH_P_FIT_LO) == 0 &&
                get(s, KHSPH_P_FIT_HI) == 0.05);
    assert_int_equal(source(s, KHSPH_P_ZETA0), KHSPH_SOURCE_PRESET);
    assert_int_equal(source(s, KHSPH_P_SCHEME), KHSPH_SOURCE_CALLER);
    /* shear_layer: the layer, its mode's start and the long window; no stop rule */
    assert_int_equal(khsph_set_text(s, "scheme", "shear_layer"), KHSPH_OK);
    assert_true(get(s, KHSPH_P_SHEAR_THICKNESS) == 0.05 && get(s, KHSPH_P_ZETA0) == 0.002 &&
                get(s, KHSPH_P_SEED) == KHSPH_SEED_FLOW && get(s, KHSPH_P_FIT_HI) == 0.02 &&
                get(s, KHSPH_P_FIT_LO) == 0.2 * 0.002 && get(s, KHSPH_P_STOP_ROUGHNESS) == 0 &&
                get(s, KHSPH_P_ALPHA) == 0.002);
    assert_int_equal(source(s, KHSPH_P_SHEAR_THICKNESS), KHSPH_SOURCE_PRESET);
    /* its window's top is a fraction of H, not of the seed: a smaller zeta0
     * lengthens the window (the bottom follows zeta0) */
    {
        khsph_system *t = new_sys();
        assert_int_equal(khsph_set_text(t, "scheme", "shear_layer"), KHSPH_OK);
        assert_int_equal(khsph_set(t, KHSPH_P_ZETA0, 0.0002), KHSPH_OK);
        assert_true(get(t, KHSPH_P_FIT_HI) == 0.02 && get(t, KHSPH_P_FIT_LO) == 0.2 * 0.0002);
        assert_int_equal(source(t, KHSPH_P_FIT_HI), KHSPH_SOURCE_PRESET);
        khsph_destroy(t);
    }
    /* shear_layer where surface tension carries some of Ri: h = 2 dx, c = 40 v_ref,
     * nu = U delta / 250 (U = 0.5 m/s, delta = 0.05 H, H = 1 m) */
    assert_true(get(s, KHSPH_P_H_OVER_DX) == 1.0 && get(s, KHSPH_P_SOUND_SPEED_FACTOR) == 20.0 &&
                get(s, KHSPH_P_KINEMATIC_VISCOSITY) == 0.0);
    assert_int_equal(khsph_set_text(s, "ri_carrier", "sigma"), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_RICHARDSON, 0.5), KHSPH_OK);
    assert_true(get(s, KHSPH_P_H_OVER_DX) == 2.0 && get(s, KHSPH_P_SOUND_SPEED_FACTOR) == 40.0);
    assert_true(fabs(get(s, KHSPH_P_KINEMATIC_VISCOSITY) / 1e-4 - 1.0) < 1e-12);
    assert_true(get(s, KHSPH_P_LAYER_REYNOLDS) == 250.0);
    assert_int_equal(source(s, KHSPH_P_H_OVER_DX), KHSPH_SOURCE_PRESET);
    assert_int_equal(source(s, KHSPH_P_SOUND_SPEED_FACTOR), KHSPH_SOURCE_PRESET);
    assert_int_equal(source(s, KHSPH_P_LAYER_REYNOLDS), KHSPH_SOURCE_PRESET);
    assert_int_equal(source(s, KHSPH_P_KINEMATIC_VISCOSITY), KHSPH_SOURCE_DERIVED);
    assert_int_equal(khsph_set(s, KHSPH_P_VELOCITY, 1.0), KHSPH_OK); /* nu follows U */
    assert_true(fabs(get(s, KHSPH_P_KINEMATIC_VISCOSITY) / 2e-4 - 1.0) < 1e-12);
    assert_int_equal(khsph_set(s, KHSPH_P_VELOCITY, 0.5), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_RICHARDSON, 0.0), KHSPH_OK); /* no tension */
    assert_true(get(s, KHSPH_P_H_OVER_DX) == 1.0 && get(s, KHSPH_P_SOUND_SPEED_FACTOR) == 20.0 &&
                get(s, KHSPH_P_KINEMATIC_VISCOSITY) == 0.0);
    assert_int_equal(khsph_set_text(s, "ri_carrier", "split"), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_RICHARDSON, 0.5), KHSPH_OK);
    assert_true(get(s, KHSPH_P_H_OVER_DX) == 2.0);
    assert_int_equal(khsph_set(s, KHSPH_P_RI_GRAVITY_FRACTION, 1.0), KHSPH_OK); /* all gravity */
    assert_true(get(s, KHSPH_P_H_OVER_DX) == 1.0);
    assert_int_equal(khsph_set(s, KHSPH_P_RI_GRAVITY_FRACTION, 0.5), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_H_OVER_DX, 1.5), KHSPH_OK); /* the caller's wins */
    assert_true(get(s, KHSPH_P_H_OVER_DX) == 1.5 && get(s, KHSPH_P_SOUND_SPEED_FACTOR) == 40.0);
    assert_int_equal(source(s, KHSPH_P_H_OVER_DX), KHSPH_SOURCE_CALLER);
    assert_int_equal(khsph_set_text(s, "scheme", "growth_rate"), KHSPH_OK); /* the layer's only */
    assert_true(get(s, KHSPH_P_SOUND_SPEED_FACTOR) == 20.0);
    assert_int_equal(khsph_set_text(s, "ri_carrier", "given"), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SIGMA, 0.1), KHSPH_OK);
    assert_int_equal(khsph_set_text(s, "scheme", "shear_layer"), KHSPH_OK);
    assert_true(get(s, KHSPH_P_SOUND_SPEED_FACTOR) == 40.0); /* sigma given */
    assert_int_equal(khsph_set(s, KHSPH_P_SIGMA, 0.0), KHSPH_OK);
    assert_true(get(s, KHSPH_P_SOUND_SPEED_FACTOR) == 20.0);
    assert_int_equal(khsph_set_text(s, "scheme", "growth_rate"), KHSPH_OK);
    assert_true(get(s, KHSPH_P_SHEAR_THICKNESS) == 0.0);
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, 4), KHSPH_ERR_RANGE);
    khsph_destroy(s);
    /* ... and so does one set after it */
    s = new_sys();
    assert_int_equal(khsph_set_by_name(s, "scheme", KHSPH_SCHEME_PAPER), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_ALPHA, 0.003), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_GROWTH_RATE), KHSPH_OK);
    assert_true(get(s, KHSPH_P_ALPHA) == 0.003);
    assert_int_equal(source(s, KHSPH_P_ALPHA), KHSPH_SOURCE_CALLER);
    /* a preset value that follows another parameter follows the caller's value */
    assert_int_equal(khsph_set(s, KHSPH_P_ZETA0, 0.02), KHSPH_OK);
    assert_true(get(s, KHSPH_P_FIT_HI) == 0.04 && get(s, KHSPH_P_FIT_LO) == 0.2 * 0.02);
    assert_int_equal(source(s, KHSPH_P_FIT_HI), KHSPH_SOURCE_PRESET);
    assert_int_equal(khsph_set(s, KHSPH_P_MAX_DENSITY_DEVIATION, 0.3), KHSPH_OK);
    assert_true(get(s, KHSPH_P_HYDROSTATIC_COMPRESSION) == 0.15);
    assert_int_equal(khsph_set(s, KHSPH_P_MAX_DENSITY_DEVIATION, 4.0), KHSPH_OK);
    assert_true(get(s, KHSPH_P_HYDROSTATIC_COMPRESSION) == 1.0); /* within its range */
    assert_int_equal(khsph_set(s, KHSPH_P_MAX_DENSITY_DEVIATION, 0.1), KHSPH_OK);
    /* the caller's own and derived values */
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 16), KHSPH_OK);
    assert_int_equal(source(s, KHSPH_P_NX), KHSPH_SOURCE_CALLER);
    assert_int_equal(khsph_set_text(s, "ri_carrier", "gravity"), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_RICHARDSON, 0.2), KHSPH_OK);
    assert_int_equal(source(s, KHSPH_P_RICHARDSON), KHSPH_SOURCE_CALLER);
    assert_int_equal(source(s, KHSPH_P_GRAVITY), KHSPH_SOURCE_DERIVED);
    /* once particles exist the preset is locked, and so are the structural
     * values it filled in, even where they follow a changed parameter */
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_ERR_STAGE);
    assert_msg_has(s, "scheme is structural");
    assert_int_equal(khsph_set(s, KHSPH_P_MAX_DENSITY_DEVIATION, 0.2), KHSPH_OK);
    assert_true(get(s, KHSPH_P_HYDROSTATIC_COMPRESSION) == 0.05);
    assert_int_equal(source(s, KHSPH_P_HYDROSTATIC_COMPRESSION), KHSPH_SOURCE_PRESET);
    assert_int_equal(khsph_set(s, KHSPH_P_ALPHA, 0.01), KHSPH_OK);
    assert_true(get(s, KHSPH_P_ALPHA) == 0.01);
    /* names from the library */
    assert_string_equal(khsph_param_source_name(KHSPH_SOURCE_PRESET), "preset");
    assert_string_equal(khsph_param_source_name(KHSPH_SOURCE_DERIVED), "derived");
    assert_null(khsph_param_source_name(4));
    assert_string_equal(khsph_param_flag_name(4), "preset");
    assert_null(khsph_param_flag_name(5));
    assert_string_equal(khsph_param_choice(KHSPH_P_SCHEME, 1), "growth_rate");
    khsph_source src;
    assert_int_equal(khsph_param_source(s, KHSPH_P_COUNT_, &src), KHSPH_ERR_PARAM);
    assert_int_equal(khsph_param_source(s, KHSPH_P_NX, NULL), KHSPH_ERR_NULL_ARG);
    khsph_destroy(s);
}

static size_t history_count(const khsph_system *s)
{
    size_t n = 0;
    assert_int_equal(khsph_history_count(s, &n), KHSPH_OK);
    return n;
}

static double history_at(const khsph_system *s, int column, size_t i)
{
    double v = NAN;
    assert_int_equal(khsph_history(s, column, i, 1, &v), KHSPH_OK);
    return v;
}

/* The library samples its history after set-up, every sample_every steps
 * and where a call lands on its target time; the stop rules end a call with
 * KHSPH_STOPPED after the sample that meets them and stay met until a stop
 * parameter is set again. */
static void test_history_and_stops(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 20), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    assert_int_equal(history_count(s), 1);
    assert_true(history_at(s, KHSPH_HIST_STEP, 0) == 0 && history_at(s, KHSPH_HIST_TIME, 0) == 0);
    double zeta;
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_AMPLITUDE, &zeta), KHSPH_OK);
    assert_true(history_at(s, KHSPH_HIST_AMPLITUDE, 0) == zeta);
    assert_int_equal(khsph_step(s, 12), KHSPH_OK);
    assert_int_equal(history_count(s), 3); /* steps 0, 5, 10 */
    assert_true(history_at(s, KHSPH_HIST_STEP, 2) == 10);
    double t, target;
    assert_int_equal(khsph_time(s, &t), KHSPH_OK);
    assert_int_equal(khsph_advance(s, t + 1.0, 1), KHSPH_OK); /* one step, not landed */
    assert_int_equal(history_count(s), 3);
    assert_int_equal(khsph_time_of_tstar(s, 0.05, &target), KHSPH_OK);
    assert_true(target == 0.05 * (1.0 / (2.0 * 0.5)));
    assert_int_equal(khsph_advance_to(s, target), KHSPH_OK);
    size_t n = history_count(s);
    assert_true(history_at(s, KHSPH_HIST_TIME, n - 1) == target); /* the landing */
    assert_string_equal(khsph_history_column_name(KHSPH_HIST_TSTAR), "tstar");
    assert_string_equal(khsph_history_column_name(KHSPH_HIST_ROUGHNESS), "roughness");
    assert_null(khsph_history_column_name(KHSPH_HIST_COUNT_));
    double v[4];
    assert_int_equal(khsph_history(s, KHSPH_HIST_COUNT_, 0, 1, v), KHSPH_ERR_PARAM);
    assert_int_equal(khsph_history(s, 0, n - 1, 2, v), KHSPH_ERR_RANGE);
    assert_msg_has(s, "but the history has");
    /* a stop rule: the amplitude (0.03 H at the start) above 0.01 H */
    assert_int_equal(khsph_set(s, KHSPH_P_STOP_AMPLITUDE, 0.01), KHSPH_OK);
    int64_t st0, st1;
    assert_int_equal(khsph_step_count(s, &st0), KHSPH_OK);
    assert_int_equal(khsph_step(s, 100), KHSPH_STOPPED);
    assert_int_equal(khsph_step_count(s, &st1), KHSPH_OK);
    assert_true(st1 > st0 && st1 <= st0 + 5);
    khsph_stop why;
    assert_int_equal(khsph_stop_reason(s, &why), KHSPH_OK);
    assert_int_equal(why, KHSPH_STOP_AMPLITUDE);
    assert_msg_has(s, "reached stop_amplitude = 0.01 H");
    assert_int_equal(khsph_step(s, 100), KHSPH_STOPPED); /* stays met: no step */
    assert_int_equal(khsph_step_count(s, &st0), KHSPH_OK);
    assert_true(st0 == st1);
    assert_int_equal(khsph_set(s, KHSPH_P_STOP_AMPLITUDE, 0.0), KHSPH_OK);
    assert_int_equal(khsph_stop_reason(s, &why), KHSPH_OK);
    assert_int_equal(why, KHSPH_STOP_NONE);
    assert_int_equal(khsph_step(s, 5), KHSPH_OK);
    assert_string_equal(khsph_errname(KHSPH_STOPPED), "KHSPH_STOPPED");
    assert_string_not_equal(khsph_strerror(KHSPH_STOPPED), "unknown error code");
    assert_string_equal(khsph_stop_name(KHSPH_STOP_SATURATED), "saturated");
    assert_null(khsph_stop_name(4));
    khsph_destroy(s);
    /* chunked calls of khsph_advance give one khsph_advance_to's steps and samples */
    khsph_system *a = new_sys(), *b = new_sys();
    for (int k = 0; k < 2; k++) {
        khsph_system *x = k ? b : a;
        assert_int_equal(khsph_set(x, KHSPH_P_NX, 16), KHSPH_OK);
        assert_int_equal(khsph_set(x, KHSPH_P_SAMPLE_EVERY, 3), KHSPH_OK);
        assert_int_equal(khsph_setup_khi(x), KHSPH_OK);
    }
    assert_int_equal(khsph_time_of_tstar(a, 0.1, &target), KHSPH_OK);
    assert_int_equal(khsph_advance_to(a, target), KHSPH_OK);
    int rc;
    while ((rc = khsph_advance(b, target, 7)) == KHSPH_OK && (khsph_time(b, &t), t < target))
        ;
    assert_int_equal(rc, KHSPH_OK);
    assert_int_equal(khsph_advance(b, target, 7), KHSPH_OK); /* landed already: no sample */
    n = history_count(a);
    assert_int_equal(history_count(b), n);
    for (int c = 0; c < KHSPH_HIST_COUNT_; c++)
        for (size_t i = 0; i < n; i++)
            assert_true(history_at(a, c, i) == history_at(b, c, i));
    khsph_destroy(a);
    khsph_destroy(b);
}

/* The history's sampled row is what khsph_get_diag gives for each column, bit
 * for bit, and the same on any thread count: the sampler computes every
 * column in one parallel pass (sums in fixed blocks of particles), the
 * diagnostics one at a time.  A state with a bent, moving interface (paper
 * preset, sine start, L = 1.25) on 1, 2 and 3 threads, 1280 particles: 5 blocks. */
static void test_history_is_diagnostics(void **state)
{
    (void)state;
    static const int col[] = {KHSPH_HIST_AMPLITUDE,        KHSPH_HIST_AMPLITUDE_HALFHEIGHT,
                              KHSPH_HIST_KINETIC_ENERGY,   KHSPH_HIST_POTENTIAL_ENERGY,
                              KHSPH_HIST_MOMENTUM_X,       KHSPH_HIST_DENSITY_DEVIATION,
                              KHSPH_HIST_ROUGHNESS,        KHSPH_HIST_MAX_NEIGHBOURS,
                              KHSPH_HIST_WALL_REFLECTIONS, KHSPH_HIST_VERTICAL_KINETIC_ENERGY};
    static const khsph_diag diag[] = {KHSPH_DIAG_AMPLITUDE,        KHSPH_DIAG_AMPLITUDE_HALFHEIGHT,
                                      KHSPH_DIAG_KINETIC_ENERGY,   KHSPH_DIAG_POTENTIAL_ENERGY,
                                      KHSPH_DIAG_MOMENTUM_X,       KHSPH_DIAG_DENSITY_DEVIATION,
                                      KHSPH_DIAG_ROUGHNESS,        KHSPH_DIAG_MAX_NEIGHBOURS,
                                      KHSPH_DIAG_WALL_REFLECTIONS,
                                      KHSPH_DIAG_VERTICAL_KINETIC_ENERGY};
    enum { NCOL = sizeof col / sizeof col[0] };
    _Static_assert(sizeof diag / sizeof diag[0] == NCOL, "one diagnostic per column");
    _Static_assert(NCOL == KHSPH_HIST_COUNT_ - KHSPH_HIST_AMPLITUDE, "every sampled column");
    double first[NCOL];
    for (int threads = 1; threads <= 3; threads++) {
        khsph_system *s = new_sys();
        assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_NX, 40), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_LENGTH, 1.25), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_THREADS, threads), KHSPH_OK);
        assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
        assert_int_equal(khsph_step(s, 20), KHSPH_OK);
        const size_t last = history_count(s) - 1;
        assert_true(history_at(s, KHSPH_HIST_STEP, last) == 20.0);
        for (int k = 0; k < NCOL; k++) {
            double v = NAN;
            assert_int_equal(khsph_get_diag(s, diag[k], &v), KHSPH_OK);
            const double h = history_at(s, col[k], last);
            if (!(h == v))
                fail_msg("column %d: history %.17g, diagnostic %.17g (%d threads)", col[k], h, v,
                         threads);
            if (threads == 1)
                first[k] = h;
            else if (!(h == first[k]))
                fail_msg("column %d: %.17g on %d threads, %.17g on 1", col[k], h, threads,
                         first[k]);
        }
        double zeta = 0.0, rough = 0.0;
        assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_AMPLITUDE, &zeta), KHSPH_OK);
        assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_ROUGHNESS, &rough), KHSPH_OK);
        assert_true(zeta > 0.005 && rough >= 0.0 && rough < zeta); /* a bent interface */
        khsph_destroy(s);
    }
}

/* The kinetic energies against the particle fields: the vertical one is
 * sum m vy^2 / 2, and with sum m vx^2 / 2 it makes up the whole (to
 * round-off of the block sums).  The shear layer's start seeds vy with its
 * mode, so the vertical energy is small but not 0; the paper's start displaces
 * the interface with the flow still parallel, so it is 0 there. */
static void test_vertical_kinetic_energy(void **state)
{
    (void)state;
    khsph_system *s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_SHEAR_LAYER), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 32), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    assert_int_equal(khsph_step(s, 5), KHSPH_OK);
    size_t n = 0;
    assert_int_equal(khsph_particle_count(s, &n), KHSPH_OK);
    const double *vx, *vy, *m;
    assert_int_equal(khsph_field_f64(s, KHSPH_FIELD_VX, &vx), KHSPH_OK);
    assert_int_equal(khsph_field_f64(s, KHSPH_FIELD_VY, &vy), KHSPH_OK);
    assert_int_equal(khsph_field_f64(s, KHSPH_FIELD_MASS, &m), KHSPH_OK);
    double ex = 0.0, ey = 0.0, kin = NAN, vert = NAN;
    for (size_t i = 0; i < n; i++) {
        ex += 0.5 * m[i] * vx[i] * vx[i];
        ey += 0.5 * m[i] * vy[i] * vy[i];
    }
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_KINETIC_ENERGY, &kin), KHSPH_OK);
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_VERTICAL_KINETIC_ENERGY, &vert), KHSPH_OK);
    assert_true(ey > 0.0 && ey < 0.01 * ex);
    if (!(fabs(vert - ey) <= 1e-12 * ey && fabs(kin - (ex + ey)) <= 1e-12 * kin))
        fail_msg("vertical %.17g against %.17g, total %.17g against %.17g", vert, ey, kin,
                 ex + ey);
    assert_string_equal(khsph_diag_name(KHSPH_DIAG_VERTICAL_KINETIC_ENERGY),
                        "vertical_kinetic_energy");
    khsph_destroy(s);
    s = new_sys(); /* the paper's start: a displaced interface, the flow parallel */
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 40), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_VERTICAL_KINETIC_ENERGY, &vert), KHSPH_OK);
    assert_int_equal(khsph_get_diag(s, KHSPH_DIAG_KINETIC_ENERGY, &kin), KHSPH_OK);
    assert_true(vert == 0.0 && kin > 0.0);
    khsph_destroy(s);
}

/* sound_speed_rule = equal_stiffness: each fluid's equation of state is
 * p = p0 + c_k^2 (rho - rho0_k) with c_k^2 = c^2 rho_min / rho0_k, so the
 * heavy fluid's slope dp/drho is c^2 / density_ratio and the light one's c^2
 * (an explicit c: no hydrostatic floor).  The set-up's target densities
 * follow the rule, so its pressure field (hydrostatic, plus the seeded
 * mode's) is the common rule's to round-off, while the heavy fluid's density
 * departs ratio times as far from its rest density. */
static void test_sound_speed_rule(void **state)
{
    (void)state;
    const double c = 10.0, ratio = 10.0;
    const double *p[2], *rho[2];
    const int32_t *ph[2], *id[2];
    khsph_system *s[2];
    size_t n = 0;
    for (int r = 0; r < 2; r++) {
        s[r] = new_sys();
        assert_int_equal(khsph_set(s[r], KHSPH_P_SCHEME, KHSPH_SCHEME_SHEAR_LAYER), KHSPH_OK);
        assert_int_equal(khsph_set(s[r], KHSPH_P_NX, 32), KHSPH_OK);
        assert_int_equal(khsph_set(s[r], KHSPH_P_DENSITY_RATIO, ratio), KHSPH_OK);
        assert_int_equal(khsph_set(s[r], KHSPH_P_RI_CARRIER, KHSPH_RI_GRAVITY), KHSPH_OK);
        assert_int_equal(khsph_set(s[r], KHSPH_P_RICHARDSON, 0.2), KHSPH_OK);
        assert_int_equal(khsph_set(s[r], KHSPH_P_SOUND_SPEED, c), KHSPH_OK);
        assert_int_equal(khsph_set(s[r], KHSPH_P_SOUND_SPEED_RULE,
                                   r ? KHSPH_SOUND_EQUAL_STIFFNESS : KHSPH_SOUND_COMMON),
                         KHSPH_OK);
        assert_int_equal(khsph_setup_khi(s[r]), KHSPH_OK);
        assert_int_equal(khsph_particle_count(s[r], &n), KHSPH_OK);
        assert_int_equal(khsph_field_f64(s[r], KHSPH_FIELD_PRESSURE, &p[r]), KHSPH_OK);
        assert_int_equal(khsph_field_f64(s[r], KHSPH_FIELD_DENSITY, &rho[r]), KHSPH_OK);
        assert_int_equal(khsph_field_i32(s[r], KHSPH_FIELD_PHASE, &ph[r]), KHSPH_OK);
        assert_int_equal(khsph_field_i32(s[r], KHSPH_FIELD_ID, &id[r]), KHSPH_OK);
    }
    double rho1 = NAN;
    assert_int_equal(khsph_get(s[1], KHSPH_P_RHO1, &rho1), KHSPH_OK);
    double pmax = 0.0, dp = 0.0, dev_ratio_max = 0.0;
    size_t lo[3] = {0}, hi[3] = {0};
    int seen[3] = {0};
    for (size_t i = 0; i < n; i++) {
        assert_int_equal(id[0][i], id[1][i]);
        const int k = ph[1][i];
        pmax = fmax(pmax, fabs(p[0][i]));
        dp = fmax(dp, fabs(p[1][i] - p[0][i]));
        const double r0 = k == 2 ? ratio * rho1 : rho1;
        if (k == 2 && fabs(rho[0][i] - r0) > 1e-9 * r0)
            dev_ratio_max = fmax(dev_ratio_max, (rho[1][i] - r0) / (rho[0][i] - r0));
        if (!seen[k] || rho[1][i] < rho[1][lo[k]])
            lo[k] = i;
        if (!seen[k] || rho[1][i] > rho[1][hi[k]])
            hi[k] = i;
        seen[k] = 1;
    }
    if (!(dp <= 1e-12 * pmax))
        fail_msg("set-up pressure differs by %.3g Pa between the rules (|p| up to %.3g)", dp, pmax);
    if (!(fabs(dev_ratio_max - ratio) < 1e-6 * ratio))
        fail_msg("heavy density departs %.9g times as far, want %g", dev_ratio_max, ratio);
    for (int k = 1; k <= 2; k++) {
        const double slope = (p[1][hi[k]] - p[1][lo[k]]) / (rho[1][hi[k]] - rho[1][lo[k]]);
        const double want = k == 2 ? c * c / ratio : c * c;
        if (!(fabs(slope / want - 1.0) < 1e-9))
            fail_msg("phase %d: dp/drho %.12g, want %.12g", k, slope, want);
    }
    khsph_destroy(s[0]);
    khsph_destroy(s[1]);
}

/* The measured growth rate by the library's rules (khsph.h) on synthetic
 * histories, where the answer is known exactly. */
static void test_growth_measure(void **state)
{
    (void)state;
    enum { N = 101 };
    double t[N], z[N], r[N], v[KHSPH_GROWTH_COUNT_];
    khsph_system *s = new_sys(); /* growth_rate: seed flow, sinh model, 0.002..0.02 H */
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 40), KHSPH_OK);
    for (int i = 0; i < N; i++) {
        t[i] = 0.01 * i;
        z[i] = 0.01 * sinh(2.0 * t[i]) / 2.0 * 2.0; /* zeta0 (G0/G) sinh(G t), G0/G = 1 */
        r[i] = t[i] < 0.5 ? 0.0 : 1.0;              /* rough from t* = 0.5 */
    }
    assert_int_equal(khsph_growth_of(s, N, t, z, NULL, KHSPH_FIT_BY_SEED, v, KHSPH_GROWTH_COUNT_),
                     KHSPH_OK);
    assert_true(fabs(v[KHSPH_GROWTH_RATE] - 2.0) < 1e-6);
    assert_true(fabs(v[KHSPH_GROWTH_RATE_EARLY] - 2.0) < 1e-6);
    assert_true(v[KHSPH_GROWTH_MODEL] == KHSPH_FIT_SINH);
    assert_true(v[KHSPH_GROWTH_AMP_FROM] == 0.002 && v[KHSPH_GROWTH_AMP_TO] == 0.02);
    int inside = 0;
    for (int i = 0; i < N && z[i] <= 0.02; i++)
        inside += z[i] >= 0.002;
    assert_true(v[KHSPH_GROWTH_SAMPLES] == inside);
    unsigned f = (unsigned)v[KHSPH_GROWTH_FLAGS];
    assert_true((f & KHSPH_GROWTH_FITTED) && (f & KHSPH_GROWTH_TOP_REACHED) &&
                !(f & KHSPH_GROWTH_ROUGHNESS_ENDED));
    /* G_e = 2.962 for density ratio 2 at Ri = 0: 2 is 32 % off */
    assert_true(f & KHSPH_GROWTH_FAR_FROM_THEORY);
    double ge;
    assert_int_equal(khsph_theory_growth_rate(2.0, 0.0, 1, &ge), KHSPH_OK);
    assert_true(fabs(v[KHSPH_GROWTH_THEORY] - ge) < 1e-12 && fabs(ge - 2.962) < 1e-3);
    assert_true(isnan(v[KHSPH_GROWTH_MAX_DENSITY_DEVIATION]) &&
                isnan(v[KHSPH_GROWTH_WALL_REFLECTIONS]));
    /* the roughness limit (fit_roughness dx = 0.001 / 40) ends the window at t* = 0.5 */
    assert_int_equal(khsph_growth_of(s, N, t, z, r, KHSPH_FIT_BY_SEED, v, KHSPH_GROWTH_COUNT_),
                     KHSPH_OK);
    f = (unsigned)v[KHSPH_GROWTH_FLAGS];
    assert_true(f & KHSPH_GROWTH_ROUGHNESS_ENDED);
    assert_true(v[KHSPH_GROWTH_ROUGHNESS_TSTAR] == t[50] && v[KHSPH_GROWTH_TSTAR_TO] == t[49]);
    assert_true(fabs(v[KHSPH_GROWTH_RATE] - 2.0) < 1e-6);
    /* the paper's start zeta0 cosh(G t*): the cosh model from zeta(0), and eq. 22 */
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_OK);
    for (int i = 0; i < N; i++)
        z[i] = 0.03 * cosh(1.5 * t[i]);
    assert_int_equal(khsph_growth_of(s, N, t, z, r, KHSPH_FIT_BY_SEED, v, KHSPH_GROWTH_COUNT_),
                     KHSPH_OK);
    assert_true(v[KHSPH_GROWTH_MODEL] == KHSPH_FIT_COSH && fabs(v[KHSPH_GROWTH_RATE] - 1.5) < 1e-6);
    assert_true(v[KHSPH_GROWTH_AMP_FROM] == 0.03 && v[KHSPH_GROWTH_ZETA0] == 0.03);
    double gn, ta;
    assert_int_equal(khsph_growth_eq22(t, z, N, 0.03, 0.1, &gn, &ta), KHSPH_ERR_NODATA);
    assert_true(isnan(v[KHSPH_GROWTH_EQ22]));
    /* a caller's model, and the quality of a noisy history */
    z[60] *= 1.1;
    assert_int_equal(khsph_growth_of(s, N, t, z, NULL, KHSPH_FIT_EXP, v, KHSPH_GROWTH_COUNT_),
                     KHSPH_OK);
    assert_true(v[KHSPH_GROWTH_MODEL] == KHSPH_FIT_EXP);
    assert_true((unsigned)v[KHSPH_GROWTH_FLAGS] & KHSPH_GROWTH_NOISY);
    assert_true(v[KHSPH_GROWTH_MAX_AMPLITUDE_JUMP] > 0.09);
    /* too few samples: every item written, the rate NaN, the reason given */
    for (int k = 0; k < KHSPH_GROWTH_COUNT_; k++)
        v[k] = -1.0;
    assert_int_equal(khsph_growth_of(s, 3, t, z, NULL, KHSPH_FIT_BY_SEED, v, KHSPH_GROWTH_COUNT_),
                     KHSPH_ERR_NODATA);
    assert_true(isnan(v[KHSPH_GROWTH_RATE]) && v[KHSPH_GROWTH_SAMPLES] == 0 &&
                v[KHSPH_GROWTH_HISTORY_SAMPLES] == 3);
    assert_msg_has(s, "samples in the window");
    /* count: only the first items are written */
    double w[2] = {-1, -1};
    assert_int_equal(khsph_growth_of(s, N, t, z, NULL, KHSPH_FIT_BY_SEED, w, 1), KHSPH_OK);
    assert_true(w[0] > 0 && w[1] == -1);
    /* bad input */
    assert_int_equal(khsph_set(s, KHSPH_P_FIT_LO, 0.06), KHSPH_OK);
    assert_int_equal(khsph_growth_of(s, N, t, z, NULL, KHSPH_FIT_BY_SEED, v, KHSPH_GROWTH_COUNT_),
                     KHSPH_ERR_RANGE);
    assert_msg_has(s, "is not below its top");
    assert_int_equal(khsph_set(s, KHSPH_P_FIT_LO, 0.0), KHSPH_OK);
    assert_int_equal(khsph_growth_of(s, N, t, z, NULL, (khsph_fit_model)7, v, 1), KHSPH_ERR_RANGE);
    t[5] = t[4];
    assert_int_equal(khsph_growth_of(s, N, t, z, NULL, KHSPH_FIT_EXP, v, 1), KHSPH_ERR_RANGE);
    assert_msg_has(s, "t* increasing");
    assert_int_equal(khsph_growth_of(s, N, NULL, z, NULL, KHSPH_FIT_EXP, v, 1), KHSPH_ERR_NULL_ARG);
    /* a system without samples */
    assert_int_equal(khsph_set(s, KHSPH_P_SAMPLE_EVERY, 0), KHSPH_OK);
    assert_int_equal(khsph_growth(s, KHSPH_FIT_BY_SEED, v, KHSPH_GROWTH_COUNT_), KHSPH_ERR_NODATA);
    assert_string_equal(khsph_growth_item_name(KHSPH_GROWTH_RATE), "rate");
    assert_string_equal(khsph_growth_item_name(KHSPH_GROWTH_HISTORY_SAMPLES), "history_samples");
    assert_null(khsph_growth_item_name(KHSPH_GROWTH_COUNT_));
    assert_string_equal(khsph_growth_flag_name(2), "roughness_ended");
    assert_null(khsph_growth_flag_name(8));
    assert_string_equal(khsph_fit_model_name(KHSPH_FIT_BY_SEED), "by_seed");
    assert_null(khsph_fit_model_name(4));
    khsph_destroy(s);
}

static void test_snapshots(void **state)
{
    (void)state;
    char dir[] = "/tmp/khsph_api_XXXXXX", path[256], err[512];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/s.h5", dir);
    khsph_system *s = new_sys();
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 40), KHSPH_OK);
    assert_int_equal(khsph_setup_khi(s), KHSPH_OK);
    assert_int_equal(khsph_step(s, 2), KHSPH_OK);
    khsph_snapshot *a = NULL, *b = NULL;
    assert_int_equal(khsph_snapshot_from_system(s, &a), KHSPH_OK);
    int have_h5 = khsph_has_feature("hdf5");
    int rc = khsph_snapshot_write(a, path, err, sizeof err);
    if (!have_h5) {
        assert_int_equal(rc, KHSPH_ERR_UNSUPPORTED);
        khsph_snapshot_free(a);
        khsph_destroy(s);
        return;
    }
    assert_int_equal(rc, KHSPH_OK);
    assert_int_equal(khsph_snapshot_read(path, &b, err, sizeof err), KHSPH_OK);
    size_t n, nb;
    khsph_particle_count(s, &n);
    khsph_snapshot_count(b, &nb);
    assert_int_equal(n, nb);
    double v1, v2;
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++) {
        const double *da, *db;
        if (f == KHSPH_FIELD_DYE) { /* no dye in this run: absent from both */
            assert_int_equal(khsph_snapshot_field(a, (khsph_field)f, &da), KHSPH_ERR_NODATA);
            assert_int_equal(khsph_snapshot_field(b, (khsph_field)f, &db), KHSPH_ERR_NODATA);
            assert_int_equal(khsph_snapshot_dye_measures(b, &v1, NULL), KHSPH_ERR_NODATA);
            continue;
        }
        assert_int_equal(khsph_snapshot_field(a, (khsph_field)f, &da), KHSPH_OK);
        assert_int_equal(khsph_snapshot_field(b, (khsph_field)f, &db), KHSPH_OK);
        assert_memory_equal(da, db, n * sizeof *da);
    }
    double t, ts;
    int64_t step;
    khsph_snapshot_get_time(b, &t, &ts, &step);
    assert_int_equal(step, 2);
    khsph_time(s, &v1);
    assert_true(t == v1);
    for (int p = 0; p < KHSPH_P_COUNT_; p++) {
        assert_int_equal(khsph_snapshot_param(b, (khsph_param)p, &v1), KHSPH_OK);
        khsph_get(s, (khsph_param)p, &v2);
        assert_true(v1 == v2);
    }
    /* the amplitude of the snapshot is the system's (volumes m/rho vs 1/psi) */
    khsph_get_diag(s, KHSPH_DIAG_AMPLITUDE, &v1);
    assert_int_equal(khsph_snapshot_amplitude(b, &v2, NULL), KHSPH_OK);
    assert_true(fabs(v2 / v1 - 1.0) < 1e-10);
    khsph_snapshot_free(b);
    /* errors */
    snprintf(path, sizeof path, "%s/missing", dir);
    assert_int_equal(khsph_snapshot_read(path, &b, err, sizeof err), KHSPH_ERR_IO);
    assert_null(b);
    assert_non_null(strstr(err, "cannot read"));
    snprintf(path, sizeof path, "%s/junk.h5", dir);
    FILE *f = fopen(path, "w");
    fputs("not an hdf5 file at all", f);
    fclose(f);
    assert_int_equal(khsph_snapshot_read(path, &b, err, sizeof err), KHSPH_ERR_FORMAT);
    assert_non_null(strstr(err, "is not a khsph file"));
    snprintf(path, sizeof path, "%s/no/such/folder/s.h5", dir);
    assert_int_equal(khsph_snapshot_write(a, path, err, sizeof err), KHSPH_ERR_IO);
    assert_non_null(strstr(err, "cannot create"));
    assert_int_equal(khsph_snapshot_write(NULL, path, NULL, 0), KHSPH_ERR_NULL_ARG);
    khsph_snapshot *c;
    assert_int_equal(khsph_snapshot_new(0, &c), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_snapshot_new(3, &c), KHSPH_OK);
    const double bad_phase[3] = {1, 2, 3}, xs[3] = {0.1, 0.2, 0.3}, nanv[3] = {0, NAN, 0};
    const double *d;
    assert_int_equal(khsph_snapshot_set_field(c, KHSPH_FIELD_PHASE, bad_phase), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_snapshot_set_field(c, KHSPH_FIELD_Y, nanv), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_snapshot_set_field(c, KHSPH_FIELD_X, xs), KHSPH_OK);
    assert_int_equal(khsph_snapshot_field(c, KHSPH_FIELD_Y, &d), KHSPH_ERR_NODATA);
    assert_int_equal(khsph_snapshot_field(c, (khsph_field)99, &d), KHSPH_ERR_PARAM);
    snprintf(path, sizeof path, "%s/c.h5", dir);
    assert_int_equal(khsph_snapshot_write(c, path, err, sizeof err), KHSPH_ERR_NODATA);
    assert_non_null(strstr(err, "x, y and phase"));
    assert_int_equal(khsph_snapshot_param(c, KHSPH_P_NX, &v1), KHSPH_ERR_NODATA);
    assert_int_equal(khsph_snapshot_set_param(c, KHSPH_P_NX, NAN), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_snapshot_set_time(c, 0, INFINITY, 0), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_snapshot_amplitude(c, &v1, NULL), KHSPH_ERR_NODATA);
    khsph_snapshot_free(c);
    khsph_snapshot_free(NULL);
    /* XDMF: a folder that does not exist */
    const char *names[1] = {"s.h5"};
    double times[1] = {0};
    size_t counts[1] = {n};
    assert_int_equal(khsph_xdmf_write(path, 1, names, times, counts, err, sizeof err), KHSPH_OK);
    /* the points' data named: only fields that are not the geometry */
    const khsph_field with_dye[2] = {KHSPH_FIELD_PHASE, KHSPH_FIELD_DYE};
    const khsph_field geometry[1] = {KHSPH_FIELD_Y};
    assert_int_equal(khsph_xdmf_write_fields(path, 1, names, times, counts, with_dye, 2, err,
                                             sizeof err), KHSPH_OK);
    assert_int_equal(khsph_xdmf_write_fields(path, 1, names, times, counts, geometry, 1, err,
                                             sizeof err), KHSPH_ERR_ARG);
    assert_non_null(strstr(err, "geometry"));
    assert_int_equal(khsph_xdmf_write_fields(path, 1, names, times, counts, NULL, 1, err,
                                             sizeof err), KHSPH_ERR_NULL_ARG);
    snprintf(path, sizeof path, "%s/no/x.xdmf", dir);
    assert_int_equal(khsph_xdmf_write(path, 1, names, times, counts, err, sizeof err),
                     KHSPH_ERR_IO);
    /* amplitude of arbitrary data */
    const int32_t ph[3] = {2, 2, 1};
    assert_int_equal(khsph_amplitude_of(3, xs, ph, NULL, 0.0, 1.0, 0, &v1, NULL), KHSPH_ERR_RANGE);
    assert_int_equal(khsph_amplitude_of(3, NULL, ph, NULL, 1.0, 1.0, 0, &v1, NULL),
                     KHSPH_ERR_NULL_ARG);
    khsph_snapshot_free(a);
    khsph_destroy(s);
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_version_and_errors),
        cmocka_unit_test(test_null_args),
        cmocka_unit_test(test_param_table),
        cmocka_unit_test(test_param_errors),
        cmocka_unit_test(test_richardson),
        cmocka_unit_test(test_stages),
        cmocka_unit_test(test_setup_errors),
        cmocka_unit_test(test_theory),
        cmocka_unit_test(test_fits),
        cmocka_unit_test(test_presets),
        cmocka_unit_test(test_shear_layer_rate_preset),
        cmocka_unit_test(test_layer_reynolds),
        cmocka_unit_test(test_dye_params),
        cmocka_unit_test(test_shifting_params),
        cmocka_unit_test(test_bulk_pressure_params),
        cmocka_unit_test(test_mixing_thickness),
        cmocka_unit_test(test_history_and_stops),
        cmocka_unit_test(test_history_is_diagnostics),
        cmocka_unit_test(test_vertical_kinetic_energy),
        cmocka_unit_test(test_sound_speed_rule),
        cmocka_unit_test(test_growth_measure),
        cmocka_unit_test(test_snapshots),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
