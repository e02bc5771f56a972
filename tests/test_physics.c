/* test_physics.c -- physics: conservation, a resting stratified fluid,
 * growth of the KHI against linear theory, thread-count independence.
 * Floating-point exceptions (invalid, divide by zero, overflow) are trapped,
 * so a NaN or inf born anywhere in a step fails the test where it is born. */
#define _GNU_SOURCE
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <fenv.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "khsph.h"

#define OK(call) assert_int_equal((call), KHSPH_OK)
/* A new system with the paper's preset: the tests of the scheme's pieces
 * check the published scheme (each sets what else it needs). */
#define CREATE_PAPER(sp)                                          \
    do {                                                          \
        OK(khsph_create(sp));                                     \
        OK(khsph_set(*(sp), KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER)); \
    } while (0)

static int trap_fpe(void **state)
{
    (void)state;
    feenableexcept(FE_INVALID | FE_DIVBYZERO | FE_OVERFLOW);
    return 0;
}

static khsph_system *khi(int nx, double ratio, const char *carrier, double ri)
{
    khsph_system *s = NULL;
    CREATE_PAPER(&s);
    OK(khsph_set(s, KHSPH_P_NX, nx));
    OK(khsph_set(s, KHSPH_P_DENSITY_RATIO, ratio));
    OK(khsph_set_text(s, "ri_carrier", carrier));
    OK(khsph_set(s, KHSPH_P_RICHARDSON, ri));
    return s;
}

static double diag(const khsph_system *s, khsph_diag d)
{
    double v;
    OK(khsph_get_diag(s, d, &v));
    return v;
}

/* Pair forces are antisymmetric and the wall ghosts push along y only, so
 * with sigma = 0 (CSF is a per-particle body force, not pairwise) the total
 * x-momentum is conserved to round-off: bound 1e-12 of sum m |vx|.  Masses
 * never change: each particle keeps its mass bit for bit. */
static void test_conservation(void **state)
{
    (void)state;
    khsph_system *s = khi(32, 2.0, "gravity", 0.3);
    OK(khsph_setup_khi(s));
    size_t n;
    OK(khsph_particle_count(s, &n));
    double *m = malloc(n * sizeof *m), *vx = malloc(n * sizeof *vx);
    double *id = malloc(n * sizeof *id), *mass0 = malloc(n * sizeof *mass0);
    OK(khsph_copy_field(s, KHSPH_FIELD_MASS, m, n));
    OK(khsph_copy_field(s, KHSPH_FIELD_ID, id, n));
    for (size_t i = 0; i < n; i++)
        mass0[(size_t)id[i]] = m[i];
    OK(khsph_copy_field(s, KHSPH_FIELD_VX, vx, n));
    double scale = 0.0;
    for (size_t i = 0; i < n; i++)
        scale += m[i] * fabs(vx[i]);
    double px0 = diag(s, KHSPH_DIAG_MOMENTUM_X), m0 = diag(s, KHSPH_DIAG_MASS);
    OK(khsph_step(s, 300));
    double px1 = diag(s, KHSPH_DIAG_MOMENTUM_X), m1 = diag(s, KHSPH_DIAG_MASS);
    assert_true(fabs(px1 - px0) < 1e-12 * scale);
    /* each particle keeps its mass exactly; the sum changes by round-off
     * only, since particles are summed in a new (cell) order */
    OK(khsph_copy_field(s, KHSPH_FIELD_MASS, m, n));
    OK(khsph_copy_field(s, KHSPH_FIELD_ID, id, n));
    for (size_t i = 0; i < n; i++)
        assert_true(m[i] == mass0[(size_t)id[i]]);
    assert_true(fabs(m1 - m0) < 1e-13 * m0);
    /* the flow did move: the test is not vacuous */
    double amp = diag(s, KHSPH_DIAG_AMPLITUDE);
    assert_true(amp > 0.0);
    free(m);
    free(vx);
    free(id);
    free(mass0);
    khsph_destroy(s);
}

/* Two layers without shear (U = 0) under g = 2 m/s^2, interface amplitude zeta0. */
static khsph_system *still_layers(int nx, double zeta0)
{
    khsph_system *s = NULL;
    CREATE_PAPER(&s);
    OK(khsph_set(s, KHSPH_P_NX, nx));
    OK(khsph_set(s, KHSPH_P_VELOCITY, 0.0));
    OK(khsph_set(s, KHSPH_P_ZETA0, zeta0));
    OK(khsph_set(s, KHSPH_P_GRAVITY, 2.0));
    return s;
}

/* Two layers at rest under gravity (U = 0, flat interface, g = 2 m/s^2,
 * density ratio 2, c = 20 sqrt(g H)): hydrostatic masses and ghost pressures
 * make it an equilibrium of the discrete scheme up to round-off and the
 * SPH gradient error at the density jump, where the kernel sees the mean of
 * the two hydrostatic slopes; that error launches a small adjustment and
 * acoustic ringing.  Bounds: after t = 1 s (1.4 sqrt(H/g)) no particle moves
 * faster than 1e-3 sqrt(g H) (measured 2.8e-4 m/s = 2e-4 sqrt(g H)), and the
 * pressure at mid-depth of each layer is within 3% of the layer's hydrostatic
 * increment rho g H/4 (measured 1.1%, the acoustic ringing). */
static void rest_with(int reference, double bulk_pressure)
{
    khsph_system *s = still_layers(32, 0.0);
    OK(khsph_set(s, KHSPH_P_HYDROSTATIC_REFERENCE, reference));
    OK(khsph_set(s, KHSPH_P_BULK_PRESSURE, bulk_pressure));
    OK(khsph_setup_khi(s));
    OK(khsph_advance_to(s, 1.0));
    size_t n;
    OK(khsph_particle_count(s, &n));
    const double *vx, *vy, *y, *p;
    OK(khsph_field_f64(s, KHSPH_FIELD_VX, &vx));
    OK(khsph_field_f64(s, KHSPH_FIELD_VY, &vy));
    OK(khsph_field_f64(s, KHSPH_FIELD_Y, &y));
    OK(khsph_field_f64(s, KHSPH_FIELD_PRESSURE, &p));
    double vmax = 0.0, c, p0f;
    for (size_t i = 0; i < n; i++)
        vmax = fmax(vmax, hypot(vx[i], vy[i]));
    printf("# rest, hydrostatic_reference %d, bulk_pressure %g: max |v| = %.3e m/s (bound "
           "%.3e)\n", reference, bulk_pressure, vmax, 1e-3 * sqrt(2.0));
    assert_true(vmax < 1e-3 * sqrt(2.0));
    OK(khsph_get(s, KHSPH_P_BACKGROUND_PRESSURE, &p0f));
    c = 20.0 * sqrt(2.0);
    double p0 = p0f * 2000.0 * c * c;
    /* hydrostatic: p = p0 + rho1 g (H/2 - y) above, p0 + rho2 g (H/2 - y) below */
    for (size_t i = 0; i < n; i++) {
        double rho = y[i] < 0.5 ? 2000.0 : 1000.0, ph = p0 + rho * 2.0 * (0.5 - y[i]);
        if (fabs(y[i] - 0.25) < 0.02 || fabs(y[i] - 0.75) < 0.02)
            assert_true(fabs(p[i] - ph) < 0.03 * rho * 2.0 * 0.25);
    }
    khsph_destroy(s);
}

/* ... with either hydrostatic reference (khsph.h): with the light one the
 * pair force sees p - rho1 g (H - y), uniform in the upper layer, and gravity
 * acts as g (1 - rho1/rho_i); the same bounds hold (measured 2.8e-4 and
 * 3.6e-4 m/s).  The bulk's force pressure (bulk_pressure 30 Pa, khsph.h) is a
 * further reference q(y) with -q'(y)/rho_i in gravity's place: the same
 * continuum equations, so the same rest state within the same bounds, its
 * ramp (0.15-0.3 H from H/2) holding the rows at y = 0.25 and 0.75 whose
 * pressure is checked. */
static void test_rest(void **state)
{
    (void)state;
    rest_with(KHSPH_REFERENCE_NONE, 0.0);
    rest_with(KHSPH_REFERENCE_LIGHT, 0.0);
    rest_with(KHSPH_REFERENCE_NONE, 30.0);
    rest_with(KHSPH_REFERENCE_LIGHT, 30.0);
}

/* The sound speed in use, from the set-up's state: p = p0 + c^2 (rho - rho0)
 * with p0 = background_pressure rho_heavy c^2, so c^2 = p / (b rho_heavy +
 * rho - rho0) for any particle (here the first, light or heavy). */
