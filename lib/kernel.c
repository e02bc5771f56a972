/* kernel.c -- kernel set-up and scalar evaluation. */
#include "kernel.h"

#include <math.h>

int khsph__kernel_init(khsph__kernel *k, int type, double h)
{
    if (!(h > 0.0) || !isfinite(h))
        return KHSPH_ERR_RANGE;
    k->type = type;
    k->h = h;
    k->inv_h = 1.0 / h;
    switch (type) {
    case KHSPH_KERNEL_QUINTIC:
        k->support = 3.0 * h;
        k->norm = 7.0 / (478.0 * KHSPH__PI * h * h);
        return KHSPH_OK;
    case KHSPH_KERNEL_WENDLAND2:
        k->support = 2.0 * h;
        k->norm = 7.0 / (4.0 * KHSPH__PI * h * h);
        return KHSPH_OK;
    default:
        return KHSPH_ERR_RANGE;
    }
}

double khsph__kernel_w(const khsph__kernel *k, double r)
{
    return khsph__w(k->type, k->norm, r * k->inv_h);
}

double khsph__kernel_f(const khsph__kernel *k, double r)
{
    return khsph__f(k->type, k->norm, k->inv_h * k->inv_h, r * k->inv_h);
}

double khsph__lattice_psi(const khsph__kernel *k, double dx)
{
    int m = (int)ceil(k->support / dx) + 1;
    double sum = 0.0;
    for (int j = -m; j <= m; j++)
        for (int i = -m; i <= m; i++)
            sum += khsph__kernel_w(k, dx * sqrt((double)(i * i + j * j)));
    return sum;
}
