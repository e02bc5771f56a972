/* forces.c -- the particle-pair passes of a step:
 *   density     psi_i = sum_j W_ij                          (eq. 3, 7)
 *   colour      grad C_i = sum_j (C_j - C_i)/psibar grad W   (eq. 14), normals (eq. 13)
 *   curvature   kappa_i = sum_j n_ij . grad W / psibar       (eq. 15)
 *   forces      pressure + artificial viscosity + gravity + CSF (eq. 8-12)
 *   xsph        v*_i = v_i + eps sum_j (v_j - v_i) W_ij / psibar (eq. 19)
 *
 * Every pass is a gather over particles i: each writes only its own values,
 * so the result does not depend on the thread count.  The density pass walks
 * the 3x3 cells around i's cell, records the neighbours within the support
 * with their r^2, then turns r^2 into W and F in a branch-free loop over the
 * recorded neighbours (SIMD; one instance per kernel, so no switch or function
 * pointer runs per particle pair); the other passes read that list.  The
 * colour and curvature passes visit only particles near the interface, where
 * their sums can be non-zero.  The force pass is compiled once per
 * combination of active terms.
 *
 * Walls: free-slip walls at y = 0 and y = H are mirrored ghost particles.  For
 * a particle in the bottom (top) row of cells, the row below (above) is the
 * mirror image of its own row: y' = -y (2H - y), vy' = -vy, n_y' = -n_y, same
 * density and colour.  The ghost pressure carries the hydrostatic increment
 * rho g (y - y'), applied to the wall-normal (y) force only, so a resting
 * stratified fluid stays at rest next to the wall and the walls exert no net
 * tangential force (x-momentum is conserved to round-off).  Mirroring is data
 * per cell pair (a sign, an offset and a 0/1 flag), not a branch per pair.
 * Periodicity in x: a shift of +-L per wrapped cell pair.
 */
#include "kernel.h"

#include <math.h>

/* The neighbour list.  The density pass walks the 3 x 3 cells around each
 * particle once per step and records, for every neighbour image within the
 * support, j << 4 | image code, W and F = (dW/dr)/r (20 bytes a pair); the
 * later passes of the step read that list instead of searching again, and
 * recompute r_i - r_j' from the cell-sorted positions with the same
 * arithmetic as the search, so bit for bit the same vector.  Particle i's
 * entries are [i*cap, i*cap + nnb[i]).  A particle whose 3 x 3 cells have no
 * periodic or mirror image (plain[i] = 1, set by the search) takes a loop
 * without the image lookups: x + 0 and 1 y + 0 are exact, so the same bits. */
#define KHSPH__LIST_IF(s, P, ACTIVE, INIT, PAIR, FINISH, IDLE)                      \
    do {                                                                            \
        const int n_ = (int)(s)->n, cap_ = (s)->nbcap;                              \
        const int nth_ = (int)(s)->param[KHSPH_P_THREADS];                          \
        const int32_t *nbj_ = (s)->nbj, *nnb_ = (s)->nnb;                           \
        const double *nbw_ = (s)->nbw, *nbf_ = (s)->nbf;                            \
        const double *px_ = (P)->x, *py_ = (P)->y;                                  \
        const khsph__images *im_ = &(s)->img;                                       \
        const double *plain_ = (s)->plain;                                          \
        (void)nth_;                                                                 \
        _Pragma("omp parallel for schedule(static) num_threads(nth_)")              \
        for (int i = 0; i < n_; i++) {                                              \
            if (!(ACTIVE)) {                                                        \
                IDLE;                                                               \
                continue;                                                           \
            }                                                                       \
            const size_t o_ = (size_t)i * (size_t)cap_;                             \
            const int c_ = nnb_[i];                                                 \
            const double xi_ = px_[i], yi_ = py_[i];                                \
            INIT;                                                                   \
            if (plain_[i] != 0.0) { /* no periodic or mirror image: all codes 0 */  \
                for (int k_ = 0; k_ < c_; k_++) {                                   \
                    const int j = nbj_[o_ + k_] >> 4;                               \
                    const double ys = 1.0, mir = 0.0;                               \
                    const double rx = xi_ - px_[j], ry = yi_ - py_[j];              \
                    const double w = nbw_[o_ + k_], f = nbf_[o_ + k_];              \
                    (void)ys, (void)mir, (void)w, (void)f, (void)rx, (void)ry;      \
                    PAIR;                                                           \
                }                                                                   \
            } else {                                                                \
                for (int k_ = 0; k_ < c_; k_++) {                                   \
                    const int32_t e_ = nbj_[o_ + k_];                               \
                    const int j = e_ >> 4, code_ = e_ & 15;                         \
                    const double ys = im_->ys[code_], mir = im_->mir[code_];        \
                    const double rx = xi_ - (px_[j] + im_->sx[code_]);              \
                    const double ry = yi_ - (ys * py_[j] + im_->yo[code_]);         \
                    const double w = nbw_[o_ + k_], f = nbf_[o_ + k_];              \
                    (void)ys, (void)mir, (void)w, (void)f, (void)rx, (void)ry;      \
                    PAIR;                                                           \
                }                                                                   \
            }                                                                       \
            FINISH;                                                                 \
        }                                                                           \
    } while (0)
