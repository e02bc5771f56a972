/* test_cells.c -- unit: the cell list's neighbour images equal a brute-force
 * search over every periodic and mirrored image, across the periodic seam and
 * next to both walls; the half list holds every pair once; the interface
 * marking that lets the colour pass skip
 * particles skips only particles whose neighbours all share their colour. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"

#define N 600

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* xorshift, deterministic */
static double rnd(uint64_t *s)
{
    *s ^= *s << 13, *s ^= *s >> 7, *s ^= *s << 17;
    return (double)(*s >> 11) / 9007199254740992.0;
}

static void run_case(double L, double H, double support)
{
    static double x[N], y[N], xs[N], ys_[N], got[64 * N], want[64 * N];
    uint64_t seed = 88172645463325252ull;
    for (int i = 0; i < N; i++) {
        x[i] = rnd(&seed) * L;
        y[i] = rnd(&seed) * H;
    }
    /* particles hugging the walls and the periodic seam */
    x[0] = 0.0, y[0] = 1e-6;
    x[1] = L * (1 - 1e-9), y[1] = H * (1 - 1e-7);
    x[2] = 1e-4, y[2] = 0.5 * support;
    x[3] = L - 1e-4, y[3] = H - 0.5 * support;
    khsph__cells C;
    assert_int_equal(khsph__cells_init(&C, L, H, support, N), KHSPH_OK);
    assert_true(C.csx >= support && C.csy >= support);
    /* the parallel sort gives the serial sort's order for any thread count */
    static int perm1[N], start1[64 * N];
    assert_int_equal(khsph__cells_sort(&C, x, y, N, 1), KHSPH_OK);
    memcpy(perm1, C.perm, sizeof perm1);
    memcpy(start1, C.start, (size_t)(C.ncx * C.ncy + 1) * sizeof *C.start);
    for (int nth = 2; nth <= 5; nth += 3) {
        assert_int_equal(khsph__cells_sort(&C, x, y, N, nth), KHSPH_OK);
        assert_memory_equal(perm1, C.perm, sizeof perm1);
        assert_memory_equal(start1, C.start, (size_t)(C.ncx * C.ncy + 1) * sizeof *C.start);
    }
    /* perm is a permutation, stable, and cells are contiguous and in order */
    static int seen[N];
    memset(seen, 0, sizeof seen);
    for (int k = 0; k < N; k++) {
        seen[C.perm[k]]++;
        xs[k] = x[C.perm[k]];
        ys_[k] = y[C.perm[k]];
    }
    for (int k = 0; k < N; k++)
        assert_int_equal(seen[k], 1);
    assert_int_equal(C.start[C.ncx * C.ncy], N);
    for (int cell = 0; cell < C.ncx * C.ncy; cell++)
        for (int k = C.start[cell]; k + 1 < C.start[cell + 1]; k++)
            assert_true(C.perm[k] < C.perm[k + 1]);
    const double s2 = support * support;
    const double imx[3] = {-L, 0, L}, imys[3] = {1, -1, -1}, imyo[3] = {0, 0, 2 * H};
    for (int cell = 0; cell < C.ncx * C.ncy; cell++) {
        khsph__nref nb[9];
        khsph__neighbour_cells(&C, L, H, cell, nb);
        for (int i = C.start[cell]; i < C.start[cell + 1]; i++) {
            int ng = 0, nw = 0;
            for (int q = 0; q < 9; q++)
                for (int j = C.start[nb[q].cell]; j < C.start[nb[q].cell + 1]; j++) {
                    double rx = xs[i] - (xs[j] + nb[q].sx);
                    double ry = ys_[i] - (nb[q].ys * ys_[j] + nb[q].yo);
                    if (rx * rx + ry * ry < s2)
                        got[ng++] = rx * rx + ry * ry + 10.0 * nb[q].mir;
                }
            for (int j = 0; j < N; j++)
                for (int a = 0; a < 3; a++)
                    for (int b = 0; b < 3; b++) {
                        double rx = xs[i] - (xs[j] + imx[a]);
                        double ry = ys_[i] - (imys[b] * ys_[j] + imyo[b]);
                        if (rx * rx + ry * ry < s2)
                            want[nw++] = rx * rx + ry * ry + 10.0 * (b > 0);
                    }
            assert_int_equal(ng, nw);
            qsort(got, (size_t)ng, sizeof *got, cmp_double);
            qsort(want, (size_t)nw, sizeof *want, cmp_double);
            assert_memory_equal(got, want, (size_t)ng * sizeof *got);
        }
    }
    khsph__cells_free(&C);
}