static double sound_speed_in_use(const khsph_system *s, double ratio)
{
    const double *rho, *p;
    const int32_t *phase;
    double b;
    OK(khsph_field_f64(s, KHSPH_FIELD_DENSITY, &rho));
    OK(khsph_field_f64(s, KHSPH_FIELD_PRESSURE, &p));
    OK(khsph_field_i32(s, KHSPH_FIELD_PHASE, &phase));
    OK(khsph_get(s, KHSPH_P_BACKGROUND_PRESSURE, &b));
    const double rho0 = phase[0] == 2 ? 1000.0 * ratio : 1000.0;
    return sqrt(p[0] / (b * 1000.0 * ratio + rho[0] - rho0));
}

/* hydrostatic_compression: density ratio 2 at Ri = 2 by gravity needs g =
 * 8.378 m/s^2 (eq. 21), so with c = 20 U = 10 m/s the bound g H / c^2 on the
 * rest state's compression is 8.4 %.  With hydrostatic_compression = 0.05, c
 * must become sqrt(g H / 0.05) = 12.94 m/s (to 1e-9); with it off, or with
 * sound_speed given, c stays 10 m/s, and so does a case it does not bind
 * (Ri = 0.3, g H / c^2 = 1.3 %).  Each rest state's largest deviation is the
 * KHI layers' g (H/2) / c^2 (reference pressure at the interface) to within
 * the first row's dx/2 and the sine's zeta0: in (0.9, 1] of it. */
static void test_hydrostatic_compression(void **state)
{
    (void)state;
    const double settings[4][3] = {{2.0, 0.0, 0.0}, {2.0, 0.05, 0.0}, {2.0, 0.05, 10.0},
                                   {0.3, 0.05, 0.0}};
    for (int k = 0; k < 4; k++) {
        khsph_system *s = khi(20, 2.0, "gravity", settings[k][0]);
        OK(khsph_set(s, KHSPH_P_HYDROSTATIC_COMPRESSION, settings[k][1]));
        OK(khsph_set(s, KHSPH_P_SOUND_SPEED, settings[k][2]));
        OK(khsph_setup_khi(s));
        double g;
        OK(khsph_get(s, KHSPH_P_GRAVITY, &g));
        const double c = sound_speed_in_use(s, 2.0), dev = diag(s, KHSPH_DIAG_DENSITY_DEVIATION);
        const double want = k == 1 ? sqrt(g / 0.05) : 10.0;
        printf("# hydrostatic_compression %g, sound_speed %g, Ri %g: g = %.4g, c = %.6g m/s "
               "(want %.6g), rest deviation %.4f\n",
               settings[k][1], settings[k][2], settings[k][0], g, c, want, dev);
        assert_true(fabs(c / want - 1.0) < 1e-9);
        const double half = 0.5 * g / (c * c);
        assert_true(dev > 0.9 * half && dev <= half * (1.0 + 1e-12));
        assert_true(k != 1 || dev <= 0.05);
        khsph_destroy(s);
    }
}

/* Smallest value of the pressure field. */
static double min_pressure(const khsph_system *s)
{
    const double *p;
    size_t n;
    OK(khsph_field_f64(s, KHSPH_FIELD_PRESSURE, &p));
    OK(khsph_particle_count(s, &n));
    double m = p[0];
    for (size_t i = 1; i < n; i++)
        m = fmin(m, p[i]);
    return m;
}

/* background_pressure_rule (khsph.h): at t = 0 each particle's summed density
 * is its target, so p = p0 + c^2 (rho_target - rho0) exactly.  Ratio 10 at
 * Ri = 0.6 by gravity (g = 0.3808 m/s^2), c = 20 U = 10 m/s, nx = 20:
 *   scaled, background_pressure 0: the top row is at -rho1 g (H/2 - dx/2)
 *     = -180.9 Pa, the negative pressure the rule is for;
 *   positive, 0: the least pressure is rho_light U^2 = 250 Pa;
 *   positive, 0.001: that plus 0.001 rho_heavy c^2 = 1250 Pa;
 *   dynamic, 0: the least pressure is rho_heavy U^2 = 2500 Pa;
 *   positive, 0.001 set after set-up: the same p0 (the lift is kept), seen
 *     in the pressure field after one step, bit for bit;
 *   khsph_set_particles (reference densities, largest speed 0.8 m/s): the
 *     least pressure is rho_light 0.8^2 = 640 Pa.
 * Tolerance 1e-9 relative (the densities' rounding). */
static void test_pressure_rule(void **state)
{
    (void)state;
    const double U = 0.5, rho1 = 1000.0, rho2 = 10000.0;
    const double want[3] = {0.0, rho1 * U * U, rho1 * U * U + 0.001 * rho2 * 100.0};
    khsph_system *s[4];
    double g = 0.0;
    for (int k = 0; k < 4; k++) {
        s[k] = khi(20, 10.0, "gravity", 0.6);
        OK(khsph_set(s[k], KHSPH_P_BACKGROUND_PRESSURE, k == 2 ? 0.001 : 0.0));
        OK(khsph_set_text(s[k], "background_pressure_rule", k == 0 ? "scaled" : "positive"));
        OK(khsph_setup_khi(s[k]));
        OK(khsph_get(s[k], KHSPH_P_GRAVITY, &g));
        const double m = min_pressure(s[k]);
        const double w = k == 0 ? -1000.0 * g * (0.5 - 0.5 / 20) : want[k < 3 ? k : 1];
        printf("# rule %s, background_pressure %g: least pressure %.6f Pa (want %.6f)\n",
               k == 0 ? "scaled" : "positive", k == 2 ? 0.001 : 0.0, m, w);
        assert_true(fabs(m / w - 1.0) < 1e-9);
    }
    /* dynamic: the least force pressure is lifted to the heavy fluid's rho2 U^2 */
    {
        khsph_system *d = khi(20, 10.0, "gravity", 0.6);
        OK(khsph_set(d, KHSPH_P_BACKGROUND_PRESSURE, 0.0));
        OK(khsph_set_text(d, "background_pressure_rule", "dynamic"));
        OK(khsph_setup_khi(d));
        const double m = min_pressure(d);
        printf("# rule dynamic: least pressure %.6f Pa (want %.6f)\n", m, rho2 * U * U);
        assert_true(fabs(m / (rho2 * U * U) - 1.0) < 1e-9);
        khsph_destroy(d);
    }
    /* the rule is fixed with the particles; background_pressure is not */
    assert_int_equal(khsph_set(s[3], KHSPH_P_BACKGROUND_PRESSURE_RULE, KHSPH_PRESSURE_SCALED),
                     KHSPH_ERR_STAGE);
    OK(khsph_set(s[3], KHSPH_P_BACKGROUND_PRESSURE, 0.001));
    OK(khsph_step(s[2], 1));
    OK(khsph_step(s[3], 1));
    size_t n;
    const double *p2, *p3;
    OK(khsph_particle_count(s[2], &n));
    OK(khsph_field_f64(s[2], KHSPH_FIELD_PRESSURE, &p2));
    OK(khsph_field_f64(s[3], KHSPH_FIELD_PRESSURE, &p3));
    assert_memory_equal(p2, p3, n * sizeof *p2);
    for (int k = 0; k < 4; k++)
        khsph_destroy(s[k]);
    /* particles given by the caller: two rows of each fluid at rest density */
    enum { NP = 4 * 20 };
    double x[NP], y[NP], vx[NP], vy[NP];
    int32_t ph[NP];
    for (int i = 0; i < NP; i++) {
        x[i] = (i % 20 + 0.5) / 20.0;
        y[i] = 0.2 + 0.2 * (i / 20);
        vx[i] = i == 7 ? 0.8 : 0.1;
        vy[i] = 0.0;
        ph[i] = i < 40 ? 2 : 1;
    }
    khsph_system *c = NULL;
    CREATE_PAPER(&c);
    OK(khsph_set(c, KHSPH_P_NX, 20));
    OK(khsph_set(c, KHSPH_P_DENSITY_RATIO, 10.0));
    OK(khsph_set(c, KHSPH_P_BACKGROUND_PRESSURE, 0.0));
    OK(khsph_set(c, KHSPH_P_BACKGROUND_PRESSURE_RULE, KHSPH_PRESSURE_POSITIVE));
    OK(khsph_set_particles(c, NP, x, y, vx, vy, ph, NULL));
    const double m = min_pressure(c);
    printf("# khsph_set_particles, rule positive: least pressure %.6f Pa (want 640)\n", m);
    assert_true(fabs(m / 640.0 - 1.0) < 1e-9);
    khsph_destroy(c);
}

/* hydrostatic_reference = light (khsph.h) with the positive rule: the least
 * force pressure, the light layer's p - rho1 g (H - y) = p0 - rho1 g H/2, is
 * lifted to rho_light U^2, so p0 = rho1 g H/2 + rho_light U^2 and the least
 * pressure (the top row) is rho_light U^2 + rho1 g dx/2 (ratio 10, Ri = 0.6
 * by gravity, nx = 20; tolerance 1e-9 relative).  Without gravity the
 * reference leaves out nothing: a KHI carried by surface tension runs bit
 * for bit as without it.  It is fixed with the particles (KHSPH_ERR_STAGE). */
