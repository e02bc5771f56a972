/* test_cells.c -- unit: the cell list's neighbour images equal a brute-force
 * search over every periodic and mirrored image, across the periodic seam and
 * next to both walls; the interface marking that lets the colour pass skip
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
    khsph__cells_sort(&C, x, y, N);
    /* perm is a permutation and cells are contiguous and in order */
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

/* The colour pass skips a particle when its 3 x 3 cell block holds one colour
 * value (forces.c, mark_interface): then every term C_j - C_i of its colour
 * gradient is 0.  Check that claim on the recorded neighbour list: random
 * positions, phase 2 in a disc across the periodic seam, a band on the
 * bottom wall and a patch under the top wall; every unmarked particle's
 * neighbours (mirror images included) have its colour, its gradient is 0,
 * and both marked and unmarked particles exist. */
static void test_interface_marking(void **state)
{
    (void)state;
    enum { NP = 1600 };
    static double x[NP], y[NP], v0[NP];
    static int32_t ph[NP];
    uint64_t seed = 12345;
    for (int k = 0; k < NP; k++) {
        x[k] = rnd(&seed);
        y[k] = 0.01 + 0.98 * rnd(&seed);
        double dxs = fabs(x[k] - 0.02) < 0.5 ? x[k] - 0.02 : x[k] - 1.02; /* across x = 0 */
        int disc = hypot(dxs, y[k] - 0.5) < 0.15;
        ph[k] = disc || y[k] < 0.08 || (y[k] > 0.93 && x[k] > 0.6 && x[k] < 0.7) ? 2 : 1;
    }
    khsph_system *s = NULL;
    assert_int_equal(khsph_create(&s), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_NX, 40), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SIGMA, 1.0), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SOUND_SPEED, 2.0), KHSPH_OK);
    assert_int_equal(khsph_set_particles(s, NP, x, y, v0, v0, ph, NULL), KHSPH_OK);
    /* the set-up evaluation ran the passes on the state now committed in a */
    const khsph__parts *A = &s->a;
    int marked = 0, unmarked = 0;
    for (int i = 0; i < NP; i++) {
        if (s->mixed[i] > 0.0) {
            marked++;
            continue;
        }
        unmarked++;
        const size_t o = (size_t)i * (size_t)s->nbcap;
        assert_true(s->nnb[i] > 0 && s->nnb[i] <= s->nbcap);
        for (int k = 0; k < s->nnb[i]; k++)
            assert_true(A->colour[s->nbj[o + k] >> 4] == A->colour[i]);
        assert_true(s->gx[i] == 0.0 && s->gy[i] == 0.0 && s->nrel[i] == 0.0);
    }
    assert_true(marked > 0 && unmarked > 0);
    khsph_destroy(s);
}

/* The AVX2 candidate walk writes the same neighbour list as the scalar walk,
 * bit for bit and in the same order: random particles with a clump (more
 * neighbours than the list's room, so the lane-by-lane stores near the end of
 * a particle's room and the list's growth run), phases across the periodic
 * seam and at both walls, the quintic and the Wendland kernel. */
static void test_simd_walk(void **state)
{
    (void)state;
    if (!khsph__simd_walk_available())
        skip();
    enum { NP = 2000 };
    static double x[NP], y[NP], v0[NP];
    static int32_t ph[NP];
    for (int kern = 0; kern < 2; kern++) {
        uint64_t seed = 777 + (uint64_t)kern;
        for (int k = 0; k < NP; k++) {
            x[k] = rnd(&seed);
            y[k] = 0.005 + 0.99 * rnd(&seed);
            if (k < 150) { /* a clump near the seam and the bottom wall */
                x[k] = 0.99 + 0.02 * rnd(&seed);
                x[k] -= x[k] >= 1.0 ? 1.0 : 0.0;
                y[k] = 0.001 + 0.03 * rnd(&seed);
            }
            ph[k] = y[k] < 0.5 ? 1 : 2;
        }
        khsph_system *s = NULL;
        assert_int_equal(khsph_create(&s), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_OK);
    assert_int_equal(khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_NX, 40), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_KERNEL, kern ? KHSPH_KERNEL_WENDLAND2
                                                           : KHSPH_KERNEL_QUINTIC), KHSPH_OK);
        assert_int_equal(khsph_set(s, KHSPH_P_SOUND_SPEED, 2.0), KHSPH_OK);
        assert_int_equal(khsph_set_particles(s, NP, x, y, v0, v0, ph, NULL), KHSPH_OK);
        int32_t *cnt[2], *nbj[2];
        double *w[2], *f[2], *psi[2];
        int cap[2];
        for (int pass = 0; pass < 2; pass++) {
            s->scalar_walk = pass; /* 0: AVX2, 1: scalar */
            assert_int_equal(khsph__grow_neighbours(s, 8), KHSPH_OK); /* room for 8 only */
            assert_int_equal(khsph__pass_density(s, &s->a), KHSPH_OK);
            assert_true(s->nbcap > 8); /* the list grew: the clump exceeded the room */
            int most = 0;
            for (int i = 0; i < NP; i++)
                most = s->nnb[i] > most ? s->nnb[i] : most;
            /* room for exactly the most: the densest particles' last entries
             * are stored lane by lane */
            assert_int_equal(khsph__grow_neighbours(s, most), KHSPH_OK);
            assert_int_equal(khsph__pass_density(s, &s->a), KHSPH_OK);
            assert_int_equal(s->nbcap, most);
            cap[pass] = s->nbcap;
            const size_t slots = (size_t)s->nbcap * NP;
            cnt[pass] = malloc(NP * sizeof(int32_t));
            nbj[pass] = calloc(slots, sizeof(int32_t));
            w[pass] = calloc(slots, sizeof(double));
            f[pass] = calloc(slots, sizeof(double));
            psi[pass] = malloc(NP * sizeof(double));
            assert_non_null(cnt[pass] && nbj[pass] && w[pass] && f[pass] && psi[pass]);
            memcpy(cnt[pass], s->nnb, NP * sizeof(int32_t));
            memcpy(psi[pass], s->a.psi, NP * sizeof(double));
            for (int i = 0; i < NP; i++) {
                const size_t o = (size_t)i * (size_t)s->nbcap;
                memcpy(nbj[pass] + o, s->nbj + o, (size_t)s->nnb[i] * sizeof(int32_t));
                memcpy(w[pass] + o, s->nbw + o, (size_t)s->nnb[i] * sizeof(double));
                memcpy(f[pass] + o, s->nbf + o, (size_t)s->nnb[i] * sizeof(double));
            }
        }
        assert_int_equal(cap[0], cap[1]);
        const size_t slots = (size_t)cap[0] * NP;
        assert_memory_equal(cnt[0], cnt[1], NP * sizeof(int32_t));
        assert_memory_equal(nbj[0], nbj[1], slots * sizeof(int32_t));
        assert_memory_equal(w[0], w[1], slots * sizeof(double));
        assert_memory_equal(f[0], f[1], slots * sizeof(double));
        assert_memory_equal(psi[0], psi[1], NP * sizeof(double));
        for (int pass = 0; pass < 2; pass++)
            free(cnt[pass]), free(nbj[pass]), free(w[pass]), free(f[pass]), free(psi[pass]);
        khsph_destroy(s);
    }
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
        cmocka_unit_test(test_interface_marking),
        cmocka_unit_test(test_simd_walk),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
