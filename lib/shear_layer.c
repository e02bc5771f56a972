/* shear_layer.c -- linear stability of a shear layer of finite thickness with
 * a sharp density interface: the Taylor-Goldstein problem for
 *
 *   U(y) = Um + dU/2 tanh((y - y0)/delta),  Um = (u1 + u2)/2, dU = u1 - u2,
 *
 * density rho1 above y0 and rho2 below, gravity g and surface tension sigma
 * at the interface y0, walls at y0 + h1 and y0 - h2 (or none).  Within each
 * layer the density is constant, so the Taylor-Goldstein equation reduces to
 * Rayleigh's,
 *
 *   phi'' = (k^2 + U'' / (U - c)) phi,      psi' = phi(y) exp(i k (x - c t)),
 *
 * with phi = 0 at a wall (phi ~ exp(-k |y - y0|) without one).  In terms of
 * the displacement chi = phi / (U - c) (eta = -chi at the interface, which is
 * continuous there) and P = (U - c)^2 chi', Rayleigh's equation is
 * P' = k^2 (U - c)^2 chi, and the normal stress balance at the interface is
 *
 *   rho1 (P/chi)_above - rho2 (P/chi)_below + g (rho2 - rho1) + sigma k^2 = 0
 *
 * (docs/theory.md derives it; for delta -> 0 it is the vortex-sheet relation
 * of theory.c).  The solver integrates chi and P from
 * each wall to the interface (RK4 on steps that resolve the layer), and finds
 * c by the secant method in the complex plane, following the unstable mode
 * from the vortex sheet (delta small) to the asked thickness in steps of
 * delta that shrink where the mode changes fast (follow_mode).  Only growing
 * modes are computed: a neutral mode of a smooth layer has a critical layer
 * (U = c) that this shooting does not handle, so the stable side is reported
 * as no growth. */
#include "internal.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>

typedef struct layer {
    double um, du, delta, k, h1, h2, rho1, rho2, g, sigma;
} layer;

/* U at s = y - y0 */
static double velocity(const layer *L, double s)
{
    return L->um + 0.5 * L->du * tanh(s / L->delta);
}

/* P / chi at the interface, from the wall (or far field) above (upper = 1,
 * from s = h1 down to 0) or below (from s = -h2 up to 0), for the
 * displacement chi = phi / (U - c) and P = (U - c)^2 chi':
 *   chi' = P / (U - c)^2,   P' = k^2 (U - c)^2 chi
 * (Rayleigh's equation in a form without U'', so its coefficients stay O(1)
 * however thin the layer). */
/* A table of chi and P along one side, from the wall to the interface. */
typedef struct table {
    int n, cap;
    double *s;
    double complex *chi, *P;
} table;

static int record(table *T, double s, double complex chi, double complex P)
{
    if (T->n == T->cap) {
        const int cap = T->cap ? 2 * T->cap : 1024;
        double *ns = realloc(T->s, (size_t)cap * sizeof *ns);
        if (ns)
            T->s = ns;
        double complex *nc = realloc(T->chi, (size_t)cap * sizeof *nc);
        if (nc)
            T->chi = nc;
        double complex *np = realloc(T->P, (size_t)cap * sizeof *np);
        if (np)
            T->P = np;
        if (!ns || !nc || !np)
            return 1;
        T->cap = cap;
    }
    T->s[T->n] = s, T->chi[T->n] = chi, T->P[T->n] = P;
    T->n++;
    return 0;
}