#define KHSPH__LIST(s, P, INIT, PAIR, FINISH) KHSPH__LIST_IF(s, P, 1, INIT, PAIR, FINISH, (void)0)

#if defined(__GNUC__)
#define KHSPH__INLINE static inline __attribute__((always_inline))
#else
#define KHSPH__INLINE static inline
#endif

/* W and F over a particle's neighbours, from r^2 stored in w; the loop has no
 * branch (the kernel type is a constant here), so it runs in SIMD lanes. */
KHSPH__INLINE void kernel_eval(const int type, const double norm, const double ih,
                               double *restrict w, double *restrict f, const int m)
{
    const double ih2 = ih * ih;
#pragma omp simd
    for (int k = 0; k < m; k++) {
        const double q = sqrt(w[k]) * ih;
        w[k] = khsph__w(type, norm, q);
        f[k] = khsph__f(type, norm, ih2, q);
    }
}

/* One out-of-line instance per kernel.  On x86-64 with GCC each is also
 * compiled for AVX2 and the loader picks the version the CPU runs (four lanes
 * instead of SSE2's two).  The lanes do the same correctly rounded operations
 * in the same order (no FMA: AVX2 does not imply it, and C11 mode does not
 * contract), so both versions give the same bits. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(KHSPH_NO_CLONES)
#define KHSPH__CLONES __attribute__((target_clones("avx2", "default"), noinline))
#elif defined(__GNUC__)
#define KHSPH__CLONES __attribute__((noinline))
#else
#define KHSPH__CLONES
#endif
KHSPH__CLONES static void kernel_eval_quintic(double norm, double ih, double *restrict w,
                                              double *restrict f, int m)
{
    kernel_eval(KHSPH_KERNEL_QUINTIC, norm, ih, w, f, m);
}
KHSPH__CLONES static void kernel_eval_wendland2(double norm, double ih, double *restrict w,
                                                double *restrict f, int m)
{
    kernel_eval(KHSPH_KERNEL_WENDLAND2, norm, ih, w, f, m);
}

/* ---- the candidate walk in AVX2 ----
 * The scalar walk below branches on every candidate (accepted about one time
 * in three, at random, so the branch mispredicts often) and stores each
 * accepted neighbour on its own.  This walk tests four candidates at a time
 * and stores the accepted ones, packed in order, with one vector store per
 * field: the lanes' mask picks a permutation from the tables below.  It does
 * the same correctly rounded operations in the same order as the scalar walk
 * and keeps the candidates' order, so the list it writes is the same, bit for
 * bit.  Two particles of a cell are walked together, so each candidate's
 * coordinates are loaded once for both.  The three cells of a stencil row are
 * contiguous in cell order and walked as one range when they share an image
 * (the interior).  Lanes beyond a range read the arrays' padding (KHSPH__PAD)
 * and are masked off; stores stay within the particle's cap entries, the last
 * few go lane by lane.  GCC on x86-64 only, chosen at run time where the CPU
 * has AVX2; -DKHSPH_NO_CLONES turns it off with the kernel loop's clones. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(KHSPH_NO_CLONES)
#define KHSPH__AVX2_WALK 1
#include <immintrin.h>

/* A contiguous range of candidate particles [j0, j1) with one image. */
typedef struct khsph__range {
    int j0, j1;
    double sx, ys, yo;
    int32_t code;
} khsph__range;

/* perm4[m]: the set lanes of the 4-bit mask m in increasing order (then 0);
 * perm8[m]: the same lanes as pairs of 32-bit halves, for doubles. */
