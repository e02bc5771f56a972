/* scene.c -- case set-up: the paper's KHI lattice, and particles supplied by
 * the caller.  Both end in the same preparation: kernel, cell grid, sound
 * speed, background pressure, and a first evaluation of density, pressure
 * and accelerations so the state at t = 0 is complete. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

/* Constants fixed at set-up, the cell grid and the arrays for n particles.
 * vref is the reference speed for the sound speed (see README). */
/* The least c^2 that keeps gravity's compression of the rest state within
 * hydrostatic_compression: g H / hydrostatic_compression where that is > 0,
 * gravity acts and sound_speed is not given explicitly, else 0 (no floor). */
static double hydrostatic_c2_floor(const khsph_system *s)
{
    const double *P = s->param, hc = P[KHSPH_P_HYDROSTATIC_COMPRESSION];
    return hc > 0.0 && s->g > 0.0 && !(P[KHSPH_P_SOUND_SPEED] > 0.0) ? s->g * s->H / hc : 0.0;
}

int khsph__prepare(khsph_system *s, size_t n, double vref)
{
    const double *P = s->param;
    /* the neighbour list packs j with a 4-bit image code into an int32 */
    if (n > ((size_t)1 << 27) - 1)
        return khsph__fail(s, KHSPH_ERR_RANGE, "%zu particles: at most %d are supported", n,
                           (1 << 27) - 1);
    s->L = P[KHSPH_P_LENGTH];
    s->H = P[KHSPH_P_HEIGHT];
    s->dx = s->L / P[KHSPH_P_NX];
    s->rho1 = P[KHSPH_P_RHO1];
    s->rho2 = s->rho1 * P[KHSPH_P_DENSITY_RATIO];
    s->g = P[KHSPH_P_GRAVITY];
    s->sigma = P[KHSPH_P_SIGMA];
    int rc = khsph__kernel_init(&s->kern, (int)P[KHSPH_P_KERNEL], P[KHSPH_P_H_OVER_DX] * s->dx);
    if (rc)
        return khsph__fail(s, rc, "invalid kernel settings");
    if (vref <= 0.0 && s->g > 0.0)
        vref = sqrt(s->g * s->H);
    if (vref <= 0.0 && s->sigma > 0.0)
        vref = sqrt(s->sigma / (fmin(s->rho1, s->rho2) * s->H));
    if (P[KHSPH_P_SOUND_SPEED] > 0.0)
        s->c = P[KHSPH_P_SOUND_SPEED];
    else if (vref > 0.0)
        s->c = P[KHSPH_P_SOUND_SPEED_FACTOR] * vref;
    else
        return khsph__fail(s, KHSPH_ERR_RANGE,
                           "sound speed undefined: no flow speed, gravity or surface tension to "
                           "scale it; set sound_speed");
    /* Gravity compresses a stably layered rest state (heavier below) by at most
     * g H / c^2: the column's weight over the bottom fluid's rho c^2.  Where that
     * would use up the density bound, hydrostatic_compression stiffens the fluid
     * instead; an explicit sound_speed is kept as given. */
    const double floor = hydrostatic_c2_floor(s);
    if (floor > 0.0)
        s->c = fmax(s->c, sqrt(floor));
    khsph__set_phase_sound(s);
    khsph__images_init(&s->img, s->L, s->H);
    s->vref = vref;
    s->p0_lift = 0.0; /* set by finish() once the initial state is known */
    khsph__set_p0(s);
    rc = khsph__cells_init(&s->cells, s->L, s->H, s->kern.support, n);
    if (rc)
        return khsph__fail(s, rc,
                           "kernel support %.4g m (h_over_dx = %g, dx = %.4g m) is too large for "
                           "the box %g x %g m: the cell grid needs at least 3 columns and 2 rows",
                           s->kern.support, P[KHSPH_P_H_OVER_DX], s->dx, s->L, s->H);
    rc = khsph__alloc_particles(s, n);
    if (rc)
        khsph__cells_free(&s->cells);
    return rc;
}

