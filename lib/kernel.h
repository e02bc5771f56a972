/* kernel.h -- inline kernel evaluators for the pair loops.
 *
 * A kernel is data (khsph__kernel); the evaluators below are static inline and
 * are called with a compile-time kernel type from the pass templates, so each
 * pass is compiled once per kernel and no switch or function pointer sits in a
 * pair loop.  Both return 0 outside the support without a branch on the
 * polynomial pieces (clamped terms), which keeps the loops vectorisable.
 *
 * Quintic spline (Morris 1996), q = r/h, support 3h, 2D norm 7/(478 pi h^2):
 *   W = norm [ (3-q)^5_+ - 6 (2-q)^5_+ + 15 (1-q)^5_+ ]
 * Wendland C2 (2D), support 2h, norm 7/(4 pi h^2):
 *   W = norm (1 - q/2)^4_+ (2q + 1)
 * F(r) = (dW/dr)/r, so grad_i W_ij = (r_i - r_j) F(r_ij).
 */
#ifndef KHSPH_KERNEL_H
#define KHSPH_KERNEL_H

#include <math.h>

#include "internal.h"

/* max(a, 0) without a branch: 0.5 (a + |a|) is exact (a + a = 2a and the
 * halving are exact; a + |a| = 0 for a <= 0), so bit for bit a > 0 ? a : 0.
 * Compilers turn the conditional form into a branch ahead of the products
 * that follow it, which mispredicts at random across the kernel's pieces. */
static inline double khsph__pos(double a) { return 0.5 * (a + fabs(a)); }

static inline double khsph__p4(double a) { double a2 = a * a; return a2 * a2; }

/* W(q) with q = r/h and the kernel's norm. */
static inline double khsph__w(int type, double norm, double q)
{
    if (type == KHSPH_KERNEL_QUINTIC) {
        double a = khsph__pos(3.0 - q), b = khsph__pos(2.0 - q), c = khsph__pos(1.0 - q);
        return norm * (khsph__p4(a) * a - 6.0 * khsph__p4(b) * b + 15.0 * khsph__p4(c) * c);
    } else {
        double a = khsph__pos(1.0 - 0.5 * q);
        return norm * khsph__p4(a) * (2.0 * q + 1.0);
    }
}

/* F = (dW/dr)/r with q = r/h, inv_h2 = 1/h^2. */
static inline double khsph__f(int type, double norm, double inv_h2, double q)
{
    if (type == KHSPH_KERNEL_QUINTIC) {
        double a = khsph__pos(3.0 - q), b = khsph__pos(2.0 - q), c = khsph__pos(1.0 - q);
        double dwdq = -5.0 * khsph__p4(a) + 30.0 * khsph__p4(b) - 75.0 * khsph__p4(c);
        /* dW/dq -> 0 linearly as q -> 0, so dW/dq / q is finite; the guard only
         * avoids 0/0 for coincident particles, whose r_ij is 0 anyway. */
        return norm * inv_h2 * dwdq / (q > 1e-12 ? q : 1e-12);
    } else {
        double a = khsph__pos(1.0 - 0.5 * q);
        return -5.0 * norm * inv_h2 * a * a * a;
    }
}

#endif