static void test_square_box(void **state)
{
    (void)state;
    run_case(1.0, 1.0, 0.09);
}

static void test_minimal_grid(void **state)
{
    (void)state;
    /* 3 columns and 2 rows: the smallest grid the library accepts */
    run_case(0.9, 0.5, 0.25);
}

/* One neighbour as a particle sees it: the other particle, whether it is a
 * mirror image, and r^2; sorted by (j, mirror, r^2). */
typedef struct nbr {
    int j, mir;
    double r2;
} nbr;

static int cmp_i64(const void *a, const void *b)
{
    const int64_t p = *(const int64_t *)a, q = *(const int64_t *)b;
    return (p > q) - (p < q);
}

static int cmp_nbr(const void *a, const void *b)
{
    const nbr *p = a, *q = b;
    if (p->j != q->j)
        return (p->j > q->j) - (p->j < q->j);
    if (p->mir != q->mir)
        return p->mir - q->mir;
    return (p->r2 > q->r2) - (p->r2 < q->r2);
}

/* Random particles: phase 2 in a disc across the periodic seam, a band on the
 * bottom wall and a patch under the top wall; with clump = 1 also a clump of
 * 150 at the seam and the bottom wall (more pairs than the list's first room). */
static void scatter(int np, double *x, double *y, int32_t *ph, uint64_t seed, int clump)
{
    for (int k = 0; k < np; k++) {
        x[k] = rnd(&seed);
        y[k] = 0.005 + 0.99 * rnd(&seed);
        if (clump && k < 150) {
            x[k] = 0.99 + 0.02 * rnd(&seed);
            x[k] -= x[k] >= 1.0 ? 1.0 : 0.0;
            y[k] = 0.001 + 0.03 * rnd(&seed);
        }
        double dxs = fabs(x[k] - 0.02) < 0.5 ? x[k] - 0.02 : x[k] - 1.02; /* across x = 0 */
        int disc = hypot(dxs, y[k] - 0.5) < 0.15;
        ph[k] = disc || y[k] < 0.08 || (y[k] > 0.93 && x[k] > 0.6 && x[k] < 0.7) ? 2 : 1;
    }
}

static khsph_system *make_system(int np, const double *x, const double *y, const int32_t *ph,
                                 int kernel, double sigma)
{
    static double v0[4096];
    assert_true(np <= 4096);
    khsph_system *s = NULL;
    assert_int_equal(khsph_create(&s), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 40), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_KERNEL, kernel), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SIGMA, sigma), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SOUND_SPEED, 2.0), KHSPH_OK);
    assert_int_equal(khsph_set_particles(s, (size_t)np, x, y, v0, v0, ph, NULL), KHSPH_OK);
    return s;
}

/* The end of particle i's entries in the half list, and the pairs in it. */
static int64_t owned_end(const khsph_system *s, int i)
{
    return s->nboff[i] + s->cells.cell_of[i];
}
static size_t list_pairs(const khsph_system *s)
{
    size_t total = 0;
    for (size_t i = 0; i < s->n; i++)
        total += (size_t)s->cells.cell_of[i];
    return total;
}

/* The particles' entries lie in the list's room and do not overlap. */
static void assert_entries_disjoint(const khsph_system *s)
{
    const int n = (int)s->n;
    int64_t *lo = malloc((size_t)n * sizeof *lo);
    assert_non_null(lo);
    int m = 0;
    for (int i = 0; i < n; i++) {
        assert_true(s->nboff[i] >= 0 && (size_t)owned_end(s, i) <= s->nbroom);
        if (s->cells.cell_of[i] > 0)
            lo[m++] = s->nboff[i] * 4096 + i; /* sorted by start, then i */
    }
    qsort(lo, (size_t)m, sizeof *lo, cmp_i64);
    for (int k = 0; k + 1 < m; k++)
        assert_true(owned_end(s, (int)(lo[k] % 4096)) <= lo[k + 1] / 4096);
    free(lo);
}