void khsph__set_phase_sound(khsph_system *s)
{
    const double c2 = s->c * s->c, rmin = fmin(s->rho1, s->rho2);
    const double floor = hydrostatic_c2_floor(s);
    for (int32_t k = 1; k <= 2; k++)
        s->c2_phase[k == 2] =
            (int)s->param[KHSPH_P_SOUND_SPEED_RULE] == KHSPH_SOUND_EQUAL_STIFFNESS
                ? fmax(c2 * rmin / khsph__rest_density(s, k), floor)
                : c2;
}

void khsph__set_p0(khsph_system *s)
{
    s->p0 = s->param[KHSPH_P_BACKGROUND_PRESSURE] * fmax(s->rho1, s->rho2) * s->c * s->c +
            s->p0_lift;
    /* the bulk's force pressure (khsph.h) from the KHI rest state: p0 at H/2, the
     * light fluid (rho1) above and the heavy (rho2) below, less the reference */
    const double rl = khsph__reference_density(s), rs = rl * s->g;
    s->bulk_b = s->param[KHSPH_P_BULK_BAND] * s->H;
    s->bulk_pi = s->p0 - 0.5 * rs * s->H;
    s->bulk_above = rs - s->rho1 * s->g;
    s->bulk_below = rs - s->rho2 * s->g;
}

/* The linear perturbation's velocity and pressure, added to the KHI lattice.
 * Interface zeta = Re[Z e^{ikx}], Z(t) a sum of the linear modes e^{-i w t}
 * (w = wc +- i lam growing and decaying, or wc +- lam neutral: the roots of
 * the dispersion relation, theory.c); potentials
 * phi1 = Re[A1 cosh(k(H - y))/sinh(k h1) e^{ikx}] above and
 * phi2 = Re[A2 cosh(k y)/sinh(k h2) e^{ikx}] below, h1 = h2 = H/2.  The
 * kinematic conditions phi_y = zeta_t + U zeta_x give A1 = -(Z' + i k U1 Z)/k,
 * A2 = (Z' + i k U2 Z)/k, and linearised Bernoulli the pressure
 * p' = -rho (phi_t + U phi_x) = rho Re[M A f e^{ikx}], with M per layer as
 * below; p' goes into the target density (rho' = p'/c^2), so the weakly
 * compressible start is the mode and not an acoustic transient.
 *
 * seed = eigenmode: the growing mode alone (the neutral wave wc + lam on the
 * stable side), Z' = -i w Z, so A1 = i (w - k U1) Z / k,
 * A2 = -i (w - k U2) Z / k and M = i (w - k U).  Z is the interface that the
 * lattice actually holds: the first Fourier mode of the heavy volume,
 * (2/L) sum_heavy dx^2 e^{-ikx} (-i zeta0 for an exact sine; the staircase of
 * switched particles holds less, 0.81 zeta0 for zeta0 = 0.01 H at
 * nx = 150).  Seeding the velocity of zeta0 instead would make the interface
 * catch up, faster than the mode, at first.
 *
 * seed = flow: a flat interface, Z(0) = 0, and the two modes in equal and
 * opposite parts, started at the speed zeta0 lam0, lam0 the rate of the same
 * shear without gravity and surface tension (the Richardson number's
 * reference): zeta = zeta0 (lam0/lam) sinh(lam t) sin(k x - wc t) (growing
 * side) or zeta0 (lam0/lam) sin(lam t) sin(k x - wc t) (stable side), which
 * tends to zeta0 lam0 t sin(k x - wc t) at the border.  (A start at the speed
 * zeta0 lam would vanish there: the amplitude would not leave the noise before
 * the sheet breaks.)  Then Z' = -i lam0 zeta0, Z'' = -2 wc lam0 zeta0,
 * A1 = i lam0 zeta0 / k = -A2 and M = 2 i (wc - k U); wc does not depend on
 * gravity or surface tension.  The particles deform the interface themselves,
 * so it has no staircase of switched phases. */