static void test_hydrostatic_reference(void **state)
{
    (void)state;
    double g;
    khsph_system *s = khi(20, 10.0, "gravity", 0.6);
    OK(khsph_set(s, KHSPH_P_BACKGROUND_PRESSURE, 0.0));
    OK(khsph_set_text(s, "background_pressure_rule", "positive"));
    OK(khsph_set_text(s, "hydrostatic_reference", "light"));
    OK(khsph_setup_khi(s));
    OK(khsph_get(s, KHSPH_P_GRAVITY, &g));
    const double want = 1000.0 * 0.25 + 1000.0 * g * 0.5 / 20, m = min_pressure(s);
    printf("# reference light, rule positive: least pressure %.6f Pa (want %.6f)\n", m, want);
    assert_true(fabs(m / want - 1.0) < 1e-9);
    assert_int_equal(khsph_set(s, KHSPH_P_HYDROSTATIC_REFERENCE, KHSPH_REFERENCE_NONE),
                     KHSPH_ERR_STAGE);
    khsph_destroy(s);
    khsph_system *a = khi(24, 5.0, "sigma", 0.4), *b = khi(24, 5.0, "sigma", 0.4);
    OK(khsph_set(b, KHSPH_P_HYDROSTATIC_REFERENCE, KHSPH_REFERENCE_LIGHT));
    OK(khsph_setup_khi(a));
    OK(khsph_setup_khi(b));
    OK(khsph_step(a, 20));
    OK(khsph_step(b, 20));
    size_t n;
    OK(khsph_particle_count(a, &n));
    for (int f = KHSPH_FIELD_X; f <= KHSPH_FIELD_PRESSURE; f++) {
        const double *fa, *fb;
        OK(khsph_field_f64(a, (khsph_field)f, &fa));
        OK(khsph_field_f64(b, (khsph_field)f, &fb));
        assert_memory_equal(fa, fb, n * sizeof *fa);
    }
    khsph_destroy(a);
    khsph_destroy(b);
}

/* Amplitude samples every `every` steps until t* reaches tmax; returns the count. */
static size_t sample_amplitude(khsph_system *s, double tmax, int every, double *ts, double *amp,
                               size_t cap)
{
    size_t k = 0;
    double tstar = 0.0;
    while (tstar < tmax && k < cap) {
        OK(khsph_tstar(s, &tstar));
        ts[k] = tstar;
        amp[k++] = diag(s, KHSPH_DIAG_AMPLITUDE);
        OK(khsph_step(s, every));
    }
    return k;
}

/* Growth of the paper's case (density ratio 2, Ri = 0.01 by gravity) at
 * nx = 40.  Theory: G_e = G0 sqrt(1 - Ri tanh(pi)) = 2.947 (docs/theory.md).  The
 * start is displacement-only, zeta = zeta0 cosh(G t*) in linear theory, so
 * the rate is fitted as zeta = a e^{G t*} + b e^{-G t*} over zeta < 0.05 H
 * (k zeta < 0.31, before the weakly nonlinear range).  Tolerance 20 %: at
 * nx = 40 the kernel support 3h = 0.075 H smears the shear layer (k delta ~
 * 0.5, which by the piecewise-linear layer estimate lowers growth by about
 * 15-25 %); measured: -13 %.  The amplitude at t = 0 is the staircase of
 * switched particles, within 10 % of zeta0. */
static void test_khi_growth(void **state)
{
    (void)state;
    khsph_system *s = khi(40, 2.0, "gravity", 0.01);
    OK(khsph_set(s, KHSPH_P_THREADS, 2));
    OK(khsph_setup_khi(s));
    enum { MAXS = 4000 };
    static double ts[MAXS], amp[MAXS];
    size_t k = sample_amplitude(s, 0.6, 4, ts, amp, MAXS);
    assert_true(fabs(amp[0] / 0.03 - 1.0) < 0.10);
    double G, ge, t0, t1;
    OK(khsph_linear_growth(s, NULL, &ge));
    assert_true(fabs(ge - 2.947) < 1e-3);
    OK(khsph_fit_growth(ts, amp, k, amp[0], 0.05, KHSPH_FIT_COSH, &G, &t0, &t1));
    printf("# KHI nx=40 r=2 Ri=0.01: fitted G = %.4f, theory %.4f, error %+.1f%% "
           "(t* %.3f..%.3f)\n", G, ge, 100 * (G / ge - 1), t0, t1);
    assert_true(fabs(G / ge - 1.0) < 0.20);
    khsph_destroy(s);
}

/* seed = eigenmode starts the growing linear mode, so linear theory gives
 * zeta = zeta0 exp(G t*) from t = 0 (docs/theory.md; G_e = 2.947 for density ratio
 * 2, Ri = 0.01 by gravity).  An exponential fitted over zeta(0)..1.5 zeta(0)
 * (t* < 0.2, k zeta < 0.3) must be within 15 % of G_e at nx = 40 (the shear
 * layer smeared over the 3h support, as in test_khi_growth; measured -10 %).
 * The displacement-only start, fitted the same way, must be far slower (it
 * starts flat: measured about half), so the test sees the seed itself. */
static double early_exp_rate(int seed)
{
    khsph_system *s = khi(40, 2.0, "gravity", 0.01);
    OK(khsph_set(s, KHSPH_P_THREADS, 2));
    OK(khsph_set(s, KHSPH_P_SEED, seed));
    OK(khsph_setup_khi(s));
    enum { MAXS = 2000 };
    static double ts[MAXS], amp[MAXS];
    size_t k = sample_amplitude(s, 0.45, 2, ts, amp, MAXS);
    double G, t0, t1;
    OK(khsph_fit_growth(ts, amp, k, amp[0], 1.5 * amp[0], KHSPH_FIT_EXP, &G, &t0, &t1));
    khsph_destroy(s);
    return G;
}

static void test_eigenmode_seed(void **state)
{
    (void)state;
    const double ge = 2.9471;
    double g_mode = early_exp_rate(KHSPH_SEED_EIGENMODE);
    double g_disp = early_exp_rate(KHSPH_SEED_DISPLACEMENT);
    printf("# eigenmode seed: early exponential rate %.4f (%+.1f%%), displacement start %.4f, "
           "theory %.4f\n", g_mode, 100 * (g_mode / ge - 1), g_disp, ge);
    assert_true(fabs(g_mode / ge - 1.0) < 0.15);
    assert_true(g_disp < 0.75 * g_mode);
}

/* seed = flow: a flat interface (amplitude 0 at t = 0, no switched phase
 * off the mid-line) and the velocity of the two linear modes that make
 * zeta = zeta0 (G0 / G) sinh(G t*), started at the speed zeta0 G0 (G0 the
 * rate without gravity, 2.962 for density ratio 2; docs/theory.md's growth rate
 * for ratio 2, Ri = 0.3 by gravity: G_e = 2.480 with the walls).  The sinh
 * fit over 0.2 zeta0 .. 2 zeta0 (t* < 0.6, k zeta < 0.13) must be within
 * 10 % of G_e at nx = 40 (measured -5.0 %; the eigenmode seed's rate is 19 %
 * low at this resolution, docs/VALIDATION.md), and the amplitude at t* = 0.2
 * within 5 % of zeta0 (G0 / G_e) sinh(0.2 G_e), so the seed's velocity has the
 * mode's size.  Beyond the border (Ri = 1.2: docs/theory.md's stable side,
 * Omega = G0 sqrt(Ri tanh(pi) - 1) = 1.310) the same start gives
 * zeta0 (G0 / Omega) sin(Omega t*): within 5 % at t* = 0.2 as well, so the
 * start does not vanish near the border.  The grid-scale roughness
 * (KHSPH_DIAG_ROUGHNESS) of the flat start is round-off (below 1e-12 dx),
 * that of the displacement seed's staircase above 0.01 dx (measured 1.7e-14
 * and 0.27 dx). */
