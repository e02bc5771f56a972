/* cells.c -- the cell list: a uniform grid of cells no smaller than the
 * kernel support, so the neighbours of a particle lie in its own cell and the
 * eight around it.  Particles are kept sorted by cell (stable counting sort),
 * so a cell's particles are contiguous and neighbours are near in memory.
 * Columns wrap (periodic in x); rows stop at the walls, where the pair loops
 * use mirrored copies of the first and last rows (see forces.c). */
#include "internal.h"

#include <math.h>
#include <stdlib.h>

int khsph__cells_init(khsph__cells *c, double L, double H, double support, size_t n)
{
    c->ncx = (int)floor(L / support);
    c->ncy = (int)floor(H / support);
    if (c->ncx < 3 || c->ncy < 2)
        return KHSPH_ERR_RANGE;
    c->csx = L / c->ncx;
    c->csy = H / c->ncy;
    size_t nc = (size_t)c->ncx * (size_t)c->ncy;
    c->start = calloc(nc + 1, sizeof *c->start);
    c->count = calloc(nc, sizeof *c->count);
    c->cell_of = calloc(n ? n : 1, sizeof *c->cell_of);
    c->perm = calloc(n ? n : 1, sizeof *c->perm);
    c->lo = calloc(nc, sizeof *c->lo);
    c->hi = calloc(nc, sizeof *c->hi);
    if (!c->start || !c->count || !c->cell_of || !c->perm || !c->lo || !c->hi) {
        khsph__cells_free(c);
        return KHSPH_ERR_NOMEM;
    }
    return KHSPH_OK;
}

void khsph__cells_free(khsph__cells *c)
{
    free(c->start);
    free(c->count);
    free(c->cell_of);
    free(c->perm);
    free(c->lo);
    free(c->hi);
    c->start = c->count = c->cell_of = c->perm = NULL;
    c->lo = c->hi = NULL;
}

void khsph__cells_sort(khsph__cells *c, const double *x, const double *y, size_t n)
{
    const int ncx = c->ncx, ncy = c->ncy, nc = ncx * ncy;
    const double ix = 1.0 / c->csx, iy = 1.0 / c->csy;
    for (int k = 0; k < nc; k++)
        c->count[k] = 0;
    for (size_t i = 0; i < n; i++) {
        int cx = (int)(x[i] * ix), cy = (int)(y[i] * iy);
        cx = cx < 0 ? 0 : (cx >= ncx ? ncx - 1 : cx);
        cy = cy < 0 ? 0 : (cy >= ncy ? ncy - 1 : cy);
        int cell = cy * ncx + cx;
        c->cell_of[i] = cell;
        c->count[cell]++;
    }
    c->start[0] = 0;
    for (int k = 0; k < nc; k++)
        c->start[k + 1] = c->start[k] + c->count[k];
    for (int k = 0; k < nc; k++)
        c->count[k] = c->start[k];
    for (size_t i = 0; i < n; i++)
        c->perm[c->count[c->cell_of[i]]++] = (int)i;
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
