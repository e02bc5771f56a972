/* cells.c -- the cell list: a uniform grid of cells no smaller than the
 * kernel support, so the neighbours of a particle lie in its own cell and the
 * eight around it.  Particles are kept sorted by cell (stable counting sort),
 * so a cell's particles are contiguous and neighbours are near in memory.
 * Columns wrap (periodic in x); rows stop at the walls, where the pair loops
 * use mirrored copies of the first and last rows (see forces.c).
 *
 * The pair passes take each pair once, from the cell that owns it, and add
 * its terms to both particles (forces.c).  A cell writes only to its own row
 * and the row above, to its own column and its neighbours': so rows are cut
 * into an even number of segments of at least 4 cells (at most 16 segments,
 * one when the row is shorter than 8 cells), and the pair passes run in four
 * phases, the even segments of the even rows, the odd segments of the even
 * rows, then the same of the odd rows.  The segments of a phase touch
 * disjoint particles and run in parallel, each one's cells in order by one
 * thread, so every particle receives its terms in the same order for any
 * thread count, and a phase has enough segments to keep the threads busy. */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

int khsph__cells_init(khsph__cells *c, double L, double H, double support, size_t n)
{
    c->ncx = (int)floor(L / support);
    c->ncy = (int)floor(H / support);
    if (c->ncx < 3 || c->ncy < 2)
        return KHSPH_ERR_RANGE;
    c->nseg = c->ncx / 4 - (c->ncx / 4) % 2;
    c->nseg = c->nseg < 2 ? 1 : (c->nseg > 16 ? 16 : c->nseg);
    c->hist = NULL;
    c->hist_room = 0;
    c->csx = L / c->ncx;
    c->csy = H / c->ncy;
    size_t nc = (size_t)c->ncx * (size_t)c->ncy;
    c->start = calloc(nc + 1, sizeof *c->start);
    c->cell_of = calloc(n ? n : 1, sizeof *c->cell_of);
    c->perm = calloc(n ? n : 1, sizeof *c->perm);
    c->lo = calloc(nc, sizeof *c->lo);
    c->hi = calloc(nc, sizeof *c->hi);
    if (!c->start || !c->cell_of || !c->perm || !c->lo || !c->hi) {
        khsph__cells_free(c);
        return KHSPH_ERR_NOMEM;
    }
    return KHSPH_OK;
}

void khsph__cells_free(khsph__cells *c)
{
    free(c->start);
    free(c->hist);
    c->hist = NULL;
    c->hist_room = 0;
    free(c->cell_of);
    free(c->perm);
    free(c->lo);
    free(c->hi);
    c->start = c->cell_of = c->perm = NULL;
    c->lo = c->hi = NULL;
}

/* A stable counting sort in parallel: each of nth threads bins a contiguous
 * chunk of the particles into its own histogram; a cell's particles from
 * chunk t go after those of the chunks before, so perm is the serial sort's
 * for any nth.  The histograms are allocated first (khsph__cells_reserve), so
 * the sort itself cannot fail and runs inside its caller's parallel region. */
int khsph__cells_reserve(khsph__cells *c, int nth)
{
    const size_t need = (size_t)(nth < 1 ? 1 : nth) * (size_t)c->ncx * (size_t)c->ncy;
    if (need > c->hist_room) {
        int *h = realloc(c->hist, need * sizeof *h);
        if (!h)
            return KHSPH_ERR_NOMEM;
        c->hist = h;
        c->hist_room = need;
    }
    return KHSPH_OK;
}

void khsph__cells_sort_team(khsph__cells *c, const double *x, const double *y, size_t n, int t,
                            int nt)
{
    const int ncx = c->ncx, ncy = c->ncy, nc = ncx * ncy, ni = (int)n;
    const double ix = 1.0 / c->csx, iy = 1.0 / c->csy;
    int i0, i1;
    khsph__thread_items(ni, t, nt, &i0, &i1);
    int *hist = c->hist, *cell_of = c->cell_of, *start = c->start, *perm = c->perm;
    int *mine = hist + (size_t)t * (size_t)nc;
    for (int k = 0; k < nc; k++)
        mine[k] = 0;
    for (int i = i0; i < i1; i++) {
        int cx = (int)(x[i] * ix), cy = (int)(y[i] * iy);
        cx = cx < 0 ? 0 : (cx >= ncx ? ncx - 1 : cx);
        cy = cy < 0 ? 0 : (cy >= ncy ? ncy - 1 : cy);
        const int cell = cy * ncx + cx;
        cell_of[i] = cell;
        mine[cell]++;
    }
#pragma omp barrier
#pragma omp single
    {
        /* cell starts, and each chunk's first slot in each cell */
        int at = 0;
        for (int k = 0; k < nc; k++) {
            start[k] = at;
            for (int q = 0; q < nt; q++) {
                const int m = hist[(size_t)q * (size_t)nc + k];
                hist[(size_t)q * (size_t)nc + k] = at;
                at += m;
            }
        }
        start[nc] = at;
    }
    for (int i = i0; i < i1; i++)
        perm[mine[cell_of[i]]++] = i;
}

int khsph__cells_sort(khsph__cells *c, const double *x, const double *y, size_t n, int nth)
{
    nth = nth < 1 ? 1 : nth;
    if (khsph__cells_reserve(c, nth) != KHSPH_OK)
        return KHSPH_ERR_NOMEM;
#pragma omp parallel num_threads(nth)
    {
        int t, nt;
        khsph__team(&t, &nt);
        khsph__cells_sort_team(c, x, y, n, t, nt);
    }
    return KHSPH_OK;
}

void khsph__neighbour_cells(const khsph__cells *c, double L, double H, int cell,
                            khsph__nref nb[9])
{
    const int ncx = c->ncx, ncy = c->ncy, cx = cell % ncx, cy = cell / ncx;
    int k = 0;
    for (int oy = -1; oy <= 1; oy++) {
        int row = cy + oy, my = 0;
        double ys = 1.0, yo = 0.0, mir = 0.0;
        if (row < 0) { /* below the bottom wall: mirror image of row 0 */
            row = 0, ys = -1.0, mir = 1.0, my = 1;
        } else if (row >= ncy) { /* above the top wall: mirror of the top row */
            row = ncy - 1, ys = -1.0, yo = 2.0 * H, mir = 1.0, my = 2;
        }
        for (int ox = -1; ox <= 1; ox++) {
            int col = cx + ox, mx = 0;
            double sx = 0.0;
            if (col < 0)
                col += ncx, sx = -L, mx = 1;
            else if (col >= ncx)
                col -= ncx, sx = L, mx = 2;
            nb[k++] = (khsph__nref){row * ncx + col, sx, ys, yo, mir, mx + 3 * my};
        }
    }
}

void khsph__images_init(khsph__images *im, double L, double H)
{
    const double sx[3] = {0.0, -L, L}, ys[3] = {1.0, -1.0, -1.0}, yo[3] = {0.0, 0.0, 2.0 * H};
    for (int my = 0; my < 3; my++)
        for (int mx = 0; mx < 3; mx++) {
            int c = mx + 3 * my;
            im->sx[c] = sx[mx];
            im->ys[c] = ys[my];
            im->yo[c] = yo[my];
            im->mir[c] = my ? 1.0 : 0.0;
        }
}