static void test_flow_seed(void **state)
{
    (void)state;
    khsph_system *s = khi(40, 2.0, "gravity", 0.3);
    OK(khsph_set(s, KHSPH_P_THREADS, 2));
    OK(khsph_set(s, KHSPH_P_SEED, KHSPH_SEED_FLOW));
    OK(khsph_set(s, KHSPH_P_ZETA0, 0.01));
    OK(khsph_setup_khi(s));
    /* the flat lattice has no grid-scale roughness (round-off), the staircase
     * of the displacement seed has: its switched columns are steps of one dx */
    const double dx = 1.0 / 40, r_flat = diag(s, KHSPH_DIAG_ROUGHNESS);
    khsph_system *st = khi(40, 2.0, "gravity", 0.3);
    OK(khsph_setup_khi(st));
    const double r_stair = diag(st, KHSPH_DIAG_ROUGHNESS);
    khsph_destroy(st);
    printf("# roughness at t = 0: flow seed %.3g dx, displacement staircase %.3g dx\n",
           r_flat / dx, r_stair / dx);
    assert_true(r_flat < 1e-12 * dx);
    assert_true(r_stair > 0.01 * dx);
    enum { MAXS = 2000 };
    static double ts[MAXS], amp[MAXS];
    size_t k = sample_amplitude(s, 0.7, 2, ts, amp, MAXS);
    double ge, G, t0, t1;
    OK(khsph_linear_growth(s, NULL, &ge));
    assert_true(fabs(ge - 2.480) < 1e-3);
    assert_true(amp[0] < 1e-12);
    size_t i = 0;
    while (i < k && ts[i] < 0.2)
        i++;
    assert_true(i < k);
    double g0;
    OK(khsph_theory_growth_rate(2.0, 0.0, 1, &g0));
    assert_true(fabs(g0 - 2.962) < 1e-3);
    const double lin = 0.01 * (g0 / ge) * sinh(ge * ts[i]);
    OK(khsph_fit_growth(ts, amp, k, 0.002, 0.02, KHSPH_FIT_SINH, &G, &t0, &t1));
    printf("# flow seed nx=40 r=2 Ri=0.3: amplitude %.3g at t* = 0, %.5f at t* %.3f (linear "
           "%.5f); sinh fit G = %.4f, theory %.4f, error %+.1f%% (t* %.3f..%.3f)\n",
           amp[0], amp[i], ts[i], lin, G, ge, 100 * (G / ge - 1), t0, t1);
    assert_true(fabs(amp[i] / lin - 1.0) < 0.05);
    assert_true(fabs(G / ge - 1.0) < 0.10);
    khsph_destroy(s);

    s = khi(40, 2.0, "gravity", 1.2);
    OK(khsph_set(s, KHSPH_P_THREADS, 2));
    OK(khsph_set(s, KHSPH_P_SEED, KHSPH_SEED_FLOW));
    OK(khsph_set(s, KHSPH_P_ZETA0, 0.01));
    OK(khsph_setup_khi(s));
    k = sample_amplitude(s, 0.21, 2, ts, amp, MAXS);
    for (i = 0; i < k && ts[i] < 0.2; i++)
        ;
    assert_true(i < k);
    const double om = g0 * sqrt(1.2 * tanh(3.14159265358979323846) - 1.0);
    assert_true(fabs(om - 1.310) < 1e-3);
    const double osc = 0.01 * (g0 / om) * sin(om * ts[i]);
    printf("# flow seed nx=40 r=2 Ri=1.2: amplitude %.5f at t* %.3f, linear %.5f (%+.1f%%)\n",
           amp[i], ts[i], osc, 100 * (amp[i] / osc - 1));
    assert_true(fabs(amp[i] / osc - 1.0) < 0.05);
    khsph_destroy(s);
}

/* Every pass on (gravity, surface tension, artificial viscosity, XSPH, the
 * dye, and with nu > 0 the physical viscosity, the dye's diffusion, particle
 * shifting and the bulk's force pressure): 1 and 2 threads must give bitwise
 * identical particle data. */
static void threads_with(double nu)
{
    khsph_system *s[2];
    for (int k = 0; k < 2; k++) {
        s[k] = khi(32, 5.0, "split", 0.4);
        OK(khsph_set(s[k], KHSPH_P_THREADS, k + 1));
        OK(khsph_set(s[k], KHSPH_P_KINEMATIC_VISCOSITY, nu));
        OK(khsph_set(s[k], KHSPH_P_DYE, 1)); /* carried, and with nu > 0 diffused too */
        OK(khsph_set(s[k], KHSPH_P_DYE_THICKNESS, 0.02));
        OK(khsph_set(s[k], KHSPH_P_DYE_DIFFUSIVITY, nu));
        OK(khsph_set(s[k], KHSPH_P_SHIFTING, nu > 0.0 ? 2.0 : 0.0));
        OK(khsph_set(s[k], KHSPH_P_BULK_PRESSURE, nu > 0.0 ? 30.0 : 0.0));
        OK(khsph_setup_khi(s[k]));
        OK(khsph_step(s[k], 60));
    }
    size_t n;
    OK(khsph_particle_count(s[0], &n));
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++) {
        if (khsph_field_is_int((khsph_field)f)) {
            const int32_t *a, *b;
            OK(khsph_field_i32(s[0], (khsph_field)f, &a));
            OK(khsph_field_i32(s[1], (khsph_field)f, &b));
            assert_memory_equal(a, b, n * sizeof *a);
        } else {
            const double *a, *b;
            OK(khsph_field_f64(s[0], (khsph_field)f, &a));
            OK(khsph_field_f64(s[1], (khsph_field)f, &b));
            assert_memory_equal(a, b, n * sizeof *a);
        }
    }
    double t0, t1;
    OK(khsph_time(s[0], &t0));
    OK(khsph_time(s[1], &t1));
    assert_true(t0 == t1);
    khsph_destroy(s[0]);
    khsph_destroy(s[1]);
}

static void test_threads(void **state)
{
    (void)state;
    threads_with(0.0);
    threads_with(1e-4);
}

/* A run driven past stability fails cleanly: the error names the step, a
 * particle and the quantity, and the state stays at the last completed step
 * (time, step count and fields unchanged by the failed step). */
static void test_failure_keeps_state(void **state)
{
    (void)state;
    khsph_system *s = khi(24, 10.0, "gravity", 0.1);
    OK(khsph_set(s, KHSPH_P_ALPHA, 0.0));
    OK(khsph_set(s, KHSPH_P_DT, 0.02)); /* ~20 times the CFL limit */
    OK(khsph_setup_khi(s));
    int rc = KHSPH_OK;
    int64_t steps_before = 0;
    double t_before = 0.0;
    size_t n;
    OK(khsph_particle_count(s, &n));
    double *x_before = malloc(n * sizeof *x_before), *x_after = malloc(n * sizeof *x_after);
    for (int k = 0; k < 200 && rc == KHSPH_OK; k++) {
        OK(khsph_step_count(s, &steps_before));
        OK(khsph_time(s, &t_before));
        OK(khsph_copy_field(s, KHSPH_FIELD_X, x_before, n));
        rc = khsph_step(s, 1);
    }
    assert_true(rc == KHSPH_ERR_NONFINITE || rc == KHSPH_ERR_DENSITY || rc == KHSPH_ERR_ESCAPE);
    const char *msg = khsph_errmsg(s);
    printf("# failure: %s: %s\n", khsph_errname(rc), msg);
    char want[64];
    snprintf(want, sizeof want, "step %lld ", (long long)(steps_before + 1));
    assert_non_null(strstr(msg, want));
    assert_non_null(strstr(msg, "particle id "));
    assert_non_null(strstr(msg, "state kept at the last completed step"));
    int64_t steps_after;
    double t_after;
    OK(khsph_step_count(s, &steps_after));
    OK(khsph_time(s, &t_after));
    OK(khsph_copy_field(s, KHSPH_FIELD_X, x_after, n));
    assert_true(steps_after == steps_before && t_after == t_before);
    assert_memory_equal(x_before, x_after, n * sizeof *x_before);
    free(x_before);
    free(x_after);
    khsph_destroy(s);
}

/* The walls' barrier (walls = barrier, khsph.h).  A 20 x 20 lattice of one
 * fluid at rest (c = 10 m/s) with one particle of the bottom row thrown at
 * the wall at 2 m/s (Mach 0.2, ten times the flow's usual speed against c):
 *   - with the mirror ghosts alone (walls = ghost) it goes through the wall,
 *     and the run stops with KHSPH_ERR_ESCAPE;
 *   - with the barrier it turns back, and its gap never falls below d*, the
 *     gap at which the barrier's potential c^2 (d0/d + 2 ln(d/d0) - d/d0)
 *     equals its kinetic energy v^2/2 (the fluid's pressure only slows it
 *     further), over 400 steps;
 *   - the barrier is zero beyond dx/4: the KHI case (paper preset, nx 20,
 *     50 steps, no particle within dx/4 of a wall) runs bit for bit as with
 *     walls = ghost. */
