/* diagnostics.c -- interface amplitude, energies, momentum, density
 * deviation.  Sums run serially in particle order, so they are identical for
 * any thread count. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

static const char *const diag_names[KHSPH_DIAG_COUNT_] = {
    "amplitude", "amplitude_halfheight", "kinetic_energy", "potential_energy",
    "momentum_x", "momentum_y", "density_deviation", "mass"};

KHSPH_API const char *khsph_diag_name(khsph_diag d)
{
    return (int)d >= 0 && d < KHSPH_DIAG_COUNT_ ? diag_names[d] : NULL;
}

/* zeta = (2/L) | sum_{heavy} V_i exp(-i k x_i) |: for eta(x) = H/2 + zeta
 * sin(k x + phi), the heavy volume per unit length has this first mode. */
static double amplitude_fourier(const khsph_system *s)
{
    const khsph__parts *A = &s->a;
    const double k = 2.0 * KHSPH__PI / s->L;
    double re = 0.0, im = 0.0;
    for (size_t i = 0; i < s->n; i++) {
        double v = A->colour[i] / A->psi[i];
        re += v * cos(k * A->x[i]);
        im -= v * sin(k * A->x[i]);
    }
    return 2.0 / s->L * sqrt(re * re + im * im);
}

/* Heavy volume per column of width 2 dx gives the column's interface height
 * (walls at 0: eta = volume / width); half the spread of the heights. */
static int amplitude_halfheight(const khsph_system *s, double *out)
{
    int ncol = (int)(s->L / (2.0 * s->dx));
    ncol = ncol < 1 ? 1 : ncol;
    double *col = calloc((size_t)ncol, sizeof *col);
    if (!col)
        return KHSPH_ERR_NOMEM;
    const khsph__parts *A = &s->a;
    const double w = s->L / ncol;
    for (size_t i = 0; i < s->n; i++) {
        int c = (int)(A->x[i] / w);
        c = c < 0 ? 0 : (c >= ncol ? ncol - 1 : c);
        col[c] += A->colour[i] / A->psi[i];
    }
    double lo = INFINITY, hi = -INFINITY;
    for (int c = 0; c < ncol; c++) {
        lo = fmin(lo, col[c] / w);
        hi = fmax(hi, col[c] / w);
    }
    free(col);
    *out = 0.5 * (hi - lo);
    return KHSPH_OK;
}

KHSPH_API int khsph_get_diag(const khsph_system *s, khsph_diag d, double *value)
{
    if (!s || !value)
        return KHSPH_ERR_NULL_ARG;
    if ((int)d < 0 || d >= KHSPH_DIAG_COUNT_)
        return khsph__fail(s, KHSPH_ERR_PARAM, "unknown diagnostic %d", (int)d);
    if (!s->have_particles)
        return khsph__fail(s, KHSPH_ERR_STAGE, "no particles yet: diagnostics need a set-up");
    const khsph__parts *A = &s->a;
    double sum = 0.0;
    switch (d) {
    case KHSPH_DIAG_AMPLITUDE:
        *value = amplitude_fourier(s);
        return KHSPH_OK;
    case KHSPH_DIAG_AMPLITUDE_HALFHEIGHT: {
        int rc = amplitude_halfheight(s, value);
        return rc ? khsph__fail(s, rc, "out of memory for column heights") : KHSPH_OK;
    }
    case KHSPH_DIAG_KINETIC_ENERGY:
        for (size_t i = 0; i < s->n; i++)
            sum += 0.5 * A->m[i] * (A->vx[i] * A->vx[i] + A->vy[i] * A->vy[i]);
        break;
    case KHSPH_DIAG_POTENTIAL_ENERGY:
        for (size_t i = 0; i < s->n; i++)
            sum += A->m[i] * s->g * A->y[i];
        break;
    case KHSPH_DIAG_MOMENTUM_X:
        for (size_t i = 0; i < s->n; i++)
            sum += A->m[i] * A->vx[i];
        break;
    case KHSPH_DIAG_MOMENTUM_Y:
        for (size_t i = 0; i < s->n; i++)
            sum += A->m[i] * A->vy[i];
        break;
    case KHSPH_DIAG_DENSITY_DEVIATION:
        for (size_t i = 0; i < s->n; i++) {
            double rho0 = s->rho1 + (s->rho2 - s->rho1) * A->colour[i];
            sum = fmax(sum, fabs(A->rho[i] / rho0 - 1.0));
        }
        break;
    case KHSPH_DIAG_MASS:
        for (size_t i = 0; i < s->n; i++)
            sum += A->m[i];
        break;
    default:
        return KHSPH_ERR_PARAM;
    }
    *value = sum;
    return KHSPH_OK;
}