static double complex shoot_table(const layer *L, double complex c, int upper, table *T,
                                  int *nomem)
{
    const double k = L->k, d = L->delta;
    const double depth = upper ? L->h1 : L->h2;
    const int wall = isfinite(depth) && depth > 0.0;
    /* unbounded: start where both the layer and e^{-k|s|} have died out */
    const double span = wall ? depth : 14.0 * d + 12.0 / k;
    const double dir = upper ? -1.0 : 1.0; /* direction of integration in s */
    double s = -dir * span;
    const double complex w0 = velocity(L, s) - c;
    /* chi = 0 at a wall; far away chi ~ exp(-k |s|), growing toward the interface */
    double complex chi = wall ? 0.0 : 1.0;
    double complex P = wall ? dir : dir * k * w0 * w0;
    /* the step: fine inside the layer, growing away from it, never above
     * 1/(64 k) nor span/128, and small against the distance to the critical
     * point (where U - c is smallest: at most 1/20 of |U - c| / |U'|) */
    const double hmax = fmin(1.0 / (64.0 * k), span / 128.0);
    if (T && record(T, s, chi, P))
        *nomem = 1;
    while (s != 0.0) {
        const double t = tanh(s / d), u1 = 0.5 * fabs(L->du) / d * (1.0 - t * t);
        double h = fmin(hmax, d / 32.0 + fabs(s) / 16.0);
        if (u1 > 0.0)
            h = fmin(h, fmax(0.05 * cabs(velocity(L, s) - c) / u1, 1e-6 * d));
        h = h > fabs(s) ? fabs(s) : h;
        const double hs = dir * h;
        const double complex wa = velocity(L, s) - c, wm = velocity(L, s + 0.5 * hs) - c,
                             wb = velocity(L, s + hs) - c;
        const double complex ia = 1.0 / (wa * wa), im = 1.0 / (wm * wm), ib = 1.0 / (wb * wb);
        const double k2 = k * k;
        const double complex k1c = P * ia, k1p = k2 * wa * wa * chi;
        const double complex k2c = (P + 0.5 * hs * k1p) * im,
                             k2p = k2 * wm * wm * (chi + 0.5 * hs * k1c);
        const double complex k3c = (P + 0.5 * hs * k2p) * im,
                             k3p = k2 * wm * wm * (chi + 0.5 * hs * k2c);
        const double complex k4c = (P + hs * k3p) * ib, k4p = k2 * wb * wb * (chi + hs * k3c);
        chi += hs / 6.0 * (k1c + 2.0 * k2c + 2.0 * k3c + k4c);
        P += hs / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
        s = fabs(s) - h <= 0.0 ? 0.0 : s + hs;
        const double m = cabs(chi) + cabs(P);
        if (m > 1e100) { /* the equations are linear: keep the scale in range */
            chi /= m, P /= m;
            for (int j = 0; T && j < T->n; j++)
                T->chi[j] /= m, T->P[j] /= m;
        }
        if (T && record(T, s, chi, P))
            *nomem = 1;
    }
    return P / chi;
}

static double complex shoot(const layer *L, double complex c, int upper)
{
    return shoot_table(L, c, upper, NULL, NULL);
}

/* The interface condition's residual for phase speed c:
 * rho1 (P/chi)_above - rho2 (P/chi)_below + g (rho2 - rho1) + sigma k^2. */
static double complex residual(const layer *L, double complex c)
{
    return L->rho1 * shoot(L, c, 1) - L->rho2 * shoot(L, c, 0) + L->g * (L->rho2 - L->rho1) +
           L->sigma * L->k * L->k;
}

/* Secant iterations from c0; returns 0 on convergence. */
static int solve(const layer *L, double complex *c)
{
    const double scale = fabs(L->du) + fabs(L->um);
    double complex a = *c, b = *c + 1e-3 * scale * (1.0 + I);
    double complex fa = residual(L, a), fb = residual(L, b);
    for (int it = 0; it < 60; it++) {
        if (fb == fa)
            break;
        const double complex next = b - fb * (b - a) / (fb - fa);
        a = b, fa = fb;
        b = next, fb = residual(L, b);
        if (!isfinite(creal(b)) || !isfinite(cimag(b)))
            return 1;
        if (cabs(b - a) < 1e-13 * scale) {
            *c = b;
            return 0;
        }
    }
    return 1;
}