static void test_wall_barrier(void **state)
{
    (void)state;
    enum { NL = 20, NP = NL * NL, KICKED = 10 };
    const double dx = 1.0 / NL, c = 10.0, v = 2.0, d0 = 0.25 * dx;
    double x[NP], y[NP], vx[NP], vy[NP];
    int32_t ph[NP];
    for (int i = 0; i < NP; i++) {
        x[i] = (i % NL + 0.5) * dx;
        y[i] = (i / NL + 0.5) * dx;
        vx[i] = vy[i] = 0.0;
        ph[i] = 1;
    }
    vy[KICKED] = -v;
    /* d*: the barrier's potential at d* is v^2/2 (bisection on d/d0) */
    double lo = 1e-6, hi = 1.0;
    for (int k = 0; k < 200; k++) {
        double q = 0.5 * (lo + hi), phi = c * c * (1.0 / q + 2.0 * log(q) - q);
        if (phi > 0.5 * v * v)
            lo = q;
        else
            hi = q;
    }
    const double dstar = lo * d0;
    int rc[2];
    double gap[2];
    for (int m = 0; m < 2; m++) {
        khsph_system *s = NULL;
        CREATE_PAPER(&s);
        OK(khsph_set(s, KHSPH_P_NX, NL));
        OK(khsph_set(s, KHSPH_P_DENSITY_RATIO, 1.0));
        OK(khsph_set(s, KHSPH_P_SOUND_SPEED, c));
        OK(khsph_set(s, KHSPH_P_ALPHA, 0.0));
        OK(khsph_set(s, KHSPH_P_WALLS, m == 0 ? KHSPH_WALLS_GHOST : KHSPH_WALLS_BARRIER));
        OK(khsph_set_particles(s, NP, x, y, vx, vy, ph, NULL));
        gap[m] = 1.0;
        rc[m] = KHSPH_OK;
        for (int k = 0; k < 400 && rc[m] == KHSPH_OK; k++) {
            rc[m] = khsph_step(s, 1);
            const double *py;
            const int32_t *id;
            OK(khsph_field_f64(s, KHSPH_FIELD_Y, &py));
            OK(khsph_field_i32(s, KHSPH_FIELD_ID, &id));
            for (int i = 0; i < NP; i++)
                if (id[i] == KICKED && py[i] < gap[m])
                    gap[m] = py[i];
        }
        printf("# walls = %s: %s after the kick; least gap of the kicked particle %.4g dx "
               "(barrier d0 = 0.25 dx, d* = %.4g dx)\n",
               m == 0 ? "ghost" : "barrier", khsph_errname(rc[m]), gap[m] / dx, dstar / dx);
        khsph_destroy(s);
    }
    assert_int_equal(rc[0], KHSPH_ERR_ESCAPE);
    assert_int_equal(rc[1], KHSPH_OK);
    assert_true(gap[1] >= dstar && gap[1] < d0);
    /* beyond dx/4 the barrier is zero */
    khsph_system *k[2];
    const double *yk[2];
    size_t n;
    for (int m = 0; m < 2; m++) {
        k[m] = khi(20, 2.0, "gravity", 0.1);
        OK(khsph_set(k[m], KHSPH_P_WALLS, m == 0 ? KHSPH_WALLS_GHOST : KHSPH_WALLS_BARRIER));
        OK(khsph_setup_khi(k[m]));
        OK(khsph_step(k[m], 50));
        OK(khsph_field_f64(k[m], KHSPH_FIELD_Y, &yk[m]));
    }
    OK(khsph_particle_count(k[0], &n));
    double least = 1.0;
    for (size_t i = 0; i < n; i++)
        least = fmin(least, fmin(yk[1][i], 1.0 - yk[1][i]));
    assert_true(least > d0);
    assert_memory_equal(yk[0], yk[1], n * sizeof *yk[0]);
    khsph_destroy(k[0]);
    khsph_destroy(k[1]);
}

/* A decaying shear wave (docs/theory.md): in one fluid of kinematic
 * viscosity nu between free-slip walls, u = U cos(k y) with k = 2 pi / H
 * (du/dy = 0 at both walls) decays as exp(-nu k^2 t) with no pressure and no
 * v.  On a 40 x 40 lattice (U = 0.01 m/s, c = 1 m/s, nu = 0.005 m^2/s, no
 * artificial viscosity, no XSPH, no background pressure) the mode's
 * amplitude 2 <u cos(k y)> after 1 s (nu k^2 t = 0.197) must be
 * exp(-nu k^2 t) within 1 % of its change (measured +0.15 %; the artificial
 * viscosity's form used for nu gives +16 %, its lattice sum at h = dx), and
 * without nu it must stay within 0.1 % of U: the decay is the physical
 * viscosity's, not the scheme's. */
static double shear_wave_amplitude(double nu, double t_end)
{
    enum { NL = 40, NP = NL * NL };
    const double k = 2.0 * 3.14159265358979323846, U = 0.01;
    static double x[NP], y[NP], vx[NP], vy[NP];
    static int32_t ph[NP];
    for (int i = 0; i < NP; i++) {
        x[i] = (i % NL + 0.5) / NL;
        y[i] = (i / NL + 0.5) / NL;
        vx[i] = U * cos(k * y[i]);
        vy[i] = 0.0;
        ph[i] = 1;
    }
    khsph_system *s = NULL;
    CREATE_PAPER(&s);
    OK(khsph_set(s, KHSPH_P_NX, NL));
    OK(khsph_set(s, KHSPH_P_DENSITY_RATIO, 1.0));
    OK(khsph_set(s, KHSPH_P_SOUND_SPEED, 1.0));
    OK(khsph_set(s, KHSPH_P_ALPHA, 0.0));
    OK(khsph_set(s, KHSPH_P_XSPH_EPSILON, 0.0));
    OK(khsph_set(s, KHSPH_P_BACKGROUND_PRESSURE, 0.0));
    OK(khsph_set(s, KHSPH_P_KINEMATIC_VISCOSITY, nu));
    OK(khsph_set(s, KHSPH_P_THREADS, 2));
    OK(khsph_set_particles(s, NP, x, y, vx, vy, ph, NULL));
    OK(khsph_advance_to(s, t_end));
    const double *py, *pvx;
    OK(khsph_field_f64(s, KHSPH_FIELD_Y, &py));
    OK(khsph_field_f64(s, KHSPH_FIELD_VX, &pvx));
    double a = 0.0;
    for (int i = 0; i < NP; i++)
        a += 2.0 * pvx[i] * cos(k * py[i]) / NP;
    khsph_destroy(s);
    return a / U;
}

static void test_viscous_decay(void **state)
{
    (void)state;
    const double nu = 0.005, k = 2.0 * 3.14159265358979323846, t = 1.0;
    const double theory = exp(-nu * k * k * t);
    const double a = shear_wave_amplitude(nu, t), a0 = shear_wave_amplitude(0.0, t);
    const double err = (a - theory) / (1.0 - theory);
    printf("# shear wave, nu = %g m^2/s: amplitude %.5f after %g s, theory exp(-nu k^2 t) = "
           "%.5f (%+.2f %% of the decay); inviscid %.5f\n", nu, a, t, theory, 100 * err, a0);
    assert_true(fabs(err) < 0.01);
    assert_true(fabs(a0 - 1.0) < 1e-3);
}

/* The dye's diffusion across a flat interface at rest (density ratio 1, no
 * gravity, U = 0: the lattice stays put).  From the step C = 1 below y = H/2
 * and 0 above, the diffusion equation gives C(y, t) = erfc((y - H/2) /
 * (2 sqrt(D t))) / 2 (the walls, 10 diffusion lengths away, add nothing).
 * With D = 0.01 m^2/s and t = 0.25 s the profile's width 2 sqrt(D t) is
 * 0.1 H = 3.2 dx at nx = 32.  Bounds: every row's mean C within 0.01 of the
 * erfc (measured 6.5e-3; 1.2e-3 at nx = 64, width 6.4 dx: the discrete
 * Laplacian's error falls at second order in dx / width), the
 * dye's volume sum_i C_i / psi_i kept to 1e-12, and without diffusion the
 * dye unchanged to the bit. */
static khsph_system *dye_at_rest(double D)
{
    khsph_system *s = still_layers(32, 0.0);
    OK(khsph_set(s, KHSPH_P_GRAVITY, 0.0));
    OK(khsph_set(s, KHSPH_P_DENSITY_RATIO, 1.0));
    OK(khsph_set(s, KHSPH_P_SOUND_SPEED, 1.0));
    OK(khsph_set(s, KHSPH_P_DYE, 1));
    OK(khsph_set(s, KHSPH_P_DYE_DIFFUSIVITY, D));
    OK(khsph_set(s, KHSPH_P_THREADS, 2));
    OK(khsph_setup_khi(s));
    return s;
}