static const int32_t walk_perm4[16][4] = {
    {0, 0, 0, 0}, {0, 0, 0, 0}, {1, 0, 0, 0}, {0, 1, 0, 0}, {2, 0, 0, 0}, {0, 2, 0, 0},
    {1, 2, 0, 0}, {0, 1, 2, 0}, {3, 0, 0, 0}, {0, 3, 0, 0}, {1, 3, 0, 0}, {0, 1, 3, 0},
    {2, 3, 0, 0}, {0, 2, 3, 0}, {1, 2, 3, 0}, {0, 1, 2, 3}};
static const int32_t walk_perm8[16][8] = {
    {0, 1, 0, 1, 0, 1, 0, 1}, {0, 1, 0, 1, 0, 1, 0, 1}, {2, 3, 0, 1, 0, 1, 0, 1},
    {0, 1, 2, 3, 0, 1, 0, 1}, {4, 5, 0, 1, 0, 1, 0, 1}, {0, 1, 4, 5, 0, 1, 0, 1},
    {2, 3, 4, 5, 0, 1, 0, 1}, {0, 1, 2, 3, 4, 5, 0, 1}, {6, 7, 0, 1, 0, 1, 0, 1},
    {0, 1, 6, 7, 0, 1, 0, 1}, {2, 3, 6, 7, 0, 1, 0, 1}, {0, 1, 2, 3, 6, 7, 0, 1},
    {4, 5, 6, 7, 0, 1, 0, 1}, {0, 1, 4, 5, 6, 7, 0, 1}, {2, 3, 4, 5, 6, 7, 0, 1},
    {0, 1, 2, 3, 4, 5, 6, 7}};

/* Store the accepted lanes (mask m) of the candidates j .. j+3 with their r^2
 * at entry cnt of a particle's list of cap entries; returns the new count. */
__attribute__((target("avx2,popcnt"), always_inline)) static inline int
walk_store(int m, int j, __m128i vcode, __m256d r2, int32_t *restrict nbj, double *restrict nbw,
           int cnt, int cap)
{
    const __m128i lanes = _mm_loadu_si128((const __m128i *)walk_perm4[m]);
    const __m128i codes =
        _mm_or_si128(_mm_slli_epi32(_mm_add_epi32(_mm_set1_epi32(j), lanes), 4), vcode);
    const __m256d packed = _mm256_castsi256_pd(_mm256_permutevar8x32_epi32(
        _mm256_castpd_si256(r2), _mm256_loadu_si256((const __m256i *)walk_perm8[m])));
    const int got = _mm_popcnt_u32((unsigned)m);
    if (cnt + 4 <= cap) {
        _mm_storeu_si128((__m128i *)(nbj + cnt), codes);
        _mm256_storeu_pd(nbw + cnt, packed);
    } else { /* near the end of the particle's room */
        int32_t cs[4];
        double ws[4];
        _mm_storeu_si128((__m128i *)cs, codes);
        _mm256_storeu_pd(ws, packed);
        for (int k = 0; k < got && cnt + k < cap; k++)
            nbj[cnt + k] = cs[k], nbw[cnt + k] = ws[k];
    }
    return cnt + got;
}

/* r^2 of the candidates j .. j+3 (image vsx, vys, vyo) from (xi, yi), as the
 * scalar walk computes it. */
__attribute__((target("avx2"), always_inline)) static inline __m256d
walk_r2(__m256d vxi, __m256d vyi, __m256d xj, __m256d yj, __m256d vsx, __m256d vys, __m256d vyo)
{
    const __m256d rx = _mm256_sub_pd(vxi, _mm256_add_pd(xj, vsx));
    const __m256d ry = _mm256_sub_pd(vyi, _mm256_add_pd(_mm256_mul_pd(vys, yj), vyo));
    return _mm256_add_pd(_mm256_mul_pd(rx, rx), _mm256_mul_pd(ry, ry));
}

/* The walk for particles a and b of one cell at once (their candidates are
 * the same): each candidate's coordinates are loaded once for both.  Returns
 * a's count, b's in *cnt_b. */