static int seed_mode(khsph_system *s, double dx, double U, double zeta, int flat)
{
    const double H = s->H, k = 2.0 * KHSPH__PI / s->L, h = 0.5 * H;
    const int layer = s->param[KHSPH_P_SHEAR_THICKNESS] > 0.0;
    double a1r, a1i, a2r, a2i, m1r, m1i, m2r, m2i;
    if (flat) {
        /* wc and lam0: the roots without gravity and surface tension (wc is
         * the same with them) */
        double wc, lam0;
        int growing;
        int rc = khsph__theory_roots(s->rho1, s->rho2, U, -U, 0.0, 0.0, k, h, h, &wc, &lam0,
                                     &growing);
        if (rc)
            return khsph__fail(s, rc, "no linear mode for these parameters");
        (void)growing; /* the same start on both sides */
        if (layer && (rc = khsph__seed_layer(s, U, 0.0, 0.0, zeta, lam0, 1)) <= 0)
            return rc; /* the layer's modes (1: it has no growing one: the sheet's) */
        a1r = 0.0, a1i = lam0 * zeta / k;
        a2r = 0.0, a2i = -lam0 * zeta / k;
        m1r = 0.0, m1i = 2.0 * (wc - k * U);
        m2r = 0.0, m2i = 2.0 * (wc + k * U);
    } else {
        double wr, wi;
        int rc = khsph_theory_omega(s->rho1, s->rho2, U, -U, s->g, s->sigma, k, h, h, &wr, &wi);
        if (rc)
            return khsph__fail(s, rc, "no linear mode for these parameters");
        double zr, zi;
        khsph__heavy_mode(s->n, s->a.x, s->a.phase, NULL, 1.0, k, &zr, &zi);
        zr *= 2.0 * dx * dx / s->L;
        zi *= 2.0 * dx * dx / s->L;
        if (layer && (rc = khsph__seed_layer(s, U, zr, zi, zeta, 0.0, 0)) <= 0)
            return rc;
        /* A1 = i (w - k U1) Z / k, A2 = -i (w - k U2) Z / k, as (real, imaginary) */
        const double p1r = -wi / k, p1i = (wr - k * U) / k;  /* i (w - k U1) / k */
        const double p2r = wi / k, p2i = -(wr + k * U) / k;  /* -i (w - k U2) / k */
        a1r = p1r * zr - p1i * zi, a1i = p1r * zi + p1i * zr;
        a2r = p2r * zr - p2i * zi, a2i = p2r * zi + p2i * zr;
        m1r = -wi, m1i = wr - k * U; /* i (w - k U1) */
        m2r = -wi, m2i = wr + k * U; /* i (w - k U2) */
    }
    khsph__parts *A = &s->a;
    const double sh = sinh(k * h);
    for (size_t q = 0; q < s->n; q++) {
        const double x = A->x[q], y = A->y[q], c = cos(k * x), sn = sin(k * x);
        const int up = A->phase[q] == 1;
        const double ar = up ? a1r : a2r, ai = up ? a1i : a2i;
        const double f = up ? cosh(k * (H - y)) / sh : cosh(k * y) / sh;
        const double fp = up ? -k * sinh(k * (H - y)) / sh : k * sinh(k * y) / sh;
        const double er = ar * c - ai * sn, ei = ar * sn + ai * c; /* A e^{ikx} */
        A->vx[q] += -k * f * ei; /* Re[i k A f e^{ikx}] */
        A->vy[q] += fp * er;     /* Re[A f' e^{ikx}] */
        const double br = up ? m1r : m2r, bi = up ? m1i : m2i;
        const double rho = up ? s->rho1 : s->rho2;
        A->rho[q] += rho * f * (br * er - bi * ei) / khsph__c2(s, A->phase[q]);
    }
    return KHSPH_OK;
}