/* Each particle's entries, W, F, psi and neighbour count, in particle order. */
typedef struct packed_list {
    size_t n, total;
    int32_t *nbn, *nnb, *nbj;
    double *w, *f, *psi;
} packed_list;

static packed_list pack_list(const khsph_system *s)
{
    const size_t n = s->n, total = list_pairs(s);
    packed_list p = {n, total, malloc(n * sizeof(int32_t)), malloc(n * sizeof(int32_t)),
                     malloc((total + 1) * sizeof(int32_t)), malloc((total + 1) * sizeof(double)),
                     malloc((total + 1) * sizeof(double)), malloc(n * sizeof(double))};
    assert_non_null(p.nbn && p.nnb && p.nbj && p.w && p.f && p.psi);
    size_t at = 0;
    for (size_t i = 0; i < n; i++) {
        p.nbn[i] = s->cells.cell_of[i];
        p.nnb[i] = s->nnb[i];
        p.psi[i] = s->a.psi[i];
        for (int64_t k = s->nboff[i]; k < owned_end(s, (int)i); k++, at++) {
            p.nbj[at] = s->nbj[k];
            p.w[at] = s->nbw[k];
            p.f[at] = s->nbf[k];
        }
    }
    return p;
}

static void assert_packed_equal(const packed_list *a, const packed_list *b)
{
    assert_int_equal(a->n, b->n);
    assert_int_equal(a->total, b->total);
    assert_memory_equal(a->nbn, b->nbn, a->n * sizeof(int32_t));
    assert_memory_equal(a->nnb, b->nnb, a->n * sizeof(int32_t));
    assert_memory_equal(a->psi, b->psi, a->n * sizeof(double));
    assert_memory_equal(a->nbj, b->nbj, a->total * sizeof(int32_t));
    assert_memory_equal(a->w, b->w, a->total * sizeof(double));
    assert_memory_equal(a->f, b->f, a->total * sizeof(double));
}

static void free_packed(packed_list *p)
{
    free(p->nbn), free(p->nnb), free(p->nbj), free(p->w), free(p->f), free(p->psi);
}

/* The half list holds each pair once (forces.c): owner i's entry (j, image)
 * stands for j' as i's neighbour and i as j's (i's mirror image for a
 * ghost).  Check that, expanded so, it gives every particle exactly the
 * neighbours that a brute-force search over every periodic and mirrored image
 * finds (its own ghost included, itself not), that the neighbour counts are
 * 1 + those, and that psi is W(0) plus the W of the pairs; with a clump, so
 * the list grows. */