__attribute__((target("avx2,popcnt"), noinline)) static int
walk_avx2(const khsph__range *rg, int nr, const double *x, const double *y, int a, int b,
          double sup2, int32_t *restrict nbj, double *restrict nbw, int cap, int *cnt_b)
{
    const __m256d vxa = _mm256_set1_pd(x[a]), vya = _mm256_set1_pd(y[a]);
    const __m256d vxb = _mm256_set1_pd(x[b]), vyb = _mm256_set1_pd(y[b]);
    const __m256d vs2 = _mm256_set1_pd(sup2);
    const size_t oa = (size_t)a * (size_t)cap, ob = (size_t)b * (size_t)cap;
    int ca = 0, cb = 0;
    for (int r = 0; r < nr; r++) {
        const __m256d vsx = _mm256_set1_pd(rg[r].sx), vys = _mm256_set1_pd(rg[r].ys);
        const __m256d vyo = _mm256_set1_pd(rg[r].yo);
        const __m128i vcode = _mm_set1_epi32(rg[r].code);
        const int j1 = rg[r].j1;
        for (int j = rg[r].j0; j < j1; j += 4) {
            const __m256d xj = _mm256_loadu_pd(x + j), yj = _mm256_loadu_pd(y + j);
            const __m256d r2a = walk_r2(vxa, vya, xj, yj, vsx, vys, vyo);
            const __m256d r2b = walk_r2(vxb, vyb, xj, yj, vsx, vys, vyo);
            const int tail = j1 - j < 4 ? (1 << (j1 - j)) - 1 : 15;
            const int ma = _mm256_movemask_pd(_mm256_cmp_pd(r2a, vs2, _CMP_LT_OQ)) & tail;
            const int mb = _mm256_movemask_pd(_mm256_cmp_pd(r2b, vs2, _CMP_LT_OQ)) & tail;
            ca = walk_store(ma, j, vcode, r2a, nbj + oa, nbw + oa, ca, cap);
            cb = walk_store(mb, j, vcode, r2b, nbj + ob, nbw + ob, cb, cap);
        }
    }
    *cnt_b = cb;
    return ca;
}

/* The 3 x 3 cells as at most 9 ranges of particles, cells of one row merged
 * where they are consecutive and share an image. */
static int walk_ranges(const khsph__cells *C, const khsph__nref nb[9], khsph__range rg[9])
{
    int nr = 0;
    for (int k = 0; k < 9; k++) {
        const int j0 = C->start[nb[k].cell], j1 = C->start[nb[k].cell + 1];
        if (nr > 0 && k % 3 != 0 && nb[k].cell == nb[k - 1].cell + 1 &&
            nb[k].code == nb[k - 1].code) {
            rg[nr - 1].j1 = j1;
            continue;
        }
        rg[nr++] = (khsph__range){j0, j1, nb[k].sx, nb[k].ys, nb[k].yo, nb[k].code};
    }
    return nr;
}
#else
#define KHSPH__AVX2_WALK 0
#endif

/* ---- density and the neighbour list ----
 * Compiled once per kernel type.  Returns the largest neighbour count; the
 * list holds only the first cap entries of a particle, so the caller grows
 * the list and runs the pass again when that count exceeds cap. */