/* background_pressure_rule = positive (dynamic): lift the least initial force
 * pressure, min_i c^2 (rho_i - rho0_i) - p_ref(y_i) over the target
 * densities, to rho_light (rho_heavy) v_ref^2 (khsph.h, khsph_pressure_rule). */
static void lift_pressure(khsph_system *s)
{
    s->p0_lift = 0.0;
    const int rule = (int)s->param[KHSPH_P_BACKGROUND_PRESSURE_RULE];
    if (rule != KHSPH_PRESSURE_SCALED) {
        const khsph__parts *A = &s->a;
        const double rs = khsph__reference_density(s) * s->g, H = s->H;
        double low = HUGE_VAL;
        for (size_t i = 0; i < s->n; i++)
            low = fmin(low, khsph__c2(s, A->phase[i]) *
                                    (A->rho[i] - khsph__rest_density(s, A->phase[i])) -
                                rs * (H - A->y[i]));
        const double rho = rule == KHSPH_PRESSURE_DYNAMIC ? fmax(s->rho1, s->rho2)
                                                          : fmin(s->rho1, s->rho2);
        s->p0_lift = rho * s->vref * s->vref - low;
    }
    khsph__set_p0(s);
}

static int finish(khsph_system *s, int set_mass)
{
    lift_pressure(s);
    s->have_particles = 1;
    s->t = 0.0;
    s->steps = 0;
    s->dt_first = 0.0;
    s->reflections = 0.0;
    s->generation++;
    int rc = khsph__evaluate(s, set_mass);
    if (rc == KHSPH_OK)
        rc = khsph__history_start(s);
    if (rc != KHSPH_OK)
        khsph__free_state(s); /* back to no particles; the message says why */
    return rc;
}

/* Can particles be made now?  Not twice, and not with a caller's Reynolds
 * number that has no layer thickness to scale nu by (checked here, once
 * every parameter is set, so that the order of the settings does not
 * matter; a preset's gives nu = 0 on a sheet). */
static int fresh(khsph_system *s)
{
    if (s->have_particles)
        return khsph__fail(s, KHSPH_ERR_STAGE,
                           "the system already has particles; create a new system for a new case");
    const double re = s->param[KHSPH_P_LAYER_REYNOLDS];
    if (re > 0.0 && s->user_set[KHSPH_P_LAYER_REYNOLDS] &&
        !(s->param[KHSPH_P_SHEAR_THICKNESS] > 0.0))
        return khsph__fail(s, KHSPH_ERR_PARAM,
                           "layer_reynolds = %g needs a shear layer (shear_thickness > 0): a "
                           "vortex sheet has no thickness to scale the viscosity by; set "
                           "kinematic_viscosity instead", re);
    const double pe = s->param[KHSPH_P_LAYER_PECLET];
    if (pe > 0.0 && !(s->param[KHSPH_P_SHEAR_THICKNESS] > 0.0))
        return khsph__fail(s, KHSPH_ERR_PARAM,
                           "layer_peclet = %g needs a shear layer (shear_thickness > 0): a "
                           "vortex sheet has no thickness to scale the diffusivity by; set "
                           "dye_diffusivity instead", pe);
    if (s->param[KHSPH_P_DYE] == 0.0) {
        const char *what = s->param[KHSPH_P_DYE_DIFFUSIVITY] > 0.0 ? "dye_diffusivity"
                           : s->param[KHSPH_P_DYE_THICKNESS] > 0.0 ? "dye_thickness"
                                                                   : NULL;
        if (what)
            return khsph__fail(s, KHSPH_ERR_PARAM,
                               "%s is set but dye = 0: there is no dye; set dye = 1", what);
    }
    return KHSPH_OK;
}