static double dye_volume(const khsph_system *s, size_t n)
{
    const double *c, *rho, *m;
    OK(khsph_field_f64(s, KHSPH_FIELD_DYE, &c));
    OK(khsph_field_f64(s, KHSPH_FIELD_DENSITY, &rho));
    OK(khsph_field_f64(s, KHSPH_FIELD_MASS, &m));
    double v = 0.0;
    for (size_t i = 0; i < n; i++)
        v += c[i] * m[i] / rho[i];
    return v;
}

static void test_dye_diffusion(void **state)
{
    (void)state;
    const double D = 0.01, t = 0.25, w = 2.0 * sqrt(D * t);
    khsph_system *s = dye_at_rest(D);
    size_t n;
    OK(khsph_particle_count(s, &n));
    const double v0 = dye_volume(s, n);
    OK(khsph_advance_to(s, t));
    const double v1 = dye_volume(s, n);
    enum { NY = 32 };
    double sum[NY] = {0}, cnt[NY] = {0};
    const double *y, *c;
    OK(khsph_field_f64(s, KHSPH_FIELD_Y, &y));
    OK(khsph_field_f64(s, KHSPH_FIELD_DYE, &c));
    for (size_t i = 0; i < n; i++) {
        const int j = (int)floor(y[i] * NY);
        assert_true(j >= 0 && j < NY);
        sum[j] += c[i];
        cnt[j] += 1.0;
    }
    double worst = 0.0;
    for (int j = 0; j < NY; j++) {
        const double yj = (j + 0.5) / NY, exact = 0.5 * erfc((yj - 0.5) / w);
        worst = fmax(worst, fabs(sum[j] / cnt[j] - exact));
    }
    printf("# dye at rest, D = %g m^2/s, t = %g s (width %.3g H): rows' mean C within %.2e of "
           "the erfc; dye volume changed by %.1e\n", D, t, w, worst, fabs(v1 / v0 - 1.0));
    assert_true(worst < 0.01);
    assert_true(fabs(v1 / v0 - 1.0) < 1e-12);
    khsph_destroy(s);
    /* no diffusion: the dye moves with its particle and keeps its value */
    s = dye_at_rest(0.0);
    OK(khsph_step(s, 20));
    OK(khsph_field_f64(s, KHSPH_FIELD_Y, &y));
    OK(khsph_field_f64(s, KHSPH_FIELD_DYE, &c));
    for (size_t i = 0; i < n; i++)
        assert_true(c[i] == (y[i] < 0.5 ? 1.0 : 0.0));
    khsph_destroy(s);
}

/* The dye's measures at set-up.  dye_thickness 0 is the heavy indicator, so
 * its amplitude and mixing thickness are the phase's (to round-off: the sums
 * run in another order).  A column's integral of the profile (1 - tanh((y -
 * eta)/w))/2 is eta(x) whatever w, so the dye's amplitude is the set-up's
 * zeta0 = 0.05 H itself, closer than the lattice's step (0.0497); for a flat
 * interface its mixing thickness is the integral of sech^2(y / w), 2 w.  And
 * the dye is passive: a run with it and one without move alike to the bit
 * (a diffusivity of 1e-3 m^2/s keeps the time step where it was). */
static void test_dye_measures(void **state)
{
    (void)state;
    for (int k = 0; k < 2; k++) {
        khsph_system *s = still_layers(64, 0.05);
        OK(khsph_set(s, KHSPH_P_DYE, 1));
        OK(khsph_set(s, KHSPH_P_DYE_THICKNESS, k ? 0.02 : 0.0));
        OK(khsph_setup_khi(s));
        const double a = diag(s, KHSPH_DIAG_AMPLITUDE), ad = diag(s, KHSPH_DIAG_DYE_AMPLITUDE);
        const double m = diag(s, KHSPH_DIAG_MIXING_THICKNESS);
        const double md = diag(s, KHSPH_DIAG_DYE_MIXING_THICKNESS);
        printf("# dye_thickness %g: amplitude %.6f (phase %.6f), mixing thickness %.5f (phase "
               "%.5f)\n", k ? 0.02 : 0.0, ad, a, md, m);
        if (k == 0) {
            assert_true(fabs(ad / a - 1.0) < 1e-12);
            assert_true(fabs(md / m - 1.0) < 1e-12);
        } else {
            assert_true(fabs(ad / 0.05 - 1.0) < 1e-3);
            assert_true(fabs(a / 0.05 - 1.0) > 5e-3); /* the step's lattice error */
        }
        khsph_destroy(s);
    }
    khsph_system *s = still_layers(64, 0.0);
    OK(khsph_set(s, KHSPH_P_DYE, 1));
    OK(khsph_set(s, KHSPH_P_DYE_THICKNESS, 0.02));
    OK(khsph_setup_khi(s));
    const double md = diag(s, KHSPH_DIAG_DYE_MIXING_THICKNESS);
    assert_true(fabs(md / 0.04 - 1.0) < 1e-3);
    assert_true(diag(s, KHSPH_DIAG_MIXING_THICKNESS) == 0.0);
    khsph_destroy(s);
    /* the dye is passive: with it (diffused) and without, the flow is the same to the bit */
    khsph_system *r[2];
    for (int k = 0; k < 2; k++) {
        r[k] = khi(32, 5.0, "split", 0.4);
        OK(khsph_set(r[k], KHSPH_P_DYE, k));
        OK(khsph_set(r[k], KHSPH_P_DYE_DIFFUSIVITY, k ? 1e-3 : 0.0));
        OK(khsph_setup_khi(r[k]));
        OK(khsph_step(r[k], 40));
    }
    size_t n;
    OK(khsph_particle_count(r[0], &n));
    for (int f = KHSPH_FIELD_X; f <= KHSPH_FIELD_MASS; f++) {
        const double *a, *b;
        OK(khsph_field_f64(r[0], (khsph_field)f, &a));
        OK(khsph_field_f64(r[1], (khsph_field)f, &b));
        assert_memory_equal(a, b, n * sizeof *a);
    }
    khsph_destroy(r[0]);
    khsph_destroy(r[1]);
}

/* Shear-free interfacial gravity wave (docs/theory.md): with U = 0 the displaced
 * interface is a standing wave, w^2 = k g (rho2 - rho1) / (rho1 coth(k h1) +
 * rho2 coth(k h2)); for density ratio 2, g = 2 m/s^2, k = 2 pi, h1 = h2 =
 * H/2 the period is T = 3.0757 s.  The first-mode amplitude is |zeta0 cos wt|,
 * so its first minimum falls at T/4; located by a parabola through the
 * smallest sample and its neighbours, it must give T within 5 % (measured
 * 1.6 % at nx = 40). */
static void wave_with(int reference)
{
    khsph_system *s = still_layers(40, 0.03); /* zeta0: the default */
    OK(khsph_set(s, KHSPH_P_THREADS, 2));
    OK(khsph_set(s, KHSPH_P_HYDROSTATIC_REFERENCE, reference));
    OK(khsph_setup_khi(s));
    const double k = 2 * 3.14159265358979323846, g = 2.0;
    const double w2 = k * g * 1000.0 / (1000.0 / tanh(k * 0.5) + 2000.0 / tanh(k * 0.5));
    const double T = 2 * 3.14159265358979323846 / sqrt(w2);
    enum { MAXS = 4000 };
    static double ts[MAXS], amp[MAXS];
    int n = 0;
    double t = 0.0;
    while (t < 0.6 * T && n < MAXS) {
        OK(khsph_time(s, &t));
        ts[n] = t;
        amp[n++] = diag(s, KHSPH_DIAG_AMPLITUDE);
        OK(khsph_step(s, 5));
    }
    int im = 1;
    for (int i = 1; i < n - 1; i++)
        if (amp[i] < amp[im])
            im = i;
    assert_true(im > 0 && im < n - 1);
    double a0 = amp[im - 1], a1 = amp[im], a2 = amp[im + 1], h = ts[im + 1] - ts[im];
    double tmin = ts[im] + 0.5 * h * (a0 - a2) / (a0 - 2 * a1 + a2);
    printf("# interfacial wave, hydrostatic_reference %d: T = %.4f s from the first minimum, "
           "theory %.4f s, ratio %.3f\n", reference, 4 * tmin, T, 4 * tmin / T);
    assert_true(fabs(4 * tmin / T - 1.0) < 0.05);
    assert_true(amp[im] < 0.2 * amp[0]); /* a standing wave: the amplitude passes near zero */
    khsph_destroy(s);
}

/* ... and with the light hydrostatic reference, where the restoring force is
 * the buoyancy g (1 - rho1/rho_i) of the heavy particles above the mean
 * level plus the pressure the reference leaves (the same bound). */
static void test_interfacial_wave(void **state)
{
    (void)state;
    wave_with(KHSPH_REFERENCE_NONE);
    wave_with(KHSPH_REFERENCE_LIGHT);
}