KHSPH__INLINE int density_impl(khsph_system *s, khsph__parts *P, const int type, const int avx2)
{
    const khsph__cells *C = &s->cells;
    const int ncell = C->ncx * C->ncy, cap = s->nbcap;
    const double L = s->L, H = s->H, sup2 = s->kern.support * s->kern.support;
    const double ih = s->kern.inv_h, norm = s->kern.norm;
    const int nth = (int)s->param[KHSPH_P_THREADS];
    const double *x = P->x, *y = P->y;
    double *psi = P->psi, *nbw = s->nbw, *nbf = s->nbf, *plain = s->plain;
    int32_t *nnb = s->nnb, *nbj = s->nbj;
    int most = 0;
    (void)nth;
#pragma omp parallel for schedule(static) num_threads(nth) reduction(max : most)
    for (int cell = 0; cell < ncell; cell++) {
        khsph__nref nb[9];
        khsph__neighbour_cells(C, L, H, cell, nb);
        const int cx = cell % C->ncx, cy = cell / C->ncx;
        const double interior = cx >= 1 && cx <= C->ncx - 2 && cy >= 1 && cy <= C->ncy - 2;
#if KHSPH__AVX2_WALK
        khsph__range rg[9];
        const int nr = avx2 ? walk_ranges(C, nb, rg) : 0;
#endif
        const int iend = C->start[cell + 1];
        int next = -1; /* the count of particle i, walked with i - 1 */
        (void)next;
        for (int i = C->start[cell]; i < iend; i++) {
            const double xi = x[i], yi = y[i];
            const size_t o = (size_t)i * (size_t)cap;
            plain[i] = interior;
            int cnt = 0;
#if KHSPH__AVX2_WALK
            if (avx2) { /* particles two by two; an odd last one with itself */
                if (next >= 0)
                    cnt = next, next = -1;
                else if (i + 1 < iend)
                    cnt = walk_avx2(rg, nr, x, y, i, i + 1, sup2, nbj, nbw, cap, &next);
                else
                    cnt = walk_avx2(rg, nr, x, y, i, i, sup2, nbj, nbw, cap, &next), next = -1;
            } else
#endif
            for (int k = 0; k < 9; k++) {
                const double sx = nb[k].sx, ys = nb[k].ys, yo = nb[k].yo;
                const int32_t code = nb[k].code;
                const int j1 = C->start[nb[k].cell + 1];
                for (int j = C->start[nb[k].cell]; j < j1; j++) {
                    const double rx = xi - (x[j] + sx), ry = yi - (ys * y[j] + yo);
                    const double r2 = rx * rx + ry * ry;
                    if (r2 >= sup2)
                        continue;
                    if (cnt < cap) {
                        nbj[o + cnt] = (int32_t)j << 4 | code;
                        nbw[o + cnt] = r2;
                    }
                    cnt++;
                }
            }
            const int m = cnt < cap ? cnt : cap;
            double *wo = nbw + o, *fo = nbf + o;
            if (type == KHSPH_KERNEL_QUINTIC)
                kernel_eval_quintic(norm, ih, wo, fo, m);
            else
                kernel_eval_wendland2(norm, ih, wo, fo, m);
            double sum = 0.0;
            for (int k = 0; k < m; k++)
                sum += wo[k];
            psi[i] = sum;
            nnb[i] = cnt;
            most = cnt > most ? cnt : most;
        }
    }
    return most;
}

int khsph__simd_walk_available(void)
{
#if KHSPH__AVX2_WALK
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
#else
    return 0;
#endif
}

int khsph__pass_density(khsph_system *s, khsph__parts *P)
{
    const int avx2 = !s->scalar_walk && khsph__simd_walk_available();
    for (;;) {
        int most = s->kern.type == KHSPH_KERNEL_QUINTIC
                       ? density_impl(s, P, KHSPH_KERNEL_QUINTIC, avx2)
                       : density_impl(s, P, KHSPH_KERNEL_WENDLAND2, avx2);
        if (most <= s->nbcap)
            return KHSPH_OK;
        /* particles clumped beyond the list's room: grow it and search again */
        int rc = khsph__grow_neighbours(s, most + most / 4 + 8);
        if (rc != KHSPH_OK)
            return rc;
    }
}

/* p from eq. 17; the pair force's term is (p - p_ref(y)) / psi^2, p_ref the
 * hydrostatic reference (0 without one: p - 0 is p, bit for bit) */
void khsph__eos(khsph_system *s, khsph__parts *P)
{
    const double c2 = s->c * s->c, p0 = s->p0, r1 = s->rho1, dr = s->rho2 - s->rho1;
    const double rs = khsph__reference_density(s) * s->g, H = s->H;
    const int n = (int)s->n, nth = (int)s->param[KHSPH_P_THREADS];
    (void)nth;
#pragma omp parallel for schedule(static) num_threads(nth)
    for (int i = 0; i < n; i++) {
        double rho = P->m[i] * P->psi[i];
        double p = p0 + c2 * (rho - (r1 + dr * P->colour[i]));
        P->rho[i] = rho;
        P->p[i] = p;
        s->pterm[i] = (p - rs * (H - P->y[i])) / (P->psi[i] * P->psi[i]);
    }
}

/* Mark the particles whose 3 x 3 cell block holds more than one colour value:
 * only they can have a neighbour of another colour.  Elsewhere every term
 * (C_j - C_i) of the colour gradient is exactly 0, so skipping them changes
 * no result, and the interface passes cost in proportion to the interface. */
