/* forces.c -- the particle-pair passes of a step:
 *   density     psi_i = sum_j W_ij                          (eq. 3, 7)
 *   colour      grad C_i = sum_j (C_j - C_i)/psibar grad W   (eq. 14), normals (eq. 13)
 *   curvature   kappa_i = sum_j n_ij . grad W / psibar       (eq. 15)
 *   forces      pressure + viscosity + gravity + CSF (eq. 8-12)
 *   xsph        v*_i = v_i + eps sum_j (v_j - v_i) W_ij / psibar (eq. 19)
 *
 * Each pair of particles within the support is taken once: the density pass
 * walks, for each particle i, the half of its 3 x 3 cells that it owns (its
 * own cell's later particles, the east cell, the row above; the walls' mirror
 * rows of its own and the east cell) and records the neighbours with their
 * r^2, then turns r^2 into W and F in a branch-free loop (SIMD; one instance
 * per kernel, so no switch or function pointer runs per particle pair).  Every
 * pass then computes each recorded pair's terms once and adds them to both
 * particles, the even rows of cells in parallel and then the odd rows, each
 * row's cells in order by one thread (cells.c): the rows of a phase write to
 * disjoint particles, so each particle receives its terms in one fixed order
 * and the result does not depend on the thread count.  A real pair's vector terms are equal and
 * opposite to the bit, so momentum is conserved pair by pair.  The colour and
 * curvature passes visit only pairs at the interface, where their terms can
 * be non-zero.  The force pass is compiled once per combination of active
 * terms.
 *
 * Walls: free-slip walls at y = 0 and y = H are mirrored ghost particles.  For
 * a particle in the bottom (top) row of cells, the row below (above) is the
 * mirror image of its own row: y' = -y (2H - y), vy' = -vy, n_y' = -n_y, same
 * density and colour.  The ghost pressure carries the hydrostatic increment
 * rho g (y - y'), applied to the wall-normal (y) force only, so a resting
 * stratified fluid stays at rest next to the wall and the walls exert no net
 * tangential force (x-momentum is conserved to round-off).  A mirrored pair
 * {i, j'} and {j, i'} have the same distance, so it is stored once as well:
 * its x terms are opposite, its y terms alike, and a particle's pair with its
 * own ghost counts once.  Mirroring is data per cell pair (a sign, an offset
 * and a 0/1 flag), not a branch per pair.  Periodicity in x: a shift of +-L
 * per wrapped cell pair.
 */