KHSPH_API int khsph_setup_khi(khsph_system *s)
{
    if (!s)
        return KHSPH_ERR_NULL_ARG;
    khsph__clear(s);
    int rc = fresh(s);
    if (rc)
        return rc;
    const double *P = s->param;
    const int nx = (int)P[KHSPH_P_NX];
    const double L = P[KHSPH_P_LENGTH], H = P[KHSPH_P_HEIGHT], dx = L / nx;
    const double ny_real = H / dx;
    const int ny = (int)lround(ny_real);
    if (fabs(ny - ny_real) > 1e-9 * ny_real || ny < 4)
        return khsph__fail(s, KHSPH_ERR_RANGE,
                           "height / (length / nx) = %.9g must be an integer >= 4 for the KHI "
                           "lattice (length %g, height %g, nx %d)",
                           ny_real, L, H, nx);
    const int seed = (int)P[KHSPH_P_SEED];
    const double zeta_seed = P[KHSPH_P_ZETA0] * H, k = 2.0 * KHSPH__PI / L;
    /* seed = flow starts from a flat interface; zeta0 scales the velocity */
    const double zeta = seed == KHSPH_SEED_FLOW ? 0.0 : zeta_seed;
    /* Switching phases on the lattice must leave a perturbation: some column
     * needs a different number of heavy particles than another. */
    if (zeta > 0.0) {
        int lo = ny, hi = 0;
        for (int i = 0; i < nx; i++) {
            double eta = 0.5 * H + zeta * sin(k * (i + 0.5) * dx);
            int heavy = 0;
            for (int j = 0; j < ny; j++)
                heavy += (j + 0.5) * dx < eta;
            lo = heavy < lo ? heavy : lo;
            hi = heavy > hi ? heavy : hi;
        }
        if (lo == hi) {
            return khsph__fail(s, KHSPH_ERR_RANGE,
                               "zeta0 = %g gives a flat interface on this lattice: the amplitude "
                               "%.4g m does not reach across a particle row (dx = %.4g m); "
                               "increase nx or zeta0", P[KHSPH_P_ZETA0], zeta, dx);
        }
    }
    const double U = P[KHSPH_P_VELOCITY];
    rc = khsph__prepare(s, (size_t)nx * (size_t)ny, fabs(U));
    if (rc)
        return rc;
    const double g = s->g, delta = P[KHSPH_P_SHEAR_THICKNESS] * H;
    const int dye = P[KHSPH_P_DYE] > 0.0;
    const double wdye = P[KHSPH_P_DYE_THICKNESS] * H;
    khsph__parts *A = &s->a;
    for (int j = 0; j < ny; j++)
        for (int i = 0; i < nx; i++) {
            size_t q = (size_t)j * nx + i;
            double x = (i + 0.5) * dx, y = (j + 0.5) * dx;
            double eta = 0.5 * H + zeta * sin(k * x);
            int heavy = y < eta;
            /* hydrostatic pressure relative to p0, p0 at y = H/2 in the light fluid */
            double dp = heavy ? g * (s->rho1 * (0.5 * H - eta) + s->rho2 * (eta - y))
                              : g * s->rho1 * (0.5 * H - y);
            A->x[q] = x;
            A->y[q] = y;
            /* the layer follows the interface; under the eigenmode seed it is
             * the base flow, centred at H/2, and the mode adds the rest */
            const double centre = seed == KHSPH_SEED_EIGENMODE ? 0.5 * H : eta;
            A->vx[q] = delta > 0.0 ? U * tanh((y - centre) / delta) : (heavy ? -U : U);
            A->vy[q] = 0.0;
            A->phase[q] = heavy ? 2 : 1;
            A->id[q] = (int32_t)q;
            A->rho[q] = (heavy ? s->rho2 : s->rho1) + dp / khsph__c2(s, A->phase[q]);
            if (dye)
                A->dye[q] = wdye > 0.0 ? 0.5 * (1.0 - tanh((y - eta) / wdye))
                                       : khsph__colour(A->phase[q]);
        }
    if (seed != KHSPH_SEED_DISPLACEMENT && zeta_seed > 0.0 && U != 0.0) {
        rc = seed_mode(s, dx, U, zeta_seed, seed == KHSPH_SEED_FLOW);
        if (rc) {
            khsph__free_state(s);
            return rc;
        }
    }
    return finish(s, 1);
}