static void mark_interface(khsph_system *s, const khsph__parts *P)
{
    const khsph__cells *C = &s->cells;
    const int ncell = C->ncx * C->ncy, nth = (int)s->param[KHSPH_P_THREADS];
    const double *col = P->colour;
    double *lo = C->lo, *hi = C->hi, *mixed = s->mixed;
    (void)nth;
#pragma omp parallel num_threads(nth)
    {
#pragma omp for schedule(static)
        for (int cell = 0; cell < ncell; cell++) {
            double a = HUGE_VAL, b = -HUGE_VAL;
            for (int i = C->start[cell]; i < C->start[cell + 1]; i++) {
                a = col[i] < a ? col[i] : a;
                b = col[i] > b ? col[i] : b;
            }
            lo[cell] = a;
            hi[cell] = b;
        }
#pragma omp for schedule(static)
        for (int cell = 0; cell < ncell; cell++) {
            khsph__nref nb[9];
            khsph__neighbour_cells(C, s->L, s->H, cell, nb);
            double a = HUGE_VAL, b = -HUGE_VAL;
            for (int k = 0; k < 9; k++) {
                a = lo[nb[k].cell] < a ? lo[nb[k].cell] : a;
                b = hi[nb[k].cell] > b ? hi[nb[k].cell] : b;
            }
            const double m = a < b ? 1.0 : 0.0;
            for (int i = C->start[cell]; i < C->start[cell + 1]; i++)
                mixed[i] = m;
        }
    }
}

/* ---- colour gradient and normals ---- */
void khsph__pass_colour(khsph_system *s, khsph__parts *P)
{
    const double thr = s->param[KHSPH_P_NORMAL_THRESHOLD] * s->kern.inv_h;
    const double *psi = P->psi, *col = P->colour, *mixed = s->mixed;
    double *gx = s->gx, *gy = s->gy, *nxn = s->nxn, *nyn = s->nyn, *nrel = s->nrel;
    mark_interface(s, P);
    KHSPH__LIST_IF(
        s, P, mixed[i] > 0.0,
        double sx_ = 0.0; double sy_ = 0.0; const double ci = col[i]; const double pi = psi[i],
        {
            double c = (col[j] - ci) * 2.0 / (pi + psi[j]) * f;
            sx_ += c * rx;
            sy_ += c * ry;
        },
        {
            gx[i] = sx_;
            gy[i] = sy_;
            double g = sqrt(sx_ * sx_ + sy_ * sy_);
            int ok = g > thr;
            nrel[i] = ok ? 1.0 : 0.0;
            nxn[i] = ok ? sx_ / g : 0.0;
            nyn[i] = ok ? sy_ / g : 0.0;
        },
        gx[i] = gy[i] = nxn[i] = nyn[i] = nrel[i] = 0.0);
}

/* ---- curvature ----
 * kappa_i = -div n at i from neighbours with reliable normals, renormalised by
 * the kernel sum over those neighbours (Morris 2000), so that the partial
 * support near the edge of the interface band does not bias the estimate.
 * Particles with unreliable normals get kappa = 0 and no surface force, and
 * their neighbours are not visited. */
void khsph__pass_curvature(khsph_system *s, khsph__parts *P)
{
    const double *psi = P->psi, *nxn = s->nxn, *nyn = s->nyn, *nrel = s->nrel;
    double *kappa = s->kappa;
    KHSPH__LIST_IF(
        s, P, nrel[i] > 0.0, double num = 0.0; double den = 0.0; const double nxi = nxn[i];
        const double nyi = nyn[i]; const double pi = psi[i],
        {
            double vj = nrel[j] * 2.0 / (pi + psi[j]);
            double dot = (nxi - nxn[j]) * rx + (nyi - ys * nyn[j]) * ry;
            num += vj * dot * f;
            den += vj * w;
        },
        kappa[i] = den > 0.0 ? num / den : 0.0, kappa[i] = 0.0);
}

/* ---- momentum (eq. 9) ----
 * a_i = g + F_sigma_i/m_i - (1/m_i) sum_j [(p_i/psi_i^2 + p_j/psi_j^2) + Pi_ij] grad_i W_ij
 * (with the light hydrostatic reference p - p_ref(y) for p, and g (1 - rho_light/rho_i)
 * for g: khsph.h, khsph_hydrostatic_reference)
 * Pi_ij = -8 mu_ij (v_ij . r_ij) / (psi_i psi_j (r_ij^2 + eps h^2)),
 * mu_ij harmonic mean of mu = alpha h c rho / 8, eps = 1e-4 as in the paper.
 * F_sigma_i = sigma kappa_i grad C_i / psi_i (force per particle from the
 * force per volume of eq. 12).  The viscous term is compiled out when
 * alpha = 0, the surface force when sigma = 0 (its two passes are skipped
 * too) and the ghosts' hydrostatic term when g = 0. */
