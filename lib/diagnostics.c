/* diagnostics.c -- interface amplitude, energies, momentum, density
 * deviation.  Sums run in fixed blocks of particles (below), in parallel, and
 * are identical for any thread count. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static const char *const diag_names[KHSPH_DIAG_COUNT_] = {
    "amplitude", "amplitude_halfheight", "kinetic_energy", "potential_energy",
    "momentum_x", "momentum_y", "density_deviation", "mass", "pairs", "max_neighbours", "wall_reflections",
    "roughness", "mixing_thickness", "vertical_kinetic_energy", "dye_amplitude",
    "dye_mixing_thickness"};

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

/* ---- sums over the particles ----
 * Every sum runs over fixed blocks of consecutive particles: a block's partial
 * sum in particle order, then the partials in block order.  The blocks depend
 * only on the particle count (at most SUM_BLOCKS of them, at least SUM_MIN
 * particles each), so the bits do not depend on the thread count; the blocks
 * run in parallel, dealt to the threads one at a time (the heavy particles,
 * the lower half of a cell-sorted state, are spread over every thread). */
#define SUM_BLOCKS 64
#define SUM_MIN 256

static size_t block_size(size_t n)
{
    const size_t b = (n + SUM_BLOCKS - 1) / SUM_BLOCKS;
    return b > SUM_MIN ? b : SUM_MIN;
}

/* What the heavy particles' block sums hold (heavy_block): modes m1 .. m1 +
 * nm - 1 of the heavy volume (nm = 0: none), then the heavy volume in ncol
 * columns of width colw (ncol = 0: none). */
typedef struct heavy_spec {
    double k, colw; /* k = 2 pi / L */
    int m1, nm, ncol;
    /* the modes' weight exp(-(y - ym)^2 ib2) (roughness_band; ib2 = 0: none) */
    const double *y;
    double ym, ib2;
} heavy_spec;

static size_t heavy_width(const heavy_spec *h) { return 2 * (size_t)h->nm + (size_t)h->ncol; }

/* A particle's volume in the heavy sums: 1 / psi_i, volume_i, or vdef,
 * whichever is given first. */
static inline double heavy_volume(const double *psi, const double *volume, double vdef,
                                  size_t i)
{
    return psi ? 1.0 / psi[i] : (volume ? volume[i] : vdef);
}

/* One block [i0, i1) of the heavy volume's sums into p (heavy_width(h)
 * values, zeroed): p[2j], p[2j + 1] = sum V e^{-i (m1 + j) k x} as (re, im),
 * by recurrence from e^{-i m1 k x}; then the columns' volumes.  With tr and
 * ti, also each heavy particle's first-mode terms V cos(k x) and V sin(k x)
 * into tr[i], ti[i] (summed in particle order by the caller).  V = 1 / psi_i,
 * volume_i, or vdef, whichever is given first. */
static void heavy_block(size_t i0, size_t i1, const double *x, const int32_t *phase,
                        const double *psi, const double *volume, double vdef,
                        const heavy_spec *h, double *p, double *tr, double *ti)
{
    const double k = h->k, km = h->m1 * k;
    const int nm = h->nm, ncol = h->ncol;
    double *col = p + 2 * nm;
    for (size_t i = i0; i < i1; i++) {
        if (phase[i] != 2)
            continue;
        const double v = heavy_volume(psi, volume, vdef, i), xi = x[i];
        if (nm > 0 || tr) {
            const double ck = cos(k * xi), sk = sin(k * xi);
            if (tr) {
                tr[i] = v * ck;
                ti[i] = v * sk;
            }
            const double c1 = ck, s1 = -sk, d = h->ib2 > 0.0 ? h->y[i] - h->ym : 0.0;
            const double vm = h->ib2 > 0.0 ? v * exp(-d * d * h->ib2) : v; /* the modes' */
            double c = nm > 0 ? vm * cos(km * xi) : 0.0, sn = nm > 0 ? -vm * sin(km * xi) : 0.0;
            for (int m = 0; m < nm; m++) {
                p[2 * m] += c;
                p[2 * m + 1] += sn;
                const double cn = c * c1 - sn * s1;
                sn = c * s1 + sn * c1;
                c = cn;
            }
        }
        if (ncol > 0) {
            int c = (int)(xi / h->colw);
            c = c < 0 ? 0 : (c >= ncol ? ncol - 1 : c);
            col[c] += v;
        }
    }
}