/* Laplace's law for a 2D drop (docs/theory.md): a resting drop of radius R and
 * surface tension sigma has an inner pressure sigma/R above the outer one.
 * A disc of phase 2 (R = 0.2 m, sigma = 1 N/m, equal densities, no gravity,
 * c = 2 m/s, alpha = 2 to damp the capillary ringing) is cut out of a 50 x 50
 * lattice and left to settle for 6 s; the mean pressure in r < R/2 minus the
 * mean in 1.5 R < r < 0.45 m must be sigma/R within 5 % (measured 0.979). */
static void test_laplace_drop(void **state)
{
    (void)state;
    enum { NX = 50, N = NX * NX };
    const double R = 0.2, sigma = 1.0;
    static double x[N], y[N], v0[N];
    static int32_t ph[N];
    for (int k = 0; k < N; k++) {
        x[k] = (k % NX + 0.5) / NX;
        y[k] = (k / NX + 0.5) / NX;
        ph[k] = hypot(x[k] - 0.5, y[k] - 0.5) < R ? 2 : 1;
    }
    khsph_system *s = NULL;
    CREATE_PAPER(&s);
    OK(khsph_set(s, KHSPH_P_NX, NX));
    OK(khsph_set(s, KHSPH_P_DENSITY_RATIO, 1.0));
    OK(khsph_set(s, KHSPH_P_SIGMA, sigma));
    OK(khsph_set(s, KHSPH_P_SOUND_SPEED, 2.0));
    OK(khsph_set(s, KHSPH_P_ALPHA, 2.0));
    OK(khsph_set(s, KHSPH_P_BACKGROUND_PRESSURE, 0.01));
    OK(khsph_set(s, KHSPH_P_THREADS, 2));
    OK(khsph_set_particles(s, N, x, y, v0, v0, ph, NULL));
    OK(khsph_advance_to(s, 6.0));
    const double *X, *Y, *P;
    OK(khsph_field_f64(s, KHSPH_FIELD_X, &X));
    OK(khsph_field_f64(s, KHSPH_FIELD_Y, &Y));
    OK(khsph_field_f64(s, KHSPH_FIELD_PRESSURE, &P));
    double pin = 0, pout = 0;
    int nin = 0, nout = 0;
    for (int k = 0; k < N; k++) {
        double r = hypot(X[k] - 0.5, Y[k] - 0.5);
        if (r < 0.5 * R)
            pin += P[k], nin++;
        else if (r > 1.5 * R && r < 0.45)
            pout += P[k], nout++;
    }
    double dp = pin / nin - pout / nout;
    printf("# Laplace drop: dp = %.4f Pa, sigma/R = %.4f Pa, ratio %.3f\n", dp, sigma / R,
           dp / (sigma / R));
    assert_true(fabs(dp / (sigma / R) - 1.0) < 0.05);
    khsph_destroy(s);
}

/* A checkpoint written mid-run and restored into a new system continues bit
 * for bit as the uninterrupted run: every field, the time and the step count
 * after 30 more steps (all terms on: gravity, surface tension, artificial
 * and physical viscosity, XSPH, the dye, particle shifting, the positive
 * background pressure rule, the light hydrostatic reference; the restarted
 * run on another thread count). */
