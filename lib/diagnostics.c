/* diagnostics.c -- interface amplitude, energies, momentum, density
 * deviation.  Sums run serially in particle order, so they are identical for
 * any thread count. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

static const char *const diag_names[KHSPH_DIAG_COUNT_] = {
    "amplitude", "amplitude_halfheight", "kinetic_energy", "potential_energy",
    "momentum_x", "momentum_y", "density_deviation", "mass", "pairs", "max_neighbours", "wall_reflections",
    "roughness", "mixing_thickness"};

KHSPH_API const char *khsph_diag_name(khsph_diag d)
{
    return (int)d >= 0 && d < KHSPH_DIAG_COUNT_ ? diag_names[d] : NULL;
}

void khsph__heavy_mode(size_t n, const double *x, const int32_t *phase, const double *volume,
                       double vdef, double k, double *re, double *im)
{
    /* Only heavy particles contribute; the light ones' terms were 0 * cos and
     * adding them changed no bit (a + 0 = a), so skipping their cos and sin
     * (half the cost of a sample in the runner) leaves the sum as it was. */
    double a = 0.0, b = 0.0;
    for (size_t i = 0; i < n; i++) {
        if (phase[i] != 2)
            continue;
        double v = volume ? volume[i] : vdef;
        a += v * cos(k * x[i]);
        b -= v * sin(k * x[i]);
    }
    *re = a;
    *im = b;
}

KHSPH_API int khsph_amplitude_of(size_t n, const double *x, const int32_t *phase,
                                 const double *volume, double L, double H, double col_width,
                                 double *zeta, double *halfheight)
{
    if (!x || !phase)
        return KHSPH_ERR_NULL_ARG;
    if (n == 0 || !(L > 0.0) || !(H > 0.0) || !isfinite(L) || !isfinite(H) || isnan(col_width))
        return KHSPH_ERR_RANGE;
    const double vdef = L * H / (double)n, k = 2.0 * KHSPH__PI / L;
    /* zeta = (2/L) | sum_{heavy} V_i exp(-i k x_i) |: for eta(x) = H/2 + zeta
     * sin(k x + phi), the heavy volume per unit length has this first mode. */
    if (zeta) {
        double re, im;
        khsph__heavy_mode(n, x, phase, volume, vdef, k, &re, &im);
        *zeta = 2.0 / L * sqrt(re * re + im * im);
    }
    /* Heavy volume per column gives the column's interface height (wall at
     * y = 0: eta = volume / width); half the spread of the heights. */
    if (halfheight) {
        if (!(col_width > 0.0))
            col_width = 2.0 * sqrt(vdef);
        int ncol = (int)(L / col_width);
        ncol = ncol < 1 ? 1 : ncol;
        double *col = calloc((size_t)ncol, sizeof *col);
        if (!col)
            return KHSPH_ERR_NOMEM;
        const double w = L / ncol;
        for (size_t i = 0; i < n; i++) {
            int c = (int)(x[i] / w);
            c = c < 0 ? 0 : (c >= ncol ? ncol - 1 : c);
            col[c] += phase[i] == 2 ? (volume ? volume[i] : vdef) : 0.0;
        }
        double lo = INFINITY, hi = -INFINITY;
        for (int c = 0; c < ncol; c++) {
            lo = fmin(lo, col[c] / w);
            hi = fmax(hi, col[c] / w);
        }
        free(col);
        *halfheight = 0.5 * (hi - lo);
    }
    return KHSPH_OK;
}

KHSPH_API int khsph_mixing_thickness_of(size_t n, const double *y, const int32_t *phase,
                                        const double *volume, double L, double H, double band,
                                        double *thickness)
{
    if (!y || !phase || !thickness)
        return KHSPH_ERR_NULL_ARG;
    if (n == 0 || !(L > 0.0) || !(H > 0.0) || !isfinite(L) || !isfinite(H) || isnan(band) ||
        !isfinite(band))
        return KHSPH_ERR_RANGE;
    const double vdef = L * H / (double)n;
    if (!(band > 0.0))
        band = sqrt(vdef);
    const double nb = ceil(H / band);
    if (nb > 1e8)
        return KHSPH_ERR_RANGE;
    const int nband = nb < 1.0 ? 1 : (int)nb;
    double *heavy = calloc(2 * (size_t)nband, sizeof *heavy);
    if (!heavy)
        return KHSPH_ERR_NOMEM;
    double *all = heavy + nband;
    for (size_t i = 0; i < n; i++) {
        const double v = volume ? volume[i] : vdef, b = floor(y[i] / band);
        const int j = !(b > 0.0) ? 0 : (b >= nband ? nband - 1 : (int)b);
        all[j] += v;
        heavy[j] += phase[i] == 2 ? v : 0.0;
    }
    double sum = 0.0;
    for (int j = 0; j < nband; j++)
        if (all[j] > 0.0) {
            const double f = heavy[j] / all[j];
            sum += 4.0 * f * (1.0 - f);
        }
    free(heavy);
    *thickness = sum * band;
    return KHSPH_OK;
}