KHSPH__INLINE void forces_impl(khsph_system *s, khsph__parts *P, const int visc,
                               const int tension, const int grav)
{
    const double h = s->kern.h, eps_h2 = 1e-4 * h * h;
    const double ahc = s->param[KHSPH_P_ALPHA] * h * s->c; /* 8 mu / rho */
    const double g = s->g, sigma = s->sigma;
    /* the hydrostatic reference: rho_light g, 0 without one (khsph.h) */
    const double rl = khsph__reference_density(s), rs = rl * g;
    const double *psi = P->psi, *rho = P->rho, *vx = P->vx, *vy = P->vy, *pt = s->pterm;
    const double *y = P->y, *m = P->m, *kappa = s->kappa, *gx = s->gx, *gy = s->gy;
    double *ax = P->ax, *ay = P->ay;
    KHSPH__LIST(
        s, P, double fx = 0.0; double fy = 0.0; const double pti = pt[i]; const double vxi = vx[i];
        const double vyi = vy[i]; const double rhoi = rho[i]; const double psii = psi[i];
        const double yi = y[i],
        {
            double pij = pti + pt[j];
            /* hydrostatic increment of a ghost's pressure, rho g (y_j - y_j'),
             * with y_j' = y_i - ry; wall-normal only */
            double pe = 0.0;
            if (grav && mir != 0.0) /* ghosts only: a predictable branch saves a division a pair */
                pe = mir * (rho[j] - rl) * g * (y[j] - (yi - ry)) / (psi[j] * psi[j]);
            if (visc) {
                double vdotr = (vxi - vx[j]) * rx + (vyi - ys * vy[j]) * ry;
                /* 8 mu_ij v.r / (psi_i psi_j (r^2 + eps h^2)), one division */
                pij -= ahc * 2.0 * rhoi * rho[j] * vdotr /
                       ((rhoi + rho[j]) * psii * psi[j] * (rx * rx + ry * ry + eps_h2));
            }
            fx -= pij * f * rx;
            fy -= (pij + pe) * f * ry;
        },
        {
            double im = 1.0 / m[i];
            double axi = fx * im;
            double ayi = fy * im - g;
            if (rs > 0.0) /* the same for every particle: a predictable branch */
                ayi += rs / rhoi;
            if (tension) {
                double st = sigma * kappa[i] / (psii * m[i]);
                axi += st * gx[i];
                ayi += st * gy[i];
            }
            ax[i] = axi;
            ay[i] = ayi;
        });
}

/* One instance per combination of terms switched on, chosen once per pass. */
KHSPH__INLINE void forces_grav(khsph_system *s, khsph__parts *P, const int visc,
                               const int tension)
{
    if (s->g > 0.0)
        forces_impl(s, P, visc, tension, 1);
    else
        forces_impl(s, P, visc, tension, 0);
}

void khsph__pass_forces(khsph_system *s, khsph__parts *P)
{
    int visc = s->param[KHSPH_P_ALPHA] > 0.0, tension = s->sigma > 0.0;
    if (visc && tension)
        forces_grav(s, P, 1, 1);
    else if (visc)
        forces_grav(s, P, 1, 0);
    else if (tension)
        forces_grav(s, P, 0, 1);
    else
        forces_grav(s, P, 0, 0);
}

/* ---- XSPH ---- */
void khsph__pass_xsph(khsph_system *s, khsph__parts *P)
{
    const double eps = s->param[KHSPH_P_XSPH_EPSILON];
    const double *psi = P->psi, *vx = P->vx, *vy = P->vy;
    double *vxs = s->vxs, *vys = s->vys;
    KHSPH__LIST(
        s, P, double sx_ = 0.0; double sy_ = 0.0; const double vxi = vx[i]; const double vyi = vy[i];
        const double pi = psi[i],
        {
            double c = w * 2.0 / (pi + psi[j]);
            sx_ += c * (vx[j] - vxi);
            sy_ += c * (ys * vy[j] - vyi);
        },
        {
            vxs[i] = vxi + eps * sx_;
            vys[i] = vyi + eps * sy_;
        });
}