KHSPH_API int khsph_set_particles(khsph_system *s, size_t n, const double *x, const double *y,
                                  const double *vx, const double *vy, const int32_t *phase,
                                  const double *mass)
{
    if (!s || !x || !y || !vx || !vy || !phase)
        return KHSPH_ERR_NULL_ARG;
    khsph__clear(s);
    int rc = fresh(s);
    if (rc)
        return rc;
    /* the neighbour list packs j with a 4-bit image code into an int32 */
    if (n == 0 || n > ((size_t)1 << 27) - 1)
        return khsph__fail(s, KHSPH_ERR_RANGE, "particle count %zu must be in [1, %d]", n,
                           (1 << 27) - 1);
    if (s->param[KHSPH_P_DYE_THICKNESS] > 0.0)
        return khsph__fail(s, KHSPH_ERR_PARAM,
                           "dye_thickness = %g needs the KHI set-up's interface; with "
                           "khsph_set_particles the dye starts as the heavy indicator "
                           "(dye_thickness 0)", s->param[KHSPH_P_DYE_THICKNESS]);
    if (s->param[KHSPH_P_BULK_PRESSURE] > 0.0)
        return khsph__fail(s, KHSPH_ERR_PARAM,
                           "bulk_pressure = %g needs the KHI set-up's rest state (the heavy "
                           "fluid below H/2); with khsph_set_particles set it to 0",
                           s->param[KHSPH_P_BULK_PRESSURE]);
    const double L = s->param[KHSPH_P_LENGTH], H = s->param[KHSPH_P_HEIGHT];
    double vmax = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (!isfinite(x[i]) || !isfinite(y[i]) || !isfinite(vx[i]) || !isfinite(vy[i]))
            return khsph__fail(s, KHSPH_ERR_RANGE, "particle %zu has a non-finite position or "
                                                   "velocity", i);
        if (!(x[i] >= 0.0 && x[i] < L && y[i] > 0.0 && y[i] < H))
            return khsph__fail(s, KHSPH_ERR_RANGE,
                               "particle %zu at (%g, %g) is outside the box [0, %g) x (0, %g)", i,
                               x[i], y[i], L, H);
        if (phase[i] != 1 && phase[i] != 2)
            return khsph__fail(s, KHSPH_ERR_RANGE, "particle %zu has phase %d; allowed: 1 or 2",
                               i, (int)phase[i]);
        if (mass && !(mass[i] > 0.0 && isfinite(mass[i])))
            return khsph__fail(s, KHSPH_ERR_RANGE, "particle %zu has mass %g; must be > 0", i,
                               mass[i]);
        vmax = fmax(vmax, sqrt(vx[i] * vx[i] + vy[i] * vy[i]));
    }
    rc = khsph__prepare(s, n, vmax);
    if (rc)
        return rc;
    khsph__parts *A = &s->a;
    for (size_t i = 0; i < n; i++) {
        A->x[i] = x[i];
        A->y[i] = y[i];
        A->vx[i] = vx[i];
        A->vy[i] = vy[i];
        A->phase[i] = phase[i];
        A->id[i] = (int32_t)i;
        A->rho[i] = phase[i] == 2 ? s->rho2 : s->rho1;
        A->m[i] = mass ? mass[i] : 0.0;
        A->dye[i] = khsph__colour(phase[i]); /* used only with dye = 1 */
    }
    return finish(s, mass == NULL);
}