static void test_half_list(void **state)
{
    (void)state;
    enum { NP = 1200 };
    static double x[NP], y[NP];
    static int32_t ph[NP];
    scatter(NP, x, y, ph, 4242, 1);
    for (int kern = 0; kern < 2; kern++) {
        khsph_system *s = make_system(NP, x, y, ph, kern ? KHSPH_KERNEL_WENDLAND2
                                                         : KHSPH_KERNEL_QUINTIC, 0.0);
        assert_int_equal(khsph__grow_neighbours(s, 8), KHSPH_OK); /* room for 8 pairs only */
        assert_int_equal(khsph__pass_density(s, &s->a), KHSPH_OK);
        const size_t total = list_pairs(s);
        assert_true(s->nbroom >= total); /* it grew */
        assert_entries_disjoint(s);
        const khsph__parts *A = &s->a;
        const double L = s->L, H = s->H, s2 = s->kern.support * s->kern.support;
        int *cnt = calloc(NP, sizeof *cnt);
        nbr *got = malloc(2 * total * sizeof *got);
        size_t *at = calloc(NP + 1, sizeof *at);
        assert_non_null(cnt && got && at);
        for (int i = 0; i < NP; i++) {
            for (int64_t k = s->nboff[i]; k < owned_end(s, i); k++) {
                const int j = s->nbj[k] >> 4;
                cnt[i]++;
                if (j != i)
                    cnt[j]++;
            }
        }
        for (int i = 0; i < NP; i++)
            at[i + 1] = at[i] + (size_t)cnt[i];
        memset(cnt, 0, NP * sizeof *cnt);
        for (int i = 0; i < NP; i++)
            for (int64_t k = s->nboff[i]; k < owned_end(s, i); k++) {
                const int j = s->nbj[k] >> 4, code = s->nbj[k] & 15;
                const double rx = A->x[i] - (A->x[j] + s->img.sx[code]);
                const double ry = A->y[i] - (s->img.ys[code] * A->y[j] + s->img.yo[code]);
                const double r2 = rx * rx + ry * ry, mir = s->img.mir[code];
                got[at[i] + (size_t)cnt[i]++] = (nbr){j, mir > 0.0, r2};
                if (j != i)
                    got[at[j] + (size_t)cnt[j]++] = (nbr){i, mir > 0.0, r2};
            }
        const double imx[3] = {-L, 0, L}, imys[3] = {1, -1, -1}, imyo[3] = {0, 0, 2 * H};
        static nbr want[NP * 9];
        for (int i = 0; i < NP; i++) {
            int nw = 0;
            for (int j = 0; j < NP; j++)
                for (int a = 0; a < 3; a++)
                    for (int b = 0; b < 3; b++) {
                        if (j == i && a == 1 && b == 0)
                            continue; /* itself */
                        const double rx = A->x[i] - (A->x[j] + imx[a]);
                        const double ry = A->y[i] - (imys[b] * A->y[j] + imyo[b]);
                        if (rx * rx + ry * ry < s2)
                            want[nw++] = (nbr){j, b > 0, rx * rx + ry * ry};
                    }
            assert_int_equal(cnt[i], nw);
            assert_int_equal(s->nnb[i], 1 + nw);
            nbr *g = got + at[i];
            qsort(g, (size_t)nw, sizeof *g, cmp_nbr);
            qsort(want, (size_t)nw, sizeof *want, cmp_nbr);
            double psi = khsph__kernel_w(&s->kern, 0.0);
            for (int k = 0; k < nw; k++) {
                assert_int_equal(g[k].j, want[k].j);
                assert_int_equal(g[k].mir, want[k].mir);
                assert_true(fabs(g[k].r2 - want[k].r2) <= 1e-14);
                psi += khsph__kernel_w(&s->kern, sqrt(want[k].r2));
            }
            assert_true(fabs(A->psi[i] - psi) <= 1e-12 * psi);
        }
        free(cnt), free(got), free(at);
        khsph_destroy(s);
    }
}

/* The colour pass skips a particle when its 3 x 3 cell block holds one colour
 * value (forces.c, mark_interface): then every term C_j - C_i of its colour
 * gradient is 0.  Check that claim on the recorded half list: both ends of
 * every pair of two colours (mirror images included) are marked, every
 * unmarked particle's gradient is 0, and both marked and unmarked particles
 * exist. */
static void test_interface_marking(void **state)
{
    (void)state;
    enum { NP = 1600 };
    static double x[NP], y[NP];
    static int32_t ph[NP];
    scatter(NP, x, y, ph, 12345, 0);
    khsph_system *s = make_system(NP, x, y, ph, KHSPH_KERNEL_QUINTIC, 1.0);
    /* the set-up evaluation ran the passes on the state now committed in a */
    const khsph__parts *A = &s->a;
    int marked = 0, unmarked = 0, mixed_pairs = 0;
    for (int i = 0; i < NP; i++) {
        for (int64_t k = s->nboff[i]; k < owned_end(s, i); k++) {
            const int j = s->nbj[k] >> 4;
            if (A->phase[j] != A->phase[i]) {
                mixed_pairs++;
                assert_true(s->mixed[i] > 0.0 && s->mixed[j] > 0.0);
            }
        }
        if (s->mixed[i] > 0.0) {
            marked++;
            continue;
        }
        unmarked++;
        assert_true(s->gx[i] == 0.0 && s->gy[i] == 0.0 && s->nrel[i] == 0.0);
    }
    assert_true(marked > 0 && unmarked > 0 && mixed_pairs > 0);
    khsph_destroy(s);
}