/* The blocks' partials part[b * w + j] (nb blocks of w values) for j in
 * [j0, j1) into out[j - j0]: summed in block order, or, for j in [max0,
 * max1), their largest. */
static void reduce_blocks(const double *part, size_t nb, size_t w, size_t j0, size_t j1,
                          size_t max0, size_t max1, double *out)
{
    for (size_t j = j0; j < j1; j++) {
        const int largest = j >= max0 && j < max1;
        double v = 0.0;
        for (size_t b = 0; b < nb; b++)
            v = largest ? fmax(v, part[b * w + j]) : v + part[b * w + j];
        out[j - j0] = v;
    }
}

/* The heavy volume's block sums (heavy_block) over n particles into out, in
 * one thread.  KHSPH_ERR_NOMEM when the blocks' partials cannot be
 * allocated. */
static int heavy_sums(size_t n, const double *x, const int32_t *phase, const double *volume,
                      double vdef, const heavy_spec *h, double *out)
{
    const size_t bs = block_size(n), nb = (n + bs - 1) / bs, w = heavy_width(h);
    const size_t len = nb * w;
    double *part = calloc(len > 0 ? len : 1, sizeof *part);
    if (!part)
        return KHSPH_ERR_NOMEM;
    for (size_t q = 0; q < nb; q++) {
        const size_t i1 = (q + 1) * bs < n ? (q + 1) * bs : n;
        heavy_block(q * bs, i1, x, phase, NULL, volume, vdef, h, part + q * w, NULL, NULL);
    }
    reduce_blocks(part, nb, w, 0, w, 0, 0, out);
    free(part);
    return KHSPH_OK;
}

/* zeta = (2/L) | sum_{heavy} V_i exp(-i k x_i) |: for eta(x) = H/2 + zeta
 * sin(k x + phi), the heavy volume per unit length has this first mode. */
static double first_mode_amplitude(double re, double im, double L)
{
    return 2.0 / L * sqrt(re * re + im * im);
}

/* Heavy volume per column gives the column's interface height (wall at y =
 * 0: eta = volume / width); half the spread of the heights. */
static double columns_halfheight(const double *col, int ncol, double w)
{
    double lo = INFINITY, hi = -INFINITY;
    for (int c = 0; c < ncol; c++) {
        lo = fmin(lo, col[c] / w);
        hi = fmax(hi, col[c] / w);
    }
    return 0.5 * (hi - lo);
}

/* The grid-scale roughness of the interface (KHSPH_DIAG_ROUGHNESS) is the
 * heavy volume's Fourier modes m1..m2.  A square lattice, flat or bent by a
 * smooth flow, has none (each row's sum over an exact period vanishes), so
 * it starts at round-off and measures the grid-scale modes that the vortex
 * sheet amplifies.  The modes of a lattice of nx columns: m1 = max(2, nx/8)
 * to m2 = max(m1, nx/4). */
static void roughness_modes(int nx, heavy_spec *h)
{
    const int m1 = nx / 8 > 2 ? nx / 8 : 2, m2 = nx / 4 > m1 ? nx / 4 : m1;
    h->m1 = m1;
    h->nm = m2 - m1 + 1;
}

/* roughness_band b > 0: the roughness modes weight each heavy volume V_i by
 * exp(-(y_i - y_m)^2 / (2 (b H)^2)), y_m = (heavy volume) / L the mean height
 * of the interface above the heavy fluid's wall at y = 0 (summed in particle
 * order).  A row of particles on the lattice has one weight, so the modes of
 * a flat or smooth interface stay at round-off; the bulk lattice's rows far
 * from the interface drop out.  V = 1 / psi_i or volume_i. */
static void roughness_band(heavy_spec *h, size_t n, const double *y, const int32_t *phase,
                           const double *psi, const double *volume, double L, double H,
                           double band)
{
    h->y = y;
    h->ym = 0.0;
    h->ib2 = 0.0;
    if (!(band > 0.0))
        return;
    double vol = 0.0;
    for (size_t i = 0; i < n; i++)
        if (phase[i] == 2)
            vol += heavy_volume(psi, volume, 0.0, i);
    h->ym = vol / L;
    h->ib2 = 1.0 / (2.0 * band * band * H * H);
}