/* The particle volumes 1/psi in scratch (room for n values) or, without it,
 * in a new array that the caller frees; NULL when out of memory. */
static double *volumes(const khsph_system *s, double *scratch)
{
    double *vol = scratch ? scratch : calloc(s->n ? s->n : 1, sizeof *vol);
    if (vol)
        for (size_t i = 0; i < s->n; i++)
            vol[i] = 1.0 / s->a.psi[i];
    return vol;
}

static int amplitudes(const khsph_system *s, double *scratch, double *zeta, double *hh)
{
    double *vol = volumes(s, scratch);
    if (!vol)
        return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for particle volumes");
    int rc = khsph_amplitude_of(s->n, s->a.x, s->a.phase, vol, s->L, s->H, 2.0 * s->dx, zeta, hh);
    if (vol != scratch)
        free(vol);
    return rc;
}

/* The grid-scale roughness of the interface (KHSPH_DIAG_ROUGHNESS): the
 * heavy volume's Fourier modes m1..m2, e^{-i m k x} by recurrence from
 * e^{-i m1 k x}.  A square lattice, flat or bent by a smooth flow, has none
 * (each row's sum over an exact period vanishes), so it starts at round-off
 * and measures the grid-scale modes that the vortex sheet amplifies. */
double khsph__roughness_of(size_t n, const double *x, const int32_t *phase,
                           const double *volume, double L, int nx, int *nomem)
{
    const int m1 = nx / 8 > 2 ? nx / 8 : 2, m2 = nx / 4 > m1 ? nx / 4 : m1;
    const int nm = m2 - m1 + 1;
    double *re = calloc(2 * (size_t)nm, sizeof *re);
    *nomem = !re;
    if (!re)
        return NAN;
    double *im = re + nm;
    const double k = 2.0 * KHSPH__PI / L;
    for (size_t i = 0; i < n; i++) {
        if (phase[i] != 2)
            continue;
        const double v = volume[i], xi = x[i];
        const double c1 = cos(k * xi), s1 = -sin(k * xi);
        double c = v * cos(m1 * k * xi), sn = -v * sin(m1 * k * xi);
        for (int m = 0; m < nm; m++) {
            re[m] += c;
            im[m] += sn;
            const double cn = c * c1 - sn * s1;
            sn = c * s1 + sn * c1;
            c = cn;
        }
    }
    double sum = 0.0;
    for (int m = 0; m < nm; m++)
        sum += re[m] * re[m] + im[m] * im[m];
    free(re);
    return 2.0 / L * sqrt(sum);
}

static int roughness(const khsph_system *s, double *scratch, double *value)
{
    double *vol = volumes(s, scratch);
    int nomem = !vol;
    if (vol)
        *value = khsph__roughness_of(s->n, s->a.x, s->a.phase, vol, s->L,
                                     (int)lround(s->L / s->dx), &nomem);
    if (vol != scratch)
        free(vol);
    return nomem ? khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for the roughness") : KHSPH_OK;
}

static int mixing(const khsph_system *s, double *scratch, double *value)
{
    double *vol = volumes(s, scratch);
    if (!vol)
        return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for particle volumes");
    int rc = khsph_mixing_thickness_of(s->n, s->a.y, s->a.phase, vol, s->L, s->H, s->dx, value);
    if (vol != scratch)
        free(vol);
    return rc == KHSPH_ERR_NOMEM ? khsph__fail(s, rc, "out of memory for the mixing thickness")
                                 : rc;
}

KHSPH_API int khsph_get_diag(const khsph_system *s, khsph_diag d, double *value)
{
    return khsph__get_diag(s, d, value, NULL);
}

int khsph__get_diag(const khsph_system *s, khsph_diag d, double *value, double *scratch)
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
        return amplitudes(s, scratch, value, NULL);
    case KHSPH_DIAG_AMPLITUDE_HALFHEIGHT:
        return amplitudes(s, scratch, NULL, value);
    case KHSPH_DIAG_ROUGHNESS:
        return roughness(s, scratch, value);
    case KHSPH_DIAG_MIXING_THICKNESS:
        return mixing(s, scratch, value);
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
            double rho0 = khsph__rest_density(s, A->phase[i]);
            sum = fmax(sum, fabs(A->rho[i] / rho0 - 1.0));
        }
        break;
    case KHSPH_DIAG_MASS:
        for (size_t i = 0; i < s->n; i++)
            sum += A->m[i];
        break;
    case KHSPH_DIAG_PAIRS:
        for (size_t i = 0; i < s->n; i++)
            sum += s->nnb[i];
        break;
    case KHSPH_DIAG_MAX_NEIGHBOURS:
        for (size_t i = 0; i < s->n; i++)
            sum = fmax(sum, (double)s->nnb[i]);
        break;
    case KHSPH_DIAG_WALL_REFLECTIONS:
        sum = s->reflections;
        break;
    default:
        return KHSPH_ERR_PARAM;
    }
    *value = sum;
    return KHSPH_OK;
}