#include "kernel.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The cells in four phases (cells.c): in each, the segments of rows that
 * touch disjoint particles run in parallel, each segment's cells in order by
 * one thread, so each particle receives its terms in an order that does not
 * depend on the thread count.  In the body: cell, and C_ the cell list.  The
 * statement after s (with i a particle's index) runs for every particle
 * before the phases, END's after them, in the same parallel region.  Which
 * thread takes a segment changes no bit: SPREAD 0 gives each thread one run
 * of consecutive segments (rows: the passes over every particle, whose
 * neighbours stay in the thread's cache), SPREAD 1 deals them out one at a
 * time (the interface passes, whose work lies in a few rows that one run
 * would leave to one thread). */
#define KHSPH__CELLS_IN_PHASES(s, cell, SPREAD, ...)                               \
    do {                                                                            \
        const khsph__cells *C_ = &(s)->cells;                                       \
        const int nth_ = (int)(s)->param[KHSPH_P_THREADS], n_ = (int)(s)->n;        \
        (void)nth_;                                                                 \
        _Pragma("omp parallel num_threads(nth_)") {                                 \
        _Pragma("omp for schedule(static)")                                         \
        for (int i = 0; i < n_; i++) {                                              \
            __VA_ARGS__;                                                            \
        }                                                                           \
        for (int p_ = 0; p_ < 4; p_++) {                                            \
            const int items_ = khsph__phase_items(C_, p_);                          \
            const int chunk_ = (SPREAD) ? 1 : (items_ + nth_ - 1) / nth_;           \
            _Pragma("omp for schedule(static, chunk_)")                          \
            for (int q_ = 0; q_ < items_; q_++) {                                   \
                int c0_, c1_;                                                       \
                khsph__phase_item(C_, p_, q_, &c0_, &c1_);                          \
                for (int cell = c0_; cell < c1_; cell++) {

#define KHSPH__PRAGMA(x) _Pragma(#x)
/* CLAUSE: clauses of the finishing loop (reductions; may be empty) */
#define KHSPH__CELLS_IN_PHASES_END(CLAUSE, ...)                                    \
                }                                                                   \
            }                                                                       \
        }                                                                           \
        KHSPH__PRAGMA(omp for schedule(static) nowait CLAUSE) /* the region's end waits */ \
        for (int i = 0; i < n_; i++) {                                              \
            __VA_ARGS__;                                                            \
        }                                                                           \
        }                                                                           \
    } while (0)

/* The half list.  Particle i owns entries [nboff[i], nboff[i] + nbn[i]): for each
 * pair it owns, j << 4 | image code, W and F = (dW/dr)/r (20 bytes a pair).
 *
 *   KHSPH__OWNERS(s, P, ACTIVE, SPREAD, ...every i's sums set...) { ...i's locals...
 *       KHSPH__OWNED_PAIRS({ ...the pair's terms... });
 *       ...i's locals into i's sums...
 *   } KHSPH__OWNERS_END(...every i's sums used...);
 *
 * sets every particle's sums, visits the owners i for which ACTIVE holds, in
 * the four phases of row segments, and each pair they own, then uses every
 * particle's sums, all in one parallel region (SPREAD: KHSPH__CELLS_IN_PHASES).
 * r_i - r_j' is recomputed from the cell-sorted positions by the arithmetic
 * of the walk (so bit for bit the vector whose W and F the list holds; a
 * pass that does not use it does not compute it; for an unimaged pair, code
 * 0, the body is compiled
 * without the image's shift, sign and offset, which leave x and y as they
 * are).  A pass adds i's terms to locals (a register each, where a store to
 * i's sum would wait for the previous one) and j's terms to j's sums, then
 * i's locals to its sums: the segments of one phase touch disjoint
 * particles, so the order of each particle's terms is fixed.  In the pair:
 * i, j, rx, ry, ys (the image's y sign: -1 for a ghost), mir (1 for a
 * ghost), self (a particle with its own ghost: add to i only), w, f. */
#define KHSPH__OWNERS(s, P, ACTIVE, SPREAD, ...)                                   \
    KHSPH__CELLS_IN_PHASES(s, cell_, SPREAD, __VA_ARGS__)                           \
    const int32_t *nbj_ = (s)->nbj;                                                 \
    const int64_t *off_ = (s)->nboff;                                               \
    const int *nbn_ = (s)->cells.cell_of;                                           \
    const double *nbw_ = (s)->nbw, *nbf_ = (s)->nbf;                                \
    const double *px_ = (P)->x, *py_ = (P)->y;                                      \
    const khsph__images *im_ = &(s)->img;                                           \
    for (int i = C_->start[cell_]; i < C_->start[cell_ + 1]; i++) {                 \
        if (!(ACTIVE))                                                              \
            continue;

#define KHSPH__OWNED_PAIRS(...)                                                    \
    do {                                                                            \
        const size_t o_ = (size_t)off_[i], e_ = o_ + (size_t)nbn_[i];               \
        const double xi_ = px_[i], yi_ = py_[i];                                    \
        for (size_t k_ = o_; k_ < e_; k_++) {                                       \
            const int32_t c_ = nbj_[k_];                                            \
            const int j = c_ >> 4, code_ = c_ & 15;                                 \
            const double w = nbw_[k_], f = nbf_[k_];                                \
            const int self = j == i;                                                \
            if (code_ == 0) { /* the image is j itself: the terms without it */     \
                const double ys = 1.0, mir = 0.0;                                   \
                const double rx = xi_ - px_[j], ry = yi_ - py_[j];                  \
                (void)ys, (void)mir, (void)w, (void)f, (void)self, (void)rx, (void)ry; \
                __VA_ARGS__;                                                        \
            } else {                                                                \
                const double ys = im_->ys[code_], mir = im_->mir[code_];            \
                const double rx = xi_ - (px_[j] + im_->sx[code_]);                  \
                const double ry = yi_ - (ys * py_[j] + im_->yo[code_]);             \
                (void)ys, (void)mir, (void)w, (void)f, (void)self, (void)rx, (void)ry; \
                __VA_ARGS__;                                                        \
            }                                                                       \
        }                                                                           \
    } while (0)

#define KHSPH__OWNERS_END(...)                                                     \
    }                                                                               \
    KHSPH__CELLS_IN_PHASES_END(, __VA_ARGS__)

/* the same, with clauses (e.g. reductions) for the loop over every i */
#define KHSPH__OWNERS_END_WITH(CLAUSE, ...)                                        \
    }                                                                               \
    KHSPH__CELLS_IN_PHASES_END(CLAUSE, __VA_ARGS__)

/* The drift's results (khsph__step_end) as reductions of the finishing loop:
 * in the pass, long flips = 0, int first = n, double v2 = a2 = 0. */
#define KHSPH__DRIFT_REDUCTIONS                                                    \
    reduction(+ : flips) reduction(min : first) reduction(max : v2) reduction(max : a2)

#if defined(__GNUC__)
#define KHSPH__INLINE static inline __attribute__((always_inline))
#else
#define KHSPH__INLINE static inline
#endif

/* W and F from r^2 over a particle's pairs; the loop has no branch (the
 * kernel type is a constant here), so it runs in SIMD lanes. */
KHSPH__INLINE void kernel_eval(const int type, const double norm, const double ih,
                               const double *restrict r2, double *restrict w,
                               double *restrict f, const int m)
{
    const double ih2 = ih * ih;
#pragma omp simd
    for (int k = 0; k < m; k++) {
        const double q = sqrt(r2[k]) * ih;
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
KHSPH__CLONES static void kernel_quintic(double norm, double ih, const double *restrict r2,
                                         double *restrict w, double *restrict f, int m)
{
    kernel_eval(KHSPH_KERNEL_QUINTIC, norm, ih, r2, w, f, m);
}
KHSPH__CLONES static void kernel_wendland2(double norm, double ih, const double *restrict r2,
                                           double *restrict w, double *restrict f, int m)
{
    kernel_eval(KHSPH_KERNEL_WENDLAND2, norm, ih, r2, w, f, m);
}
/* A contiguous range of candidate particles [j0, j1) with one image; own: 0
 * every candidate, 1 only j > i (the owner's own cell), 2 only j >= i (its
 * own cell's mirror image, its own ghost included). */
typedef struct khsph__range {
    int j0, j1;
    double sx, ys, yo;
    int32_t code;
    int own;
} khsph__range;

/* The ranges particle i of a cell walks, in walk order: its own cell (j > i),
 * the east cell, then the row above (merged where its cells are contiguous
 * with one image) or, in the top row, the top wall's mirror of its own and
 * the east cell, and in the bottom row the bottom wall's mirror of its own
 * and the east cell.  Every pair within the support is in exactly one
 * particle's ranges (cells.c): the half the particle owns.  At most 7. */
static int half_ranges(const khsph__cells *C, double L, double H, int cell, khsph__range rg[7])
{
    const int ncx = C->ncx, cx = cell % ncx, cy = cell / ncx;
    if (cx > 0 && cx < ncx - 1 && cy > 0 && cy < C->ncy - 1) {
        /* an interior cell: its own, the east cell and the row above, no image */
        const int *st = C->start;
        rg[0] = (khsph__range){st[cell], st[cell + 1], 0.0, 1.0, 0.0, 0, 1};
        rg[1] = (khsph__range){st[cell + 1], st[cell + 2], 0.0, 1.0, 0.0, 0, 0};
        rg[2] = (khsph__range){st[cell + ncx - 1], st[cell + ncx + 2], 0.0, 1.0, 0.0, 0, 0};
        return 3;
    }
    khsph__nref nb[9]; /* rows below, own, above; columns west, own, east */
    khsph__neighbour_cells(C, L, H, cell, nb);
    int nr = 0, take[7], own[7];
#define KHSPH__TAKE(k, o) (take[nr] = (k), own[nr++] = (o))
    KHSPH__TAKE(4, 1);
    KHSPH__TAKE(5, 0);
    if (cy < C->ncy - 1) {
        KHSPH__TAKE(6, 0);
        KHSPH__TAKE(7, 0);
        KHSPH__TAKE(8, 0);
    } else {
        KHSPH__TAKE(7, 2);
        KHSPH__TAKE(8, 0);
    }
    if (cy == 0) {
        KHSPH__TAKE(1, 2);
        KHSPH__TAKE(2, 0);
    }
#undef KHSPH__TAKE
    int m = 0;
    for (int r = 0; r < nr; r++) {
        const khsph__nref *q = &nb[take[r]];
        const int j0 = C->start[q->cell], j1 = C->start[q->cell + 1];
        /* the row above's cells, consecutive in memory with one image: one range */
        if (m > 0 && take[r] >= 7 && cy < C->ncy - 1 && own[r] == 0 && rg[m - 1].own == 0 &&
            take[r - 1] == take[r] - 1 && q->cell == nb[take[r] - 1].cell + 1 &&
            q->code == nb[take[r] - 1].code) {
            rg[m - 1].j1 = j1;
            continue;
        }
        rg[m++] = (khsph__range){j0, j1, q->sx, q->ys, q->yo, q->code, own[r]};
    }
    return m;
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

/* The lanes of candidates j .. j+3 that particle p may take in a range of
 * kind `own` (khsph__range): all, j > p, or j >= p. */
__attribute__((target("avx2"), always_inline)) static inline int walk_own(int own, int j, int p)
{
    if (!own)
        return 15;
    const __m128i lanes = _mm_add_epi32(_mm_set1_epi32(j), _mm_setr_epi32(0, 1, 2, 3));
    const __m128i ok = _mm_cmpgt_epi32(lanes, _mm_set1_epi32(own == 1 ? p : p - 1));
    return _mm_movemask_ps(_mm_castsi128_ps(ok));
}

/* The walk for particles a and b (a or a + 1) of one cell at once (their
 * candidates are the same but for their own cell's): each candidate's
 * coordinates are loaded once for both.  With store = 0 it only counts the
 * pairs each owns; with store = 1 it writes a's codes at ja (room for exactly
 * its count ka) and their r^2 at ra (room for ka + 3), and b's at jb, rb.
 * Returns a's count, b's in *cnt_b. */
__attribute__((target("avx2,popcnt"), always_inline)) static inline int
walk_avx2(const int store, const khsph__range *rg, int nr, const double *x, const double *y,
          int a, int b, double sup2, int32_t *ja, double *ra, int ka, int32_t *jb, double *rb,
          int kb, int *cnt_b)
{
    const __m256d vxa = _mm256_set1_pd(x[a]), vya = _mm256_set1_pd(y[a]);
    const __m256d vxb = _mm256_set1_pd(x[b]), vyb = _mm256_set1_pd(y[b]);
    const __m256d vs2 = _mm256_set1_pd(sup2);
    int ca = 0, cb = 0;
    for (int r = 0; r < nr; r++) {
        const __m256d vsx = _mm256_set1_pd(rg[r].sx), vys = _mm256_set1_pd(rg[r].ys);
        const __m256d vyo = _mm256_set1_pd(rg[r].yo);
        const __m128i vcode = _mm_set1_epi32(rg[r].code);
        const int j1 = rg[r].j1, own = rg[r].own;
        /* in the own cell, a's candidates start after a (at a for its mirror) */
        const int j0 = own == 1 ? a + 1 : own == 2 ? a : rg[r].j0;
        for (int j = j0; j < j1; j += 4) {
            const __m256d xj = _mm256_loadu_pd(x + j), yj = _mm256_loadu_pd(y + j);
            const __m256d r2a = walk_r2(vxa, vya, xj, yj, vsx, vys, vyo);
            const __m256d r2b = walk_r2(vxb, vyb, xj, yj, vsx, vys, vyo);
            const int tail = j1 - j < 4 ? (1 << (j1 - j)) - 1 : 15;
            const int ma = _mm256_movemask_pd(_mm256_cmp_pd(r2a, vs2, _CMP_LT_OQ)) & tail &
                           walk_own(own, j, a);
            const int mb = _mm256_movemask_pd(_mm256_cmp_pd(r2b, vs2, _CMP_LT_OQ)) & tail &
                           walk_own(own, j, b);
            if (store) {
                ca = walk_store(ma, j, vcode, r2a, ja, ra, ca, ka);
                cb = walk_store(mb, j, vcode, r2b, jb, rb, cb, kb);
            } else {
                ca += _mm_popcnt_u32((unsigned)ma);
                cb += _mm_popcnt_u32((unsigned)mb);
            }
        }
    }
    *cnt_b = cb;
    return ca;
}

__attribute__((target("avx2,popcnt"), noinline)) static int
walk_avx2_count(const khsph__range *rg, int nr, const double *x, const double *y, int a, int b,
                double sup2, int *cnt_b)
{
    return walk_avx2(0, rg, nr, x, y, a, b, sup2, NULL, NULL, 0, NULL, NULL, 0, cnt_b);
}

__attribute__((target("avx2,popcnt"), noinline)) static void
walk_avx2_fill(const khsph__range *rg, int nr, const double *x, const double *y, int a, int b,
               double sup2, int32_t *ja, double *ra, int capa, int32_t *jb, double *rb,
               int capb, int *ka, int *kb)
{
    *ka = walk_avx2(1, rg, nr, x, y, a, b, sup2, ja, ra, capa, jb, rb, capb, kb);
}
#else
#define KHSPH__AVX2_WALK 0
#endif

/* The scalar walk of particle i: counts its pairs, and with store = 1 writes
 * their codes at codes and their r^2 at r2s. */
KHSPH__INLINE int walk_scalar(const int store, const khsph__range *rg, int nr, const double *x,
                              const double *y, int i, double sup2, int32_t *restrict codes,
                              double *restrict r2s)
{
    const double xi = x[i], yi = y[i];
    int cnt = 0;
    for (int r = 0; r < nr; r++) {
        const double sx = rg[r].sx, ys = rg[r].ys, yo = rg[r].yo;
        const int32_t code = rg[r].code;
        const int j0 = rg[r].own == 1 ? i + 1 : rg[r].own == 2 ? i : rg[r].j0;
        for (int j = j0; j < rg[r].j1; j++) {
            const double rx = xi - (x[j] + sx), ry = yi - (ys * y[j] + yo);
            const double r2 = rx * rx + ry * ry;
            if (r2 >= sup2)
                continue;
            if (store) {
                codes[cnt] = (int32_t)j << 4 | code;
                r2s[cnt] = r2;
            }
            cnt++;
        }
    }
    return cnt;
}

/* ---- density and the half list ----
 * One walk, in the four phases of the pair passes: the particles of a cell,
 * two by two, walk their ranges into a per-thread buffer (codes and r^2);
 * the cell's entries are then appended to the thread's part of the list,
 * their r^2 become W and F in one batch (once per kernel type), and each
 * pair's W is added to both particles' psi and counts each particle's
 * neighbours (KHSPH_DIAG_PAIRS, KHSPH_DIAG_MAX_NEIGHBOURS).  Thread t of nt
 * takes the same share of each phase's items every time
 * (khsph__thread_items) and appends to its own part of the list.  The
 * parts are laid out at the first pass, for another team, or when a
 * thread's pairs outgrow its part: every thread counts its share's pairs
 * with a counting walk, each part gets its thread's pairs, 1/64 more and 64
 * (room for the pairs to grow by), and the pass starts again.  Where an
 * entry lies does not change the list's content, the order of each
 * particle's entries or any sum: the results are the same for any layout
 * and thread count. */

/* The candidates of a cell's ranges: a bound on the pairs each of its
 * particles owns. */
static int range_candidates(const khsph__range *rg, int nr)
{
    int n = 0;
    for (int r = 0; r < nr; r++)
        n += rg[r].j1 - rg[r].j0;
    return n;
}

/* The pairs that the particles of cells [c0, c1) own (the counting walk). */
static int64_t count_pairs(const khsph_system *s, const khsph__parts *P, const int avx2, int c0,
                           int c1)
{
    const khsph__cells *C = &s->cells;
    const double L = s->L, H = s->H, sup2 = s->kern.support * s->kern.support;
    const double *x = P->x, *y = P->y;
    int64_t sum = 0;
    (void)avx2;
    for (int cell = c0; cell < c1; cell++) {
        khsph__range rg[7];
        const int nr = half_ranges(C, L, H, cell, rg);
        const int iend = C->start[cell + 1];
        for (int i = C->start[cell]; i < iend; i += 2) {
            const int b = i + 1 < iend ? i + 1 : i; /* particles two by two */
            int ni, nb;
#if KHSPH__AVX2_WALK
            if (avx2) {
                ni = walk_avx2_count(rg, nr, x, y, i, b, sup2, &nb);
            } else
#endif
            {
                ni = walk_scalar(0, rg, nr, x, y, i, sup2, NULL, NULL);
                nb = b > i ? walk_scalar(0, rg, nr, x, y, b, sup2, NULL, NULL) : 0;
            }
            sum += b > i ? ni + nb : ni;
        }
    }
    return sum;
}

/* Each thread's part of the list for a team of nt: its pairs, 1/64 more and 64. */
static int layout_list(khsph_system *s, int nt)
{
    int64_t at = 0;
    for (int t = 0; t < nt; t++) {
        s->listbase[t] = at;
        at += s->listpairs[t] + s->listpairs[t] / 64 + 64;
    }
    s->listbase[nt] = at;
    s->list_layouts++;
    /* particles clumped beyond the list's room (growing it resets list_threads) */
    if ((size_t)at > s->nbroom) {
        const int rc = khsph__grow_neighbours(s, (size_t)at + (size_t)at / 16 + 64);
        if (rc != KHSPH_OK)
            return rc;
    }
    s->list_threads = nt;
    return KHSPH_OK;
}

/* psi_i = W(0) + the W of i's pairs; each thread's buffers: two halves of
 * `half` entries. */
KHSPH__INLINE int fill_impl(khsph_system *s, khsph__parts *P, const int type, const int avx2,
                            const size_t half)
{
    const khsph__cells *C = &s->cells;
    const int nth = (int)s->param[KHSPH_P_THREADS], n = (int)s->n;
    const double L = s->L, H = s->H, sup2 = s->kern.support * s->kern.support;
    const double ih = s->kern.inv_h, norm = s->kern.norm;
    const double w0 = khsph__kernel_w(&s->kern, 0.0);
    const double *x = P->x, *y = P->y;
    int64_t *off = s->nboff;
    int *nbn = C->cell_of;
    double *psi = P->psi;
    int redo = 0, rc = KHSPH_OK;
    (void)avx2, (void)nth;
#pragma omp parallel num_threads(nth)
    {
        int t, nt;
        khsph__team(&t, &nt);
        int32_t *tj = s->pairjbuf + (size_t)t * 2 * half;
        double *tr = s->pairbuf + (size_t)t * 2 * half;
        /* the first pass, or another team: every thread reads it before the
         * barrier that precedes the layout */
        int again = nt != s->list_threads;
        for (;;) {
            if (again) { /* count this thread's share, then lay the parts out */
                int64_t mine = 0;
                for (int phase = 0; phase < 4; phase++) {
                    int q0, q1;
                    khsph__thread_items(khsph__phase_items(C, phase), t, nt, &q0, &q1);
                    for (int item = q0; item < q1; item++) {
                        int c0, c1;
                        khsph__phase_item(C, phase, item, &c0, &c1);
                        mine += count_pairs(s, P, avx2, c0, c1);
                    }
                }
                s->listpairs[t] = mine;
#pragma omp barrier
#pragma omp single
                {
                    rc = layout_list(s, nt);
                    redo = 0; /* every thread has read it (before the barrier above) */
                }
                if (rc != KHSPH_OK)
                    break;
            }
            /* the list as laid out (read after the barrier that ends the single) */
            int32_t *nbj = s->nbj, *nnb = s->nnb;
            double *nbw = s->nbw, *nbf = s->nbf;
#pragma omp for schedule(static)
            for (int i = 0; i < n; i++)
                psi[i] = w0, nnb[i] = 1;
            int64_t at = s->listbase[t];
            const int64_t end = s->listbase[t + 1];
            int outgrown = 0;
            for (int phase = 0; phase < 4; phase++) {
                int q0, q1;
                khsph__thread_items(khsph__phase_items(C, phase), t, nt, &q0, &q1);
                for (int item = q0; item < q1 && !outgrown; item++) {
                    int c0, c1;
                    khsph__phase_item(C, phase, item, &c0, &c1);
                    for (int cell = c0; cell < c1; cell++) {
                        khsph__range rg[7];
                        const int nr = half_ranges(C, L, H, cell, rg);
                        const int cap = range_candidates(rg, nr) + 4; /* a particle's room */
                        const int i0 = C->start[cell], iend = C->start[cell + 1];
                        /* the cell's entries: those of its 1st, 3rd, ... particles from
                         * tj, tr, those of its 2nd, 4th, ... from tj + half, tr + half */
                        int used[2] = {0, 0};
                        for (int a = i0; a < iend; a += 2) {
                            const int b = a + 1 < iend ? a + 1 : a; /* walked together */
                            int32_t *ja = tj + used[0], *jb = tj + half + used[1];
                            double *ra = tr + used[0], *rb = tr + half + used[1];
                            int ka, kb = 0;
#if KHSPH__AVX2_WALK
                            if (avx2)
                                walk_avx2_fill(rg, nr, x, y, a, b, sup2, ja, ra, cap, jb, rb, cap,
                                               &ka, &kb);
                            else
#endif
                            {
                                ka = walk_scalar(1, rg, nr, x, y, a, sup2, ja, ra);
                                if (b > a)
                                    kb = walk_scalar(1, rg, nr, x, y, b, sup2, jb, rb);
                            }
                            nbn[a] = ka;
                            used[0] += ka;
                            if (b > a) {
                                nbn[b] = kb;
                                used[1] += kb;
                            }
                        }
                        if (at + used[0] + used[1] > end) { /* outgrew this thread's part */
                            outgrown = 1;
                            break;
                        }
                        for (int h = 0; h < 2; h++) {
                            const int64_t o = at + (h ? used[0] : 0);
                            memcpy(nbj + o, tj + h * half, (size_t)used[h] * sizeof *tj);
                            if (type == KHSPH_KERNEL_QUINTIC)
                                kernel_quintic(norm, ih, tr + h * half, nbw + o, nbf + o, used[h]);
                            else
                                kernel_wendland2(norm, ih, tr + h * half, nbw + o, nbf + o,
                                                 used[h]);
                        }
                        int64_t next[2] = {at, at + used[0]};
                        at += used[0] + used[1];
                        for (int i = i0; i < iend; i++) {
                            const int m = nbn[i];
                            const int64_t o = next[(i - i0) & 1];
                            const int32_t *codes = nbj + o;
                            const double *w = nbw + o;
                            double si = 0.0;
                            for (int k = 0; k < m; k++) {
                                const int j = codes[k] >> 4;
                                si += w[k];
                                if (j != i) { /* not i's own ghost */
                                    psi[j] += w[k];
                                    nnb[j]++;
                                }
                            }
                            psi[i] += si;
                            nnb[i] += m;
                            off[i] = o;
                            next[(i - i0) & 1] += m;
                        }
                    }
                }
                if (outgrown) {
#pragma omp atomic write
                    redo = 1;
                }
#pragma omp barrier
            }
            /* after the last phase's barrier: the same for every thread */
#pragma omp atomic read
            again = redo;
            if (!again)
                break;
        }
    }
    return rc;
}

int khsph__pass_density(khsph_system *s, khsph__parts *P)
{
    const khsph__cells *C = &s->cells;
    const int avx2 = !s->scalar_walk && khsph__simd_walk_available();
    const int ncell = C->ncx * C->ncy;
    int most = 0; /* the fullest cell */
    for (int c = 0; c < ncell; c++)
        most = C->start[c + 1] - C->start[c] > most ? C->start[c + 1] - C->start[c] : most;
    /* half a thread's buffer: the entries of half a cell's particles, each at most
     * its 7 ranges' candidates and 4 lanes */
    const size_t half = ((size_t)most + 1) / 2 * (7 * (size_t)most + 4);
    const int rc = khsph__grow_pair_buffers(s, 2 * half, (int)s->param[KHSPH_P_THREADS]);
    if (rc != KHSPH_OK)
        return rc;
    if (s->kern.type == KHSPH_KERNEL_QUINTIC)
        return fill_impl(s, P, KHSPH_KERNEL_QUINTIC, avx2, half);
    return fill_impl(s, P, KHSPH_KERNEL_WENDLAND2, avx2, half);
}

int khsph__simd_walk_available(void)
{
#if KHSPH__AVX2_WALK
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
#else
    return 0;
#endif
}


/* Mark the particles whose 3 x 3 cell block holds more than one phase: only
 * they can have a neighbour of another colour.  Elsewhere every term
 * (C_j - C_i) of the colour gradient is exactly 0, so skipping them changes
 * no result, and the interface passes cost in proportion to the interface.
 * Called by every thread of the cell sort's parallel region (integrator.c),
 * once P is in cell order; the marks are complete at the region's end. */
void khsph__mark_interface(khsph_system *s, const khsph__parts *P)
{
    const khsph__cells *C = &s->cells;
    const int ncell = C->ncx * C->ncy;
    const int32_t *ph = P->phase;
    int32_t *lo = C->lo, *hi = C->hi;
    uint8_t *mixed = s->mixed;
#pragma omp for schedule(static)
    for (int cell = 0; cell < ncell; cell++) {
        int32_t a = INT32_MAX, b = INT32_MIN;
        for (int i = C->start[cell]; i < C->start[cell + 1]; i++) {
            a = ph[i] < a ? ph[i] : a;
            b = ph[i] > b ? ph[i] : b;
        }
        lo[cell] = a;
        hi[cell] = b;
    }
#pragma omp for schedule(static) nowait
    for (int cell = 0; cell < ncell; cell++) {
        khsph__nref nb[9];
        khsph__neighbour_cells(C, s->L, s->H, cell, nb);
        int32_t a = INT32_MAX, b = INT32_MIN;
        for (int k = 0; k < 9; k++) {
            a = lo[nb[k].cell] < a ? lo[nb[k].cell] : a;
            b = hi[nb[k].cell] > b ? hi[nb[k].cell] : b;
        }
        const uint8_t m = a < b;
        for (int i = C->start[cell]; i < C->start[cell + 1]; i++)
            mixed[i] = m;
    }
}

/* ---- colour gradient and normals ----
 * Only pairs of two colours have a term: (C_j - C_i) c F r for i and, with
 * r_ji = (-rx, -ry) for a real pair or (-rx, ry) for a ghost, the same x term
 * and a y term of the mirror's sign for j.  Both ends of such a pair are
 * marked (khsph__mark_interface, at the cell sort), so only marked owners are
 * visited. */
void khsph__pass_colour(khsph_system *s, khsph__parts *P)
{
    const double thr = s->param[KHSPH_P_NORMAL_THRESHOLD] * s->kern.inv_h;
    const double *psi = P->psi;
    const int32_t *ph = P->phase;
    const uint8_t *mixed = s->mixed;
    double *gx = s->gx, *gy = s->gy, *nxn = s->nxn, *nyn = s->nyn;
    uint8_t *nrel = s->nrel;
    KHSPH__OWNERS(s, P, mixed[i], 1, gx[i] = gy[i] = 0.0) {
        double sx = 0.0, sy = 0.0;
        KHSPH__OWNED_PAIRS({
            if (ph[j] != ph[i]) {
                const double c =
                    (khsph__colour(ph[j]) - khsph__colour(ph[i])) * 2.0 / (psi[i] + psi[j]) * f;
                sx += c * rx;
                sy += c * ry;
                if (!self) {
                    gx[j] += c * rx;
                    gy[j] += ys * c * ry;
                }
            }
        });
        gx[i] += sx;
        gy[i] += sy;
    } KHSPH__OWNERS_END({
        const double g = sqrt(gx[i] * gx[i] + gy[i] * gy[i]);
        const int ok = mixed[i] && g > thr;
        nrel[i] = (uint8_t)ok;
        nxn[i] = ok ? gx[i] / g : 0.0;
        nyn[i] = ok ? gy[i] / g : 0.0;
    });
}

/* ---- curvature ----
 * kappa_i = -div n at i from neighbours with reliable normals, renormalised by
 * the kernel sum over those neighbours (Morris 2000), so that the partial
 * support near the edge of the interface band does not bias the estimate.
 * A pair counts when both normals are reliable; its term n_ij . r_ij is the
 * same seen from either end (the mirror flips n_y and r_y together).  The
 * kernel sum includes i itself, W(0) / psi_i.
 * Particles with unreliable normals get kappa = 0 and no surface force.  The
 * pass ends with the surface force per unit mass, sigma kappa_i grad C_i /
 * (psi_i m_i), in place of grad C (the force pass adds it); the sums use the
 * force pass's ax, ay, not in use yet. */
void khsph__pass_curvature(khsph_system *s, khsph__parts *P)
{
    const double *psi = P->psi, *m = P->m, *nxn = s->nxn, *nyn = s->nyn;
    const uint8_t *nrel = s->nrel;
    const double sigma = s->sigma;
    double *num = P->ax, *den = P->ay, *gx = s->gx, *gy = s->gy;
    const double w0 = khsph__kernel_w(&s->kern, 0.0); /* i's own term: W(0) / psi_i */
    KHSPH__OWNERS(s, P, nrel[i], 1, {
        num[i] = 0.0;
        den[i] = nrel[i] ? w0 / psi[i] : 0.0;
    }) {
        double si = 0.0, di = 0.0;
        KHSPH__OWNED_PAIRS({
            if (nrel[j]) {
                const double c = 2.0 / (psi[i] + psi[j]);
                const double dot = (nxn[i] - nxn[j]) * rx + (nyn[i] - ys * nyn[j]) * ry;
                si += c * dot * f;
                di += c * w;
                if (!self) {
                    num[j] += c * dot * f;
                    den[j] += c * w;
                }
            }
        });
        num[i] += si;
        den[i] += di;
    } KHSPH__OWNERS_END({
        const double kappa = den[i] > 0.0 ? num[i] / den[i] : 0.0;
        const double st = sigma * kappa / (psi[i] * m[i]);
        gx[i] = st * gx[i];
        gy[i] = st * gy[i];
    });
}

/* The walls' barrier (walls = barrier, khsph.h): a particle at a gap
 * d < d0 = dx/4 from a wall gets c^2/d0 (d0/d - 1)^2 off the wall (the force
 * pass adds it to a).  The gap is kept above d0/100 (a particle at or beyond
 * the wall, which the step's checks then report, gets the barrier's value
 * there and no division by zero). */
static double barrier(double d, double d0, double k)
{
    double q = fmax(d / d0, 0.01);
    double e = 1.0 / q - 1.0;
    return k * e * e;
}

/* ---- momentum (eq. 9) ----
 * a_i = g + F_sigma_i/m_i - (1/m_i) sum_j [(p_i/psi_i^2 + p_j/psi_j^2) + Pi_ij] grad_i W_ij
 * (with the light hydrostatic reference p - p_ref(y) for p, and g (1 - rho_light/rho_i)
 * for g: khsph.h, khsph_hydrostatic_reference)
 * Pi_ij = -8 mu_ij (v_ij . r_ij) / (psi_i psi_j (r_ij^2 + eps h^2)),
 * mu_ij harmonic mean of mu = alpha h c rho / 8, eps = 1e-4 as in the paper.
 * The physical viscosity (kinematic_viscosity nu, mu = rho nu) is the term of
 * Morris, Fox & Zhu (1997): (1/m_i) sum_j 2 mu'_ij F (v_i - v_j) / (psi_i psi_j),
 * mu'_ij the harmonic mean of rho nu, F = (dW/dr)/r.  Its lattice sum
 * sum_j F r_y^2 / psi_j is the continuum's within 0.1 % at h = dx, where the
 * artificial viscosity's form, used for a physical nu, gives 0.83 nu (its
 * moment sum_j F r_x^2 r_y^2 / (r^2 psi_j)).  Its pair force lies along
 * v_i - v_j: opposite on the two particles of a real pair (momentum is
 * conserved pair by pair), in y alike for a ghost (vy' = -vy).
 * F_sigma_i = sigma kappa_i grad C_i / psi_i (force per particle from the
 * force per volume of eq. 12).  A pair's scalar (p_i/psi_i^2 + p_j/psi_j^2 +
 * Pi_ij) F is the same seen from either end; its x force is opposite on the
 * two, its y force opposite for a real pair and alike for a ghost, which adds
 * the other particle's hydrostatic increment.  The viscous term is compiled
 * out when alpha = 0, the physical one when nu = 0, the surface force when
 * sigma = 0 (its two passes are skipped too) and the ghosts' hydrostatic
 * term when g = 0.  With the bulk's force pressure (bulk = 1; khsph.h) each
 * end of a pair takes its own term from bulkterm, p_i/psi_i^2 less
 * 2 q(y_i)/psi_i^2, and its neighbour's from pterm, so the pair's scalar
 * differs between its two ends. */
KHSPH__INLINE void forces_impl(khsph_system *s, khsph__parts *P, khsph__step_end *e,
                               const int visc, const int phys, const int tension, const int grav,
                               const int bulk)
{
    const double h = s->kern.h, eps_h2 = 1e-4 * h * h;
    const double ahc = s->param[KHSPH_P_ALPHA] * h * s->c; /* 8 mu / rho */
    const double nu4 = 4.0 * s->param[KHSPH_P_KINEMATIC_VISCOSITY];
    const double g = s->g;
    /* the hydrostatic reference: rho_light g, 0 without one (khsph.h) */
    const double rl = khsph__reference_density(s), rs = rl * g;
    /* the bulk's force pressure (khsph.h): i's own term pt_i - 2 q(y_i)/psi_i^2
     * (bulk = 1; bt is pt otherwise, and unused) */
    const double *bt = bulk ? s->bulkterm : s->pterm;
    double *btw = s->bulkterm;
    const double *psi = P->psi, *rho = P->rho, *vx = P->vx, *vy = P->vy, *pt = s->pterm;
    const double *y = P->y, *m = P->m, *gx = s->gx, *gy = s->gy; /* gx, gy: the surface force */
    double *ax = P->ax, *ay = P->ay; /* the force sums, then the accelerations */
    /* first every particle's rho, p and pair term: p from eq. 17, the pair term
     * (p - p_ref(y)) / psi^2 with p_ref the hydrostatic reference (0 without
     * one: p - 0 is p, bit for bit) */
    const double p0 = s->p0, r1 = s->rho1, dr = s->rho2 - s->rho1;
    const double H = s->H;
    double *rhow = P->rho, *pw = P->p, *ptw = s->pterm;
    /* the walls' barrier (0: none), then the step's end (khsph__step_end) */
    const double d0 = s->param[KHSPH_P_WALLS] == KHSPH_WALLS_BARRIER ? 0.25 * s->dx : 0.0;
    const double kb = d0 > 0.0 ? s->c * s->c / d0 : 0.0;
    const khsph__step_end end = e ? *e : (khsph__step_end){.kick = 0, .drift = 0};
    const double dt = end.dt;
    double *vxw = P->vx, *vyw = P->vy;
    long flips = 0;
    int first = (int)s->n;
    double v2 = 0.0, a2 = 0.0;
    KHSPH__OWNERS(s, P, 1, 0, {
        const double rh = m[i] * psi[i];
        const int32_t ph = P->phase[i];
        const double p = p0 + khsph__c2(s, ph) * (rh - (r1 + dr * khsph__colour(ph)));
        rhow[i] = rh;
        pw[i] = p;
        ptw[i] = (p - rs * (H - y[i])) / (psi[i] * psi[i]);
        if (bulk)
            btw[i] = ptw[i] - 2.0 * khsph__bulk_reference(s, y[i]) / (psi[i] * psi[i]);
        ax[i] = ay[i] = 0.0;
    }) {
        const double pti = pt[i], rhoi = rho[i], psii = psi[i], vxi = vx[i], vyi = vy[i];
        const double bti = bt[i];
        double sx = 0.0, sy = 0.0;
        KHSPH__OWNED_PAIRS({
            double av = 0.0;
            if (visc) {
                const double vdotr = (vxi - vx[j]) * rx + (vyi - ys * vy[j]) * ry;
                /* 8 mu_ij v.r / (psi_i psi_j (r^2 + eps h^2)), one division */
                av = ahc * 2.0 * rhoi * rho[j] * vdotr /
                     ((rhoi + rho[j]) * psii * psi[j] * (rx * rx + ry * ry + eps_h2));
            }
            /* the pair's scalar: pij for both ends; with the bulk's force
             * pressure pij for i and pjj for j, each end with its own term bt */
            const double pij = (bulk ? bti : pti) + pt[j] - av;
            const double pjj = bulk ? pti + bt[j] - av : pij;
            const double fr = pij * f, frj = pjj * f;
            if (phys) { /* i's term; j's: the opposite in x, in y times -ys */
                const double cv = nu4 * rhoi * rho[j] / ((rhoi + rho[j]) * psii * psi[j]) * f;
                const double tx = cv * (vxi - vx[j]), ty = cv * (vyi - ys * vy[j]);
                sx += tx;
                sy += ty;
                if (!self) {
                    ax[j] -= tx;
                    ay[j] -= ys * ty;
                }
            }
            if (mir == 0.0) { /* a real pair */
                sx -= fr * rx;
                sy -= fr * ry;
                ax[j] += frj * rx;
                ay[j] += frj * ry;
            } else {
                /* each ghost's pressure carries its hydrostatic increment
                 * rho g (y - y'), wall-normal only: y_j' = y_i - ry, y_i' = y_j - ry */
                double pei = 0.0, pej = 0.0;
                if (grav) {
                    pei = (rho[j] - rl) * g * (y[j] - (y[i] - ry)) / (psi[j] * psi[j]);
                    pej = (rhoi - rl) * g * (y[i] - (y[j] - ry)) / (psii * psii);
                }
                sx -= fr * rx;
                sy -= (pij + pei) * f * ry;
                if (!self) {
                    ax[j] += frj * rx;
                    ay[j] -= (pjj + pej) * f * ry;
                }
            }
        });
        ax[i] += sx;
        ay[i] += sy;
    } KHSPH__OWNERS_END_WITH(KHSPH__DRIFT_REDUCTIONS, {
        const double im = 1.0 / m[i];
        double axi = ax[i] * im;
        double ayi = ay[i] * im - g;
        if (rs > 0.0) /* the same for every particle: a predictable branch */
            ayi += rs / rho[i];
        if (tension) {
            axi += gx[i];
            ayi += gy[i];
        }
        if (d0 > 0.0) { /* at most one wall is nearer than d0 */
            if (y[i] < d0)
                ayi += barrier(y[i], d0, kb);
            if (H - y[i] < d0)
                ayi -= barrier(H - y[i], d0, kb);
        }
        ax[i] = axi;
        ay[i] = ayi;
        if (end.kick) {
            vxw[i] += dt * axi;
            vyw[i] += dt * ayi;
        }
        if (end.drift)
            khsph__drift(s, P, i, vxw[i], vyw[i], &end, &flips, &first, &v2, &a2);
    });
    if (end.drift)
        e->flips = flips, e->first = first, e->v2 = v2, e->a2 = a2;
}

/* One instance per combination of terms switched on, chosen once per pass. */
KHSPH__INLINE void forces_bulk(khsph_system *s, khsph__parts *P, khsph__step_end *e,
                               const int visc, const int phys, const int tension, const int grav)
{
    if (s->param[KHSPH_P_BULK_PRESSURE] > 0.0 && s->bulkterm)
        forces_impl(s, P, e, visc, phys, tension, grav, 1);
    else
        forces_impl(s, P, e, visc, phys, tension, grav, 0);
}

KHSPH__INLINE void forces_grav(khsph_system *s, khsph__parts *P, khsph__step_end *e,
                               const int visc, const int phys, const int tension)
{
    if (s->g > 0.0)
        forces_bulk(s, P, e, visc, phys, tension, 1);
    else
        forces_bulk(s, P, e, visc, phys, tension, 0);
}

KHSPH__INLINE void forces_phys(khsph_system *s, khsph__parts *P, khsph__step_end *e,
                               const int visc, const int tension)
{
    if (s->param[KHSPH_P_KINEMATIC_VISCOSITY] > 0.0)
        forces_grav(s, P, e, visc, 1, tension);
    else
        forces_grav(s, P, e, visc, 0, tension);
}

void khsph__pass_forces(khsph_system *s, khsph__parts *P, khsph__step_end *e)
{
    int visc = s->param[KHSPH_P_ALPHA] > 0.0, tension = s->sigma > 0.0;
    if (visc && tension)
        forces_phys(s, P, e, 1, 1);
    else if (visc)
        forces_phys(s, P, e, 1, 0);
    else if (tension)
        forces_phys(s, P, e, 0, 1);
    else
        forces_phys(s, P, e, 0, 0);
}

/* ---- XSPH and particle shifting ----
 * XSPH: a pair's term c (v_j' - v_i) for i; for j its opposite in x, and in y
 * the opposite for a real pair, the same for a ghost (vy' = -vy on both
 * sides).  The shift (khsph.h, particle shifting; shift = 1): its sum S_i =
 * sum_j r_ij F_s(r_ij), F_s = (dW_s/dr)/r, has for j the opposite x term and
 * in y -ys times i's (the pair force's pattern); a particle's pair with its
 * own ghost adds to i only. */
KHSPH__INLINE void xsph_impl(khsph_system *s, khsph__parts *P, khsph__step_end *e,
                             const int shift)
{
    const double eps = s->param[KHSPH_P_XSPH_EPSILON];
    const double *psi = P->psi, *vx = P->vx, *vy = P->vy;
    double *vxs = s->vxs, *vys = s->vys;
    const khsph__step_end end = e ? *e : (khsph__step_end){.kick = 0, .drift = 0};
    /* the shift's kernel: Wendland C2 of support KHSPH__SHIFT_SUPPORT dx (its h: half that) */
    const double hs = 0.5 * KHSPH__SHIFT_SUPPORT * s->dx, ihs = 1.0 / hs;
    const double fs = -5.0 * 7.0 / (4.0 * KHSPH__PI * hs * hs) * ihs * ihs;
    /* the shift per step over S_i / psi_i, and as a velocity over dt/2 */
    const double ds = khsph__shift_diffusivity(s) * end.dt;
    const double us = shift ? -2.0 * ds / end.dt : 0.0;
    double *sx_ = s->shiftbuf, *sy_ = shift ? sx_ + s->n : NULL;
    long flips = 0;
    int first = (int)s->n;
    double v2 = 0.0, a2 = 0.0;
    KHSPH__OWNERS(s, P, 1, 0, {
        vxs[i] = vys[i] = 0.0;
        if (shift)
            sx_[i] = sy_[i] = 0.0;
    }) {
        const double psii = psi[i], vxi = vx[i], vyi = vy[i];
        double sx = 0.0, sy = 0.0, tsx = 0.0, tsy = 0.0;
        KHSPH__OWNED_PAIRS({
            const double c = w * 2.0 / (psii + psi[j]);
            const double tx = c * (vx[j] - vxi), ty = c * (ys * vy[j] - vyi);
            sx += tx;
            sy += ty;
            if (!self) {
                vxs[j] -= tx;
                vys[j] -= ys * ty;
            }
            if (shift) {
                const double a = khsph__pos(1.0 - 0.5 * sqrt(rx * rx + ry * ry) * ihs);
                const double fsr = fs * a * a * a; /* F_s: 0 beyond the support */
                tsx += fsr * rx;
                tsy += fsr * ry;
                if (!self) {
                    sx_[j] -= fsr * rx;
                    sy_[j] -= ys * fsr * ry;
                }
            }
        });
        vxs[i] += sx;
        vys[i] += sy;
        if (shift) {
            sx_[i] += tsx;
            sy_[i] += tsy;
        }
    } KHSPH__OWNERS_END_WITH(KHSPH__DRIFT_REDUCTIONS, {
        double ux = vx[i] + eps * vxs[i], uy = vy[i] + eps * vys[i];
        if (shift) { /* the drift adds dt/2 of this velocity: r += dt/2 v* + dr */
            ux += us * sx_[i] / psi[i];
            uy += us * sy_[i] / psi[i];
        }
        vxs[i] = ux;
        vys[i] = uy;
        if (end.drift)
            khsph__drift(s, P, i, ux, uy, &end, &flips, &first, &v2, &a2);
    });
    if (end.drift)
        e->flips = flips, e->first = first, e->v2 = v2, e->a2 = a2;
}

/* a lazily allocated scratch buffer of `arrays` arrays of n + 1 doubles */
static int reserve(khsph_system *s, double **buf, size_t arrays, const char *what)
{
    if (*buf)
        return KHSPH_OK;
    if (!(*buf = malloc(arrays * (s->n + 1) * sizeof **buf)))
        return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for %s (%zu particles)", what,
                           s->n);
    return KHSPH_OK;
}

int khsph__shift_reserve(khsph_system *s)
{
    return reserve(s, &s->shiftbuf, 2, "particle shifting's sums");
}

int khsph__bulk_reserve(khsph_system *s)
{
    return reserve(s, &s->bulkterm, 1, "the bulk's pair terms");
}

void khsph__pass_xsph(khsph_system *s, khsph__parts *P, khsph__step_end *e)
{
    if (e && e->dt > 0.0 && khsph__shift_diffusivity(s) > 0.0 && s->shiftbuf)
        xsph_impl(s, P, e, 1);
    else
        xsph_impl(s, P, e, 0);
}

/* ---- the dye's diffusion (khsph.h, the dye) ----
 * dC_i/dt = 2 D sum_j (C_i - C_j) F_ij / psi_j (Brookshaw's Laplacian, F =
 * (dW/dr)/r <= 0): a pair's term t = 2 D (C_i - C_j) F gives i t / psi_j and
 * j -t / psi_i, so sum_i C_i / psi_i changes by none of it.  A ghost j' carries
 * C_j: the pair {i, j'} stands for {j, i'} too, whose term for j is the same
 * -t / psi_i, and a particle's pair with its own ghost has none.  Only W's
 * F and psi enter, not the positions, so the pass may follow the drift. */
void khsph__pass_dye(khsph_system *s, khsph__parts *P, double dt)
{
    const double d2 = 2.0 * s->param[KHSPH_P_DYE_DIFFUSIVITY];
    const double *psi = P->psi;
    double *c = P->dye, *dc = s->dyedot;
    KHSPH__OWNERS(s, P, 1, 0, dc[i] = 0.0) {
        const double ci = c[i], ipsii = 1.0 / psi[i];
        double si = 0.0;
        KHSPH__OWNED_PAIRS({
            const double t = d2 * (ci - c[j]) * f;
            si += t / psi[j];
            dc[j] -= t * ipsii;
        });
        dc[i] += si;
    } KHSPH__OWNERS_END({ c[i] += dt * dc[i]; });
}