/* The AVX2 candidate walk writes the same half list as the scalar walk, bit
 * for bit and in the same order, and so the same psi: random particles with
 * a clump (so the list grows and the lane-by-lane stores at the end of a
 * particle's room run often), phases across the periodic seam and at both
 * walls, the quintic and the Wendland kernel. */
static void test_simd_walk(void **state)
{
    (void)state;
    if (!khsph__simd_walk_available())
        skip();
    enum { NP = 2000 };
    static double x[NP], y[NP];
    static int32_t ph[NP];
    for (int kern = 0; kern < 2; kern++) {
        scatter(NP, x, y, ph, 777 + (uint64_t)kern, 1);
        khsph_system *s = make_system(NP, x, y, ph, kern ? KHSPH_KERNEL_WENDLAND2
                                                         : KHSPH_KERNEL_QUINTIC, 0.0);
        packed_list got[2];
        for (int pass = 0; pass < 2; pass++) {
            s->scalar_walk = pass; /* 0: AVX2, 1: scalar */
            assert_int_equal(khsph__grow_neighbours(s, 8), KHSPH_OK); /* room for 8 only */
            assert_int_equal(khsph__pass_density(s, &s->a), KHSPH_OK);
            assert_entries_disjoint(s);
            got[pass] = pack_list(s);
        }
        assert_packed_equal(&got[0], &got[1]);
        for (int pass = 0; pass < 2; pass++)
            free_packed(&got[pass]);
        khsph_destroy(s);
    }
}

/* The list's layout (forces.c): each thread appends to its part of the
 * list.  The same list (each particle's entries in order, W and F), psi and
 * neighbour counts come out for 1, 2 and 3 threads and from a pass whose
 * parts were too small for its pairs (set to 64 entries each): that pass
 * lays the list out again from a counting walk, once; a pass that fits does
 * not. */
static void test_list_layout(void **state)
{
    (void)state;
    enum { NP = 2000 };
    static double x[NP], y[NP];
    static int32_t ph[NP];
    scatter(NP, x, y, ph, 999, 1);
    khsph_system *s = make_system(NP, x, y, ph, KHSPH_KERNEL_QUINTIC, 0.0);
    assert_int_equal(khsph__pass_density(s, &s->a), KHSPH_OK);
    packed_list ref = pack_list(s);
    for (int threads = 1; threads <= 3; threads++) {
        assert_int_equal(khsph_set(s, KHSPH_P_THREADS, threads), KHSPH_OK);
        assert_int_equal(khsph__pass_density(s, &s->a), KHSPH_OK); /* laid out for the team */
        int64_t layouts = s->list_layouts;
        assert_int_equal(khsph__pass_density(s, &s->a), KHSPH_OK); /* fits: no new layout */
        assert_int_equal(s->list_layouts, layouts);
        packed_list fit = pack_list(s);
        assert_packed_equal(&ref, &fit);
        free_packed(&fit);
        for (int t = 0; t <= s->list_threads; t++)
            s->listbase[t] = 64 * t; /* parts of 64 entries: every thread outgrows its part */
        assert_int_equal(khsph__pass_density(s, &s->a), KHSPH_OK);
        assert_int_equal(s->list_layouts, layouts + 1);
        assert_entries_disjoint(s);
        packed_list redone = pack_list(s);
        assert_packed_equal(&ref, &redone);
        free_packed(&redone);
    }
    free_packed(&ref);
    khsph_destroy(s);
}

static void test_too_small(void **state)
{
    (void)state;
    khsph__cells C;
    assert_int_equal(khsph__cells_init(&C, 1.0, 1.0, 0.34, 10), KHSPH_ERR_RANGE);
    assert_int_equal(khsph__cells_init(&C, 1.0, 0.3, 0.2, 10), KHSPH_ERR_RANGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_square_box),
        cmocka_unit_test(test_minimal_grid),
        cmocka_unit_test(test_too_small),
        cmocka_unit_test(test_half_list),
        cmocka_unit_test(test_interface_marking),
        cmocka_unit_test(test_simd_walk),
        cmocka_unit_test(test_list_layout),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