static void test_restart_bitwise(void **state)
{
    (void)state;
    if (!khsph_has_feature("hdf5"))
        skip();
    char dir[] = "/tmp/khsph_ckpt_XXXXXX", path[128], err[512];
    assert_non_null(mkdtemp(dir));
    snprintf(path, sizeof path, "%s/c.h5", dir);
    khsph_system *a = khi(24, 5.0, "split", 0.4), *b = NULL;
    OK(khsph_set(a, KHSPH_P_THREADS, 2));
    OK(khsph_set(a, KHSPH_P_BACKGROUND_PRESSURE_RULE, KHSPH_PRESSURE_POSITIVE));
    OK(khsph_set(a, KHSPH_P_HYDROSTATIC_REFERENCE, KHSPH_REFERENCE_LIGHT));
    OK(khsph_set(a, KHSPH_P_KINEMATIC_VISCOSITY, 1e-4));
    OK(khsph_set(a, KHSPH_P_DYE, 1));
    OK(khsph_set(a, KHSPH_P_DYE_THICKNESS, 0.02));
    OK(khsph_set(a, KHSPH_P_DYE_DIFFUSIVITY, 1e-4));
    OK(khsph_set(a, KHSPH_P_SHIFTING, 2.0));
    OK(khsph_set(a, KHSPH_P_BULK_PRESSURE, 30.0));
    OK(khsph_setup_khi(a));
    OK(khsph_step(a, 40));
    assert_int_equal(khsph_checkpoint_write(a, path), KHSPH_OK);
    OK(khsph_step(a, 30));
    CREATE_PAPER(&b);
    assert_int_equal(khsph_restart(b, path), KHSPH_OK);
    OK(khsph_set(b, KHSPH_P_THREADS, 1));
    int64_t sb;
    OK(khsph_step_count(b, &sb));
    assert_int_equal(sb, 40);
    OK(khsph_step(b, 30));
    size_t n;
    OK(khsph_particle_count(a, &n));
    for (int f = 0; f < KHSPH_FIELD_COUNT_; f++) {
        double *fa = malloc(n * sizeof *fa), *fb = malloc(n * sizeof *fb);
        OK(khsph_copy_field(a, (khsph_field)f, fa, n));
        OK(khsph_copy_field(b, (khsph_field)f, fb, n));
        assert_memory_equal(fa, fb, n * sizeof *fa);
        free(fa);
        free(fb);
    }
    double ta, tb;
    OK(khsph_time(a, &ta));
    OK(khsph_time(b, &tb));
    assert_true(ta == tb);
    /* the amplitude history and every parameter's source come back too */
    size_t ha, hb;
    OK(khsph_history_count(a, &ha));
    OK(khsph_history_count(b, &hb));
    assert_int_equal(ha, hb);
    assert_true(ha == 1 + 70 / 5);
    for (int c = 0; c < KHSPH_HIST_COUNT_; c++) {
        double *fa = malloc(ha * sizeof *fa), *fb = malloc(ha * sizeof *fb);
        OK(khsph_history(a, c, 0, ha, fa));
        OK(khsph_history(b, c, 0, hb, fb));
        assert_memory_equal(fa, fb, ha * sizeof *fa);
        free(fa);
        free(fb);
    }
    for (int p = 0; p < KHSPH_P_COUNT_; p++) {
        khsph_source sa, sb2;
        OK(khsph_param_source(a, (khsph_param)p, &sa));
        OK(khsph_param_source(b, (khsph_param)p, &sb2));
        if (p != KHSPH_P_THREADS)
            assert_int_equal(sa, sb2);
    }
    /* a checkpoint is not restored over particles, and a snapshot is no checkpoint */
    assert_int_equal(khsph_restart(b, path), KHSPH_ERR_STAGE);
    khsph_snapshot *snap;
    OK(khsph_snapshot_from_system(a, &snap));
    snprintf(path, sizeof path, "%s/s.h5", dir);
    assert_int_equal(khsph_snapshot_write(snap, path, err, sizeof err), KHSPH_OK);
    khsph_snapshot_free(snap);
    khsph_system *c;
    CREATE_PAPER(&c);
    assert_int_equal(khsph_restart(c, path), KHSPH_ERR_FORMAT);
    assert_non_null(strstr(khsph_errmsg(c), "not a checkpoint"));
    khsph_destroy(c);
    khsph_destroy(a);
    khsph_destroy(b);
    char cmd[200];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

/* A shear layer of finite thickness (shear_thickness): the set-up's velocity
 * is U tanh((y - eta)/delta) across the displaced interface eta, exactly (the
 * paper's displacement start adds no velocity), and the system's linear
 * theory is the layer's (khsph_theory_omega_layer with walls at H/2), below
 * the vortex sheet's; a layer too thick for the walls is refused. */
static void test_shear_layer_setup(void **state)
{
    (void)state;
    khsph_system *s = khi(40, 5, "gravity", 0.3);
    OK(khsph_set(s, KHSPH_P_SHEAR_THICKNESS, 0.05));
    OK(khsph_setup_khi(s));
    const double *x, *y, *vx;
    const int32_t *ph;
    size_t n;
    OK(khsph_particle_count(s, &n));
    OK(khsph_field_f64(s, KHSPH_FIELD_X, &x));
    OK(khsph_field_f64(s, KHSPH_FIELD_Y, &y));
    OK(khsph_field_f64(s, KHSPH_FIELD_VX, &vx));
    OK(khsph_field_i32(s, KHSPH_FIELD_PHASE, &ph));
    double U, H, L, zeta0, worst = 0.0;
    OK(khsph_get(s, KHSPH_P_VELOCITY, &U));
    OK(khsph_get(s, KHSPH_P_HEIGHT, &H));
    OK(khsph_get(s, KHSPH_P_LENGTH, &L));
    OK(khsph_get(s, KHSPH_P_ZETA0, &zeta0));
    const double k = 2.0 * 3.141592653589793 / L, delta = 0.05 * H;
    int above = 0, below = 0;
    for (size_t i = 0; i < n; i++) {
        const double eta = 0.5 * H + zeta0 * H * sin(k * x[i]);
        worst = fmax(worst, fabs(vx[i] - U * tanh((y[i] - eta) / delta)));
        above += ph[i] == 1 && vx[i] > 0.0;
        below += ph[i] == 2 && vx[i] < 0.0;
    }
    assert_true(worst < 1e-12);
    assert_int_equal(above + below, (int)n); /* the light fluid moves at +, the heavy at - */
    double g, sigma, rho1, gw, gi, re, im, sheet;
    OK(khsph_get(s, KHSPH_P_GRAVITY, &g));
    OK(khsph_get(s, KHSPH_P_SIGMA, &sigma));
    OK(khsph_get(s, KHSPH_P_RHO1, &rho1));
    OK(khsph_linear_growth(s, &gi, &gw));
    OK(khsph_theory_omega_layer(rho1, 5 * rho1, U, -U, g, sigma, k, 0.5 * H, 0.5 * H, delta, &re,
                                &im));
    assert_true(gw == im * H / (2.0 * U));
    OK(khsph_theory_growth_rate(5, 0.3, 1, &sheet));
    print_message("shear layer delta = 0.05 H: G_e = %.4f (walls), %.4f (unbounded); vortex "
                  "sheet %.4f\n", gw, gi, sheet);
    assert_true(gw > 0.0 && gw < 0.8 * sheet);
    khsph_destroy(s);
    s = khi(40, 5, "gravity", 0.3);
    assert_int_equal(khsph_set(s, KHSPH_P_SHEAR_THICKNESS, 0.2), KHSPH_ERR_RANGE);
    khsph_destroy(s);
}

/* The flow start of a shear layer (shear_thickness = 0.05 H, k delta = 0.31):
 * the layer's growing mode and its decaying conjugate with a flat interface,
 * started at the speed zeta0 G0 (G0 = 2.962 of the same shear without
 * gravity), so linear theory gives zeta0 (G0/G) sinh(G t*) with G the layer's
 * rate, 1.011 (the vortex sheet's: 2.480).  At nx = 40 (delta = 2 dx) the
 * amplitude is 0 at t = 0 and within 5 % of that curve at every sample to
 * t* = 0.75 (measured: within 2.2 %).  (Over this less than one e-fold a
 * sinh fit cannot tell the rate from the amplitude: the fitted G is 13 %
 * high although the curve is followed within 2 %.) */
static void test_shear_layer_flow_seed(void **state)
{
    (void)state;
    khsph_system *s = khi(40, 2.0, "gravity", 0.3);
    OK(khsph_set(s, KHSPH_P_THREADS, 2));
    OK(khsph_set(s, KHSPH_P_SEED, KHSPH_SEED_FLOW));
    OK(khsph_set(s, KHSPH_P_ZETA0, 0.01));
    OK(khsph_set(s, KHSPH_P_SHEAR_THICKNESS, 0.05));
    OK(khsph_setup_khi(s));
    enum { MAXS = 2000 };
    static double ts[MAXS], amp[MAXS];
    const size_t k = sample_amplitude(s, 0.75, 2, ts, amp, MAXS);
    double ge;
    OK(khsph_linear_growth(s, NULL, &ge));
    assert_true(fabs(ge - 1.011) < 1e-3);
    assert_true(amp[0] < 1e-12);
    double worst = 0.0, at = 0.0;
    size_t used = 0;
    for (size_t q = 0; q < k; q++) {
        if (ts[q] < 0.05)
            continue;
        const double lin = 0.01 * (2.962 / ge) * sinh(ge * ts[q]), e = fabs(amp[q] / lin - 1.0);
        if (e > worst)
            worst = e, at = ts[q];
        used++;
    }
    print_message("shear layer, flow seed, nx=40 r=2 Ri=0.3 delta=0.05H: %zu samples to t* %.3f "
                  "within %.2f %% of zeta0 (G0/G) sinh(G t*) (worst at t* %.3f)\n", used,
                  ts[k - 1], 100 * worst, at);
    assert_true(used > 100 && ts[k - 1] >= 0.74);
    assert_true(worst < 0.05);
    khsph_destroy(s);
}

/* The shear_layer preset: a tanh layer 0.05 H thick at 40 x 40 (2 dx), started
 * with its own mode, grows at the layer's Taylor-Goldstein rate (walls at
 * H/2) over the preset's window, 0.2 zeta0 .. 0.02 H = 3.9 e-folds of
 * amplitude: the library's sinh fit within 3 % of theory for density ratios 2
 * and 10 (measured +1.6 % and +0.9 %; at 80 x 80 -0.3 %, docs/validation.md). */
static void test_shear_layer_preset(void **state)
{
    (void)state;
    const double ratio[2] = {2.0, 10.0}, ri[2] = {0.3, 0.4};
    for (int c = 0; c < 2; c++) {
        khsph_system *s = khi(40, ratio[c], "gravity", ri[c]);
        OK(khsph_set_text(s, "scheme", "shear_layer"));
        OK(khsph_set(s, KHSPH_P_THREADS, 2));
        OK(khsph_set(s, KHSPH_P_STOP_AMPLITUDE, 0.025)); /* past the window's top, 0.02 */
        OK(khsph_setup_khi(s));
        double t_end, g[KHSPH_GROWTH_COUNT_];
        OK(khsph_time_of_tstar(s, 4.0, &t_end));
        const int rc = khsph_advance_to(s, t_end); /* stopped past the top, or at t* = 4 */
        assert_true(rc == KHSPH_OK || rc == KHSPH_STOPPED);
        OK(khsph_growth(s, KHSPH_FIT_BY_SEED, g, KHSPH_GROWTH_COUNT_));
        const double err = g[KHSPH_GROWTH_RATE] / g[KHSPH_GROWTH_THEORY] - 1.0;
        const double efolds = log(g[KHSPH_GROWTH_AMP_TO] / g[KHSPH_GROWTH_AMP_FROM]);
        print_message("shear_layer preset, nx=40 ratio %g Ri %g: G %.4f, layer theory %.4f "
                      "(%+.2f %%) over %.2f e-folds, t* %.3f..%.3f\n", ratio[c], ri[c],
                      g[KHSPH_GROWTH_RATE], g[KHSPH_GROWTH_THEORY], 100 * err, efolds,
                      g[KHSPH_GROWTH_TSTAR_FROM], g[KHSPH_GROWTH_TSTAR_TO]);
        assert_true(((unsigned)g[KHSPH_GROWTH_FLAGS] & KHSPH_GROWTH_TOP_REACHED) != 0);
        assert_true(efolds > 3.0);
        assert_true(fabs(err) < 0.03);
        khsph_destroy(s);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup(test_conservation, trap_fpe),
        cmocka_unit_test_setup(test_rest, trap_fpe),
        cmocka_unit_test_setup(test_hydrostatic_compression, trap_fpe),
        cmocka_unit_test_setup(test_pressure_rule, trap_fpe),
        cmocka_unit_test_setup(test_hydrostatic_reference, trap_fpe),
        cmocka_unit_test_setup(test_khi_growth, trap_fpe),
        cmocka_unit_test_setup(test_eigenmode_seed, trap_fpe),
        cmocka_unit_test_setup(test_flow_seed, trap_fpe),
        cmocka_unit_test_setup(test_threads, trap_fpe),
        cmocka_unit_test(test_failure_keeps_state),
        cmocka_unit_test_setup(test_wall_barrier, trap_fpe),
        cmocka_unit_test_setup(test_viscous_decay, trap_fpe),
        cmocka_unit_test_setup(test_dye_diffusion, trap_fpe),
        cmocka_unit_test_setup(test_dye_measures, trap_fpe),
        cmocka_unit_test(test_restart_bitwise),
        cmocka_unit_test_setup(test_laplace_drop, trap_fpe),
        cmocka_unit_test_setup(test_interfacial_wave, trap_fpe),
        cmocka_unit_test_setup(test_shear_layer_setup, trap_fpe),
        cmocka_unit_test_setup(test_shear_layer_flow_seed, trap_fpe),
        cmocka_unit_test_setup(test_shear_layer_preset, trap_fpe),
    };
    /* KHSPH_TEST_FILTER=test_name (a glob) runs only the tests it matches */
    if (getenv("KHSPH_TEST_FILTER"))
        cmocka_set_test_filter(getenv("KHSPH_TEST_FILTER"));
    return cmocka_run_group_tests(tests, NULL, NULL);
}