/* From k delta = 1e-4 (the vortex sheet's mode within about 1e-4) up to
 * the thickness, *c the sheet's growing root on entry: each step multiplies
 * delta by a ratio (at most 2) and starts the solve from the last two modes'
 * extrapolation in log delta.  A step whose solve fails, jumps (by more than
 * a tenth of the velocity difference from its start) or stops growing is
 * taken again with half the ratio's excess over 1, down to 1 + 1e-3, so a
 * mode that slows steeply near its stability limit is followed, not lost.
 * 0 with the layer's growing mode in *c, 1 when it stabilised on the way. */
static int follow_mode(layer *L, double thickness, double complex *c)
{
    const double floor_ci = 1e-9 * fabs(L->du), jump = 0.1 * fabs(L->du);
    double d = thickness;
    for (int steps = 0; L->k * d > 1e-4 && steps < 60; steps++)
        d *= 0.5;
    L->delta = d;
    if (solve(L, c) || cimag(*c) <= floor_ci)
        return 1;
    double complex c_last = *c;
    double d_last = d, ratio = 2.0;
    int have_last = 0;
    for (int it = 0; d < thickness && it < 2000; it++) {
        const double dn = fmin(thickness, d * ratio);
        const double complex guess =
            have_last ? *c + (*c - c_last) * (log(dn / d) / log(d / d_last)) : *c;
        double complex cn = guess;
        L->delta = dn;
        if (solve(L, &cn) == 0 && cimag(cn) > floor_ci && cabs(cn - guess) < jump) {
            c_last = *c, d_last = d, have_last = 1;
            *c = cn, d = dn;
            ratio = fmin(2.0, 1.0 + 2.0 * (ratio - 1.0));
        } else if ((ratio = 1.0 + 0.5 * (ratio - 1.0)) < 1.0 + 1e-3) {
            return 1;
        }
    }
    return d < thickness; /* on success the last solve was at delta = thickness */
}

KHSPH_API int khsph_theory_omega_layer(double rho1, double rho2, double u1, double u2, double g,
                                       double sigma, double k, double h1, double h2,
                                       double thickness, double *omega_re, double *omega_im)
{
    if (!omega_re || !omega_im)
        return KHSPH_ERR_NULL_ARG;
    if (isnan(thickness) || thickness < 0.0 || isinf(thickness))
        return KHSPH_ERR_RANGE;
    double wc, lam;
    int growing;
    int rc = khsph__theory_roots(rho1, rho2, u1, u2, g, sigma, k, h1, h2, &wc, &lam, &growing);
    if (rc)
        return rc;
    if (thickness == 0.0)
        return khsph_theory_omega(rho1, rho2, u1, u2, g, sigma, k, h1, h2, omega_re, omega_im);
    *omega_re = NAN;
    *omega_im = 0.0;
    if (!growing || u1 == u2)
        return KHSPH_OK; /* no unstable vortex-sheet mode to follow */
    layer L = {0.5 * (u1 + u2), u1 - u2, thickness, k,
               (isfinite(h1) && h1 > 0.0) ? h1 : INFINITY,
               (isfinite(h2) && h2 > 0.0) ? h2 : INFINITY, rho1, rho2, g, sigma};
    /* the walls must leave room for the layer's profile */
    if ((isfinite(L.h1) && L.h1 < 4.0 * thickness) || (isfinite(L.h2) && L.h2 < 4.0 * thickness))
        return KHSPH_ERR_RANGE;
    double complex c = (wc + I * lam) / k;
    if (follow_mode(&L, thickness, &c) == 0) {
        *omega_re = k * creal(c);
        *omega_im = k * cimag(c);
    }
    return KHSPH_OK;
}

/* chi and P at s from a table (linear between its samples; s clamped to the
 * table's range: a particle of the phase beyond the interface takes the
 * interface's values), the table normalised by chi at the interface. */