/* (2/L) times the root of the summed powers of the roughness modes */
static double modes_roughness(const double *sums, int nm, double L)
{
    double sum = 0.0;
    for (int m = 0; m < nm; m++)
        sum += sums[2 * m] * sums[2 * m] + sums[2 * m + 1] * sums[2 * m + 1];
    return 2.0 / L * sqrt(sum);
}

/* The interface columns for a column width (<= 0: 2 sqrt(vdef)). */
static void interface_columns(double L, double vdef, double col_width, heavy_spec *h)
{
    if (!(col_width > 0.0))
        col_width = 2.0 * sqrt(vdef);
    int ncol = (int)(L / col_width);
    h->ncol = ncol < 1 ? 1 : ncol;
    h->colw = L / h->ncol;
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
    if (zeta) {
        double re, im;
        khsph__heavy_mode(n, x, phase, volume, vdef, k, &re, &im);
        *zeta = first_mode_amplitude(re, im, L);
    }
    if (halfheight) {
        heavy_spec h = {.k = k};
        interface_columns(L, vdef, col_width, &h);
        double *col = malloc((size_t)h.ncol * sizeof *col);
        const int rc = col ? heavy_sums(n, x, phase, volume, vdef, &h, col) : KHSPH_ERR_NOMEM;
        if (rc == KHSPH_OK)
            *halfheight = columns_halfheight(col, h.ncol, h.colw);
        free(col);
        return rc;
    }
    return KHSPH_OK;
}

/* The mixing thickness with f_j the bands' volume-weighted mean of the heavy
 * indicator (phase) or of the dye (dye), whichever is given. */