static void table_at(const table *T, double s, double complex *chi, double complex *P)
{
    /* the samples run from the wall toward s = 0: |s| decreasing */
    const double as = fabs(s);
    int lo = 0, hi = T->n - 1;
    if (as >= fabs(T->s[0])) {
        *chi = T->chi[0], *P = T->P[0];
        return;
    }
    if (as <= fabs(T->s[hi]) || (s > 0.0) != (T->s[0] > 0.0)) {
        *chi = T->chi[hi], *P = T->P[hi];
        return;
    }
    while (hi - lo > 1) {
        const int mid = (lo + hi) / 2;
        if (fabs(T->s[mid]) > as)
            lo = mid;
        else
            hi = mid;
    }
    const double w = (fabs(T->s[lo]) - as) / (fabs(T->s[lo]) - fabs(T->s[hi]));
    *chi = (1.0 - w) * T->chi[lo] + w * T->chi[hi];
    *P = (1.0 - w) * T->P[lo] + w * T->P[hi];
}

int khsph__seed_layer(khsph_system *s, double U, double zr, double zi, double zeta, double lam0,
                      int flat)
{
    const double H = s->H, k = 2.0 * KHSPH__PI / s->L, thickness = s->param[KHSPH_P_SHEAR_THICKNESS] * H;
    double wc, lam;
    int growing;
    if (khsph__theory_roots(s->rho1, s->rho2, U, -U, s->g, s->sigma, k, 0.5 * H, 0.5 * H, &wc,
                            &lam, &growing) || !growing || U == 0.0)
        return 1;
    layer L = {0.0, 2.0 * U, thickness, k, 0.5 * H, 0.5 * H, s->rho1, s->rho2, s->g, s->sigma};
    double complex c = (wc + I * lam) / k;
    if (follow_mode(&L, thickness, &c))
        return 1;
    table up = {0, 0, NULL, NULL, NULL}, down = {0, 0, NULL, NULL, NULL};
    int nomem = 0;
    shoot_table(&L, c, 1, &up, &nomem);
    shoot_table(&L, c, 0, &down, &nomem);
    if (nomem || up.n < 2 || down.n < 2) {
        free(up.s), free(up.chi), free(up.P), free(down.s), free(down.chi), free(down.P);
        return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for the shear layer's mode");
    }
    /* chi continuous, 1 at the interface */
    const double complex su = 1.0 / up.chi[up.n - 1], sd = 1.0 / down.chi[down.n - 1];
    for (int j = 0; j < up.n; j++)
        up.chi[j] *= su, up.P[j] *= su;
    for (int j = 0; j < down.n; j++)
        down.chi[j] *= sd, down.P[j] *= sd;
    /* the mode's amplitude A: the interface moves by -A chi(0) e^{ikx} = -A e^{ikx} */
    const double complex A = flat ? I * lam0 * zeta / (2.0 * k * cimag(c)) : -(zr + I * zi);
    khsph__parts *P = &s->a;
    for (size_t q = 0; q < s->n; q++) {
        const int upper = P->phase[q] == 1;
        const double sq = P->y[q] - 0.5 * H;
        double complex chi, Pq;
        table_at(upper ? &up : &down, sq, &chi, &Pq);
        const double t = tanh(sq / thickness);
        const double u = U * t, du = U / thickness * (1.0 - t * t);
        const double complex w = u - c;
        double complex phi = w * chi, dphi = du * chi + Pq / w;
        if (flat) { /* the growing mode and its conjugate, decaying, with opposite interfaces */
            phi = 2.0 * I * cimag(phi), dphi = 2.0 * I * cimag(dphi), Pq = 2.0 * I * cimag(Pq);
        }
        const double complex e = cexp(I * k * P->x[q]);
        const double rho = upper ? s->rho1 : s->rho2;
        P->vx[q] += creal(A * dphi * e);
        P->vy[q] += creal(-I * k * A * phi * e);
        P->rho[q] += creal(-rho * A * Pq * e) / khsph__c2(s, P->phase[q]);
    }
    free(up.s), free(up.chi), free(up.P), free(down.s), free(down.chi), free(down.P);
    return 0;
}