static int mixing_of(size_t n, const double *y, const int32_t *phase, const double *dye,
                     const double *volume, double L, double H, double band, double *thickness)
{
    if (!y || (!phase && !dye) || !thickness)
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
        heavy[j] += dye ? v * dye[i] : (phase[i] == 2 ? v : 0.0);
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

KHSPH_API int khsph_mixing_thickness_of(size_t n, const double *y, const int32_t *phase,
                                        const double *volume, double L, double H, double band,
                                        double *thickness)
{
    if (!phase)
        return KHSPH_ERR_NULL_ARG;
    return mixing_of(n, y, phase, NULL, volume, L, H, band, thickness);
}

KHSPH_API int khsph_dye_mixing_thickness_of(size_t n, const double *y, const double *dye,
                                            const double *volume, double L, double H,
                                            double band, double *thickness)
{
    if (!dye)
        return KHSPH_ERR_NULL_ARG;
    return mixing_of(n, y, NULL, dye, volume, L, H, band, thickness);
}

/* The dye's first mode in particle order (one sum, as khsph__heavy_mode). */
KHSPH_API int khsph_dye_amplitude_of(size_t n, const double *x, const double *dye,
                                     const double *volume, double L, double H, double *zeta)
{
    if (!x || !dye || !zeta)
        return KHSPH_ERR_NULL_ARG;
    if (n == 0 || !(L > 0.0) || !(H > 0.0) || !isfinite(L) || !isfinite(H))
        return KHSPH_ERR_RANGE;
    const double vdef = L * H / (double)n, k = 2.0 * KHSPH__PI / L;
    double a = 0.0, b = 0.0;
    for (size_t i = 0; i < n; i++) {
        const double w = (volume ? volume[i] : vdef) * dye[i];
        a += w * cos(k * x[i]);
        b -= w * sin(k * x[i]);
    }
    *zeta = first_mode_amplitude(a, b, L);
    return KHSPH_OK;
}

/* The particle volumes 1/psi in a new array that the caller frees; NULL when
 * out of memory. */
static double *volumes(const khsph_system *s)
{
    double *vol = calloc(s->n ? s->n : 1, sizeof *vol);
    if (vol)
        for (size_t i = 0; i < s->n; i++)
            vol[i] = 1.0 / s->a.psi[i];
    return vol;
}

double khsph__roughness_of(size_t n, const double *x, const double *y, const int32_t *phase,
                           const double *volume, double L, double H, int nx, double band,
                           int *nomem)
{
    heavy_spec h = {.k = 2.0 * KHSPH__PI / L};
    roughness_modes(nx, &h);
    roughness_band(&h, n, y, phase, NULL, volume, L, H, band);
    double *sums = malloc(heavy_width(&h) * sizeof *sums);
    *nomem = !sums || heavy_sums(n, x, phase, volume, 0.0, &h, sums) != KHSPH_OK;
    const double r = *nomem ? NAN : modes_roughness(sums, h.nm, L);
    free(sums);
    return r;
}

static int amplitudes(const khsph_system *s, double *zeta, double *hh)
{
    double *vol = volumes(s);
    if (!vol)
        return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for particle volumes");
    int rc = khsph_amplitude_of(s->n, s->a.x, s->a.phase, vol, s->L, s->H, 2.0 * s->dx, zeta, hh);
    free(vol);
    return rc == KHSPH_ERR_NOMEM ? khsph__fail(s, rc, "out of memory for the interface columns")
                                 : rc;
}

static int roughness(const khsph_system *s, double *value)
{
    double *vol = volumes(s);
    int nomem = !vol;
    if (vol)
        *value = khsph__roughness_of(s->n, s->a.x, s->a.y, s->a.phase, vol, s->L, s->H,
                                     (int)lround(s->L / s->dx),
                                     s->param[KHSPH_P_ROUGHNESS_BAND], &nomem);
    free(vol);
    return nomem ? khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for the roughness") : KHSPH_OK;
}

/* The particle sums and maxima of a handle's state (particle_block). */
enum { SUM_KINETIC, SUM_POTENTIAL, SUM_MOMENTUM_X, SUM_MOMENTUM_Y, SUM_MASS, SUM_PAIRS,
       SUM_VERTICAL_KINETIC, MAX_DEVIATION, MAX_NEIGHBOURS, SUM_COUNT_ };

static void particle_block(const khsph_system *s, size_t i0, size_t i1, unsigned want,
                           double *q)
{
    const khsph__parts *A = &s->a;
    for (size_t i = i0; i < i1; i++) {
        if (want & 1u << SUM_KINETIC)
            q[SUM_KINETIC] += 0.5 * A->m[i] * (A->vx[i] * A->vx[i] + A->vy[i] * A->vy[i]);
        if (want & 1u << SUM_POTENTIAL)
            q[SUM_POTENTIAL] += A->m[i] * s->g * A->y[i];
        if (want & 1u << SUM_MOMENTUM_X)
            q[SUM_MOMENTUM_X] += A->m[i] * A->vx[i];
        if (want & 1u << SUM_MOMENTUM_Y)
            q[SUM_MOMENTUM_Y] += A->m[i] * A->vy[i];
        if (want & 1u << SUM_MASS)
            q[SUM_MASS] += A->m[i];
        if (want & 1u << SUM_PAIRS)
            q[SUM_PAIRS] += s->nnb[i];
        if (want & 1u << SUM_VERTICAL_KINETIC)
            q[SUM_VERTICAL_KINETIC] += 0.5 * A->m[i] * A->vy[i] * A->vy[i];
        if (want & 1u << MAX_DEVIATION) {
            const double rho0 = khsph__rest_density(s, A->phase[i]);
            q[MAX_DEVIATION] = fmax(q[MAX_DEVIATION], fabs(A->rho[i] / rho0 - 1.0));
        }
        if (want & 1u << MAX_NEIGHBOURS)
            q[MAX_NEIGHBOURS] = fmax(q[MAX_NEIGHBOURS], (double)s->nnb[i]);
    }
}

/* The handle's sums in one parallel pass over the blocks: the particle sums
 * in `want` into q (SUM_COUNT_ values) and, with h, the heavy volume's block
 * sums into hs (heavy_width(h) values) and the first-mode terms into tr, ti
 * (n values each).  part: room for `room` doubles for the blocks' partials,
 * or NULL.  KHSPH_ERR_NOMEM when the partials cannot be allocated. */
static int handle_sums(const khsph_system *s, unsigned want, const heavy_spec *h, double *q,
                       double *hs, double *tr, double *ti, double *part, size_t room)
{
    const size_t n = s->n, bs = block_size(n), nb = (n + bs - 1) / bs;
    const size_t w = SUM_COUNT_ + (h ? heavy_width(h) : 0);
    double *buf = nb * w <= room ? part : malloc(nb * w * sizeof *buf);
    if (!buf)
        return KHSPH_ERR_NOMEM;
    memset(buf, 0, nb * w * sizeof *buf);
    const int nth = (int)s->param[KHSPH_P_THREADS];
    (void)nth;
#pragma omp parallel for schedule(static, 1) num_threads(nth)
    for (size_t b = 0; b < nb; b++) {
        const size_t i0 = b * bs, i1 = i0 + bs < n ? i0 + bs : n;
        if (want)
            particle_block(s, i0, i1, want, buf + b * w);
        if (h)
            heavy_block(i0, i1, s->a.x, s->a.phase, s->a.psi, NULL, 0.0, h,
                        buf + b * w + SUM_COUNT_, tr, ti);
    }
    reduce_blocks(buf, nb, w, 0, SUM_COUNT_, MAX_DEVIATION, MAX_NEIGHBOURS + 1, q);
    if (h)
        reduce_blocks(buf, nb, w, SUM_COUNT_, w, 0, 0, hs);
    if (buf != part)
        free(buf);
    return KHSPH_OK;
}

int khsph__sample_diags(khsph_system *s, double *v)
{
    heavy_spec h = {.k = 2.0 * KHSPH__PI / s->L}; /* the modes' sums, then the columns' */
    roughness_modes((int)lround(s->L / s->dx), &h);
    roughness_band(&h, s->n, s->a.y, s->a.phase, s->a.psi, NULL, s->L, s->H,
                   s->param[KHSPH_P_ROUGHNESS_BAND]);
    interface_columns(s->L, s->L * s->H / (double)s->n, 2.0 * s->dx, &h);
    const unsigned want = 1u << SUM_KINETIC | 1u << SUM_POTENTIAL | 1u << SUM_MOMENTUM_X |
                          1u << SUM_VERTICAL_KINETIC | 1u << MAX_DEVIATION |
                          1u << MAX_NEIGHBOURS;
    double q[SUM_COUNT_], *hs = malloc(heavy_width(&h) * sizeof *hs);
    /* between steps the step's scratch arrays are free: the first-mode terms
     * in pterm and gx, the blocks' partials in gy */
    int rc = hs ? handle_sums(s, want, &h, q, hs, s->pterm, s->gx, s->gy, s->n)
                : KHSPH_ERR_NOMEM;
    if (rc == KHSPH_OK) {
        /* the first mode summed in particle order, as khsph__heavy_mode */
        double re = 0.0, im = 0.0;
        for (size_t i = 0; i < s->n; i++) {
            if (s->a.phase[i] != 2)
                continue;
            re += s->pterm[i];
            im -= s->gx[i];
        }
        v[KHSPH_DIAG_AMPLITUDE] = first_mode_amplitude(re, im, s->L);
        v[KHSPH_DIAG_ROUGHNESS] = modes_roughness(hs, h.nm, s->L);
        v[KHSPH_DIAG_AMPLITUDE_HALFHEIGHT] = columns_halfheight(hs + 2 * h.nm, h.ncol, h.colw);
        v[KHSPH_DIAG_KINETIC_ENERGY] = q[SUM_KINETIC];
        v[KHSPH_DIAG_VERTICAL_KINETIC_ENERGY] = q[SUM_VERTICAL_KINETIC];
        v[KHSPH_DIAG_POTENTIAL_ENERGY] = q[SUM_POTENTIAL];
        v[KHSPH_DIAG_MOMENTUM_X] = q[SUM_MOMENTUM_X];
        v[KHSPH_DIAG_DENSITY_DEVIATION] = q[MAX_DEVIATION];
        v[KHSPH_DIAG_MAX_NEIGHBOURS] = q[MAX_NEIGHBOURS];
        v[KHSPH_DIAG_WALL_REFLECTIONS] = s->reflections;
    }
    free(hs);
    return rc ? khsph__fail(s, rc, "out of memory for the sampled sums") : KHSPH_OK;
}

static int mixing(const khsph_system *s, double *value)
{
    double *vol = volumes(s);
    if (!vol)
        return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for particle volumes");
    int rc = khsph_mixing_thickness_of(s->n, s->a.y, s->a.phase, vol, s->L, s->H, s->dx, value);
    free(vol);
    return rc == KHSPH_ERR_NOMEM ? khsph__fail(s, rc, "out of memory for the mixing thickness")
                                 : rc;
}

static int dye_measure(const khsph_system *s, khsph_diag d, double *value)
{
    if (s->param[KHSPH_P_DYE] == 0.0)
        return khsph__fail(s, KHSPH_ERR_NODATA, "no dye: %s needs a system set up with dye = 1",
                           diag_names[d]);
    double *vol = volumes(s);
    if (!vol)
        return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for particle volumes");
    int rc = d == KHSPH_DIAG_DYE_AMPLITUDE
                 ? khsph_dye_amplitude_of(s->n, s->a.x, s->a.dye, vol, s->L, s->H, value)
                 : khsph_dye_mixing_thickness_of(s->n, s->a.y, s->a.dye, vol, s->L, s->H, s->dx,
                                                 value);
    free(vol);
    return rc == KHSPH_ERR_NOMEM ? khsph__fail(s, rc, "out of memory for the dye's measure") : rc;
}

KHSPH_API int khsph_get_diag(const khsph_system *s, khsph_diag d, double *value)
{
    if (!s || !value)
        return KHSPH_ERR_NULL_ARG;
    if ((int)d < 0 || d >= KHSPH_DIAG_COUNT_)
        return khsph__fail(s, KHSPH_ERR_PARAM, "unknown diagnostic %d", (int)d);
    if (!s->have_particles)
        return khsph__fail(s, KHSPH_ERR_STAGE, "no particles yet: diagnostics need a set-up");
    static const int sum_of[KHSPH_DIAG_COUNT_] = {
        [KHSPH_DIAG_KINETIC_ENERGY] = 1 + SUM_KINETIC,
        [KHSPH_DIAG_VERTICAL_KINETIC_ENERGY] = 1 + SUM_VERTICAL_KINETIC,
        [KHSPH_DIAG_POTENTIAL_ENERGY] = 1 + SUM_POTENTIAL,
        [KHSPH_DIAG_MOMENTUM_X] = 1 + SUM_MOMENTUM_X,
        [KHSPH_DIAG_MOMENTUM_Y] = 1 + SUM_MOMENTUM_Y,
        [KHSPH_DIAG_MASS] = 1 + SUM_MASS,
        [KHSPH_DIAG_PAIRS] = 1 + SUM_PAIRS,
        [KHSPH_DIAG_DENSITY_DEVIATION] = 1 + MAX_DEVIATION,
        [KHSPH_DIAG_MAX_NEIGHBOURS] = 1 + MAX_NEIGHBOURS,
    }; /* 1 + the particle sum that gives a diagnostic, 0 for the others */
    double sum = 0.0;
    switch (d) {
    case KHSPH_DIAG_AMPLITUDE:
        return amplitudes(s, value, NULL);
    case KHSPH_DIAG_AMPLITUDE_HALFHEIGHT:
        return amplitudes(s, NULL, value);
    case KHSPH_DIAG_ROUGHNESS:
        return roughness(s, value);
    case KHSPH_DIAG_MIXING_THICKNESS:
        return mixing(s, value);
    case KHSPH_DIAG_DYE_AMPLITUDE:
    case KHSPH_DIAG_DYE_MIXING_THICKNESS:
        return dye_measure(s, d, value);
    case KHSPH_DIAG_WALL_REFLECTIONS:
        sum = s->reflections;
        break;
    default: {
        double q[SUM_COUNT_];
        const int j = sum_of[d] - 1;
        if (j < 0)
            return KHSPH_ERR_PARAM;
        if (handle_sums(s, 1u << j, NULL, q, NULL, NULL, NULL, NULL, 0) != KHSPH_OK)
            return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for the particle sums");
        sum = q[j];
    }
    }
    *value = sum;
    return KHSPH_OK;
}
