/* forces.c -- the particle-pair passes of a step:
 *   density     psi_i = sum_j W_ij                          (eq. 3, 7)
 *   colour      grad C_i = sum_j (C_j - C_i)/psibar grad W   (eq. 14), normals (eq. 13)
 *   curvature   kappa_i = sum_j n_ij . grad W / psibar       (eq. 15)
 *   forces      pressure + artificial viscosity + gravity + CSF (eq. 8-12)
 *   xsph        v*_i = v_i + eps sum_j (v_j - v_i) W_ij / psibar (eq. 19)
 *
 * Every pass is a gather over particles i (each writes only its own values,
 * so the result does not depend on the thread count), walks the 3x3 cells
 * around i's cell, and is compiled once per kernel: the kernel type is a
 * compile-time constant in each instance, so no switch or function pointer
 * runs per particle pair.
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

/* The pair-loop skeleton.  INIT runs once per particle i; PAIR once per
 * neighbour image j within the support, with rx, ry (r_i - r_j'), r2, q = r/h,
 * ys (y sign), mir (ghost flag) and j in scope; FINISH once per i. */
#define KHSPH__PAIRS(s, P, INIT, PAIR, FINISH)                                              \
    do {                                                                                    \
        const khsph__cells *C_ = &(s)->cells;                                               \
        const int ncell_ = C_->ncx * C_->ncy;                                               \
        const double L_ = (s)->L, H_ = (s)->H, sup2_ = (s)->kern.support * (s)->kern.support; \
        const double ih_ = (s)->kern.inv_h;                                                 \
        const int nth_ = (int)(s)->param[KHSPH_P_THREADS];                                  \
        (void)nth_;                                                                         \
        _Pragma("omp parallel for schedule(static) num_threads(nth_)")                      \
        for (int cell_ = 0; cell_ < ncell_; cell_++) {                                      \
            khsph__nref nb_[9];                                                                    \
            khsph__neighbour_cells(C_, L_, H_, cell_, nb_);                                        \
            for (int i = C_->start[cell_]; i < C_->start[cell_ + 1]; i++) {                 \
                const double xi = (P)->x[i], yi = (P)->y[i];                                \
                INIT;                                                                       \
                for (int k_ = 0; k_ < 9; k_++) {                                            \
                    const double sx = nb_[k_].sx, ys = nb_[k_].ys, yo = nb_[k_].yo;          \
                    const double mir = nb_[k_].mir;                                         \
                    (void)mir;                                                              \
                    const int j1_ = C_->start[nb_[k_].cell + 1];                            \
                    for (int j = C_->start[nb_[k_].cell]; j < j1_; j++) {                   \
                        const double rx = xi - ((P)->x[j] + sx);                            \
                        const double ry = yi - (ys * (P)->y[j] + yo);                       \
                        const double r2 = rx * rx + ry * ry;                                \
                        if (r2 >= sup2_)                                                    \
                            continue;                                                       \
                        const double q = sqrt(r2) * ih_;                                    \
                        PAIR;                                                               \
                    }                                                                       \
                }                                                                           \
                FINISH;                                                                     \
            }                                                                               \
        }                                                                                   \
    } while (0)

#if defined(__GNUC__)
#define KHSPH__INLINE static inline __attribute__((always_inline))
#else
#define KHSPH__INLINE static inline
#endif

/* Instantiate FN(s, P, type) once per kernel type. */
#define KHSPH__DISPATCH(FN, s, P)                      \
    do {                                               \
        if ((s)->kern.type == KHSPH_KERNEL_QUINTIC)    \
            FN((s), (P), KHSPH_KERNEL_QUINTIC);        \
        else                                           \
            FN((s), (P), KHSPH_KERNEL_WENDLAND2);      \
    } while (0)

/* ---- density ---- */
KHSPH__INLINE void density_impl(khsph_system *s, khsph__parts *P, const int type)
{
    const double norm = s->kern.norm;
    double *psi = P->psi;
    int32_t *nnb = s->nnb;
    KHSPH__PAIRS(s, P, double sum = 0.0; int32_t cnt = 0,
                 {
                     sum += khsph__w(type, norm, q);
                     cnt++;
                 },
                 {
                     psi[i] = sum;
                     nnb[i] = cnt;
                 });
}

void khsph__pass_density(khsph_system *s, khsph__parts *P)
{
    KHSPH__DISPATCH(density_impl, s, P);
}

void khsph__eos(khsph_system *s, khsph__parts *P)
{
    const double c2 = s->c * s->c, p0 = s->p0, r1 = s->rho1, dr = s->rho2 - s->rho1;
    const int n = (int)s->n, nth = (int)s->param[KHSPH_P_THREADS];
    (void)nth;
#pragma omp parallel for schedule(static) num_threads(nth)
    for (int i = 0; i < n; i++) {
        double rho = P->m[i] * P->psi[i];
        double p = p0 + c2 * (rho - (r1 + dr * P->colour[i]));
        P->rho[i] = rho;
        P->p[i] = p;
        s->pterm[i] = p / (P->psi[i] * P->psi[i]);
    }
}

/* ---- colour gradient and normals ---- */
KHSPH__INLINE void colour_impl(khsph_system *s, khsph__parts *P, const int type)
{
    const double norm = s->kern.norm, ih2 = s->kern.inv_h * s->kern.inv_h;
    const double thr = s->param[KHSPH_P_NORMAL_THRESHOLD] * s->kern.inv_h;
    const double *psi = P->psi, *col = P->colour;
    double *gx = s->gx, *gy = s->gy, *nxn = s->nxn, *nyn = s->nyn, *nrel = s->nrel;
    KHSPH__PAIRS(
        s, P, double sx_ = 0.0; double sy_ = 0.0; const double ci = col[i]; const double pi = psi[i],
        {
            double w = (col[j] - ci) * 2.0 / (pi + psi[j]) * khsph__f(type, norm, ih2, q);
            sx_ += w * rx;
            sy_ += w * ry;
        },
        {
            gx[i] = sx_;
            gy[i] = sy_;
            double g = sqrt(sx_ * sx_ + sy_ * sy_);
            int ok = g > thr;
            nrel[i] = ok ? 1.0 : 0.0;
            nxn[i] = ok ? sx_ / g : 0.0;
            nyn[i] = ok ? sy_ / g : 0.0;
        });
}

void khsph__pass_colour(khsph_system *s, khsph__parts *P)
{
    KHSPH__DISPATCH(colour_impl, s, P);
}

/* ---- curvature ----
 * kappa_i = -div n at i from neighbours with reliable normals, renormalised by
 * the kernel sum over those neighbours (Morris 2000), so that the partial
 * support near the edge of the interface band does not bias the estimate.
 * Particles with unreliable normals get kappa = 0 and no surface force. */
KHSPH__INLINE void curvature_impl(khsph_system *s, khsph__parts *P, const int type)
{
    const double norm = s->kern.norm, ih2 = s->kern.inv_h * s->kern.inv_h;
    const double *psi = P->psi, *nxn = s->nxn, *nyn = s->nyn, *nrel = s->nrel;
    double *kappa = s->kappa;
    KHSPH__PAIRS(
        s, P, double num = 0.0; double den = 0.0; const double nxi = nxn[i];
        const double nyi = nyn[i]; const double pi = psi[i],
        {
            double vj = nrel[j] * 2.0 / (pi + psi[j]);
            double dot = (nxi - nxn[j]) * rx + (nyi - ys * nyn[j]) * ry;
            num += vj * dot * khsph__f(type, norm, ih2, q);
            den += vj * khsph__w(type, norm, q);
        },
        kappa[i] = (nrel[i] > 0.0 && den > 0.0) ? num / den : 0.0);
}

void khsph__pass_curvature(khsph_system *s, khsph__parts *P)
{
    KHSPH__DISPATCH(curvature_impl, s, P);
}

/* ---- momentum (eq. 9) ----
 * a_i = g + F_sigma_i/m_i - (1/m_i) sum_j [(p_i/psi_i^2 + p_j/psi_j^2) + Pi_ij] grad_i W_ij
 * Pi_ij = -8 mu_ij (v_ij . r_ij) / (psi_i psi_j (r_ij^2 + eps h^2)),
 * mu_ij harmonic mean of mu = alpha h c rho / 8, eps = 1e-4 as in the paper.
 * F_sigma_i = sigma kappa_i grad C_i / psi_i (force per particle from the
 * force per volume of eq. 12).  The viscous term is compiled out when
 * alpha = 0, the surface force when sigma = 0 (its two passes are skipped
 * too) and the ghosts' hydrostatic term when g = 0. */
KHSPH__INLINE void forces_impl(khsph_system *s, khsph__parts *P, const int type, const int visc,
                               const int tension, const int grav)
{
    const double norm = s->kern.norm, ih2 = s->kern.inv_h * s->kern.inv_h;
    const double h = s->kern.h, eps_h2 = 1e-4 * h * h;
    const double ahc = s->param[KHSPH_P_ALPHA] * h * s->c; /* 8 mu / rho */
    const double g = s->g, sigma = s->sigma;
    const double *psi = P->psi, *rho = P->rho, *vx = P->vx, *vy = P->vy, *pt = s->pterm;
    const double *y = P->y, *m = P->m, *kappa = s->kappa, *gx = s->gx, *gy = s->gy;
    double *ax = P->ax, *ay = P->ay;
    KHSPH__PAIRS(
        s, P, double fx = 0.0; double fy = 0.0; const double pti = pt[i]; const double vxi = vx[i];
        const double vyi = vy[i]; const double rhoi = rho[i]; const double psii = psi[i],
        {
            double f = khsph__f(type, norm, ih2, q);
            double pij = pti + pt[j];
            /* hydrostatic increment of a ghost's pressure, wall-normal only */
            double pe = grav ? mir * rho[j] * g * (y[j] - (ys * y[j] + yo)) / (psi[j] * psi[j])
                             : 0.0;
            if (visc) {
                double vdotr = (vxi - vx[j]) * rx + (vyi - ys * vy[j]) * ry;
                double mu8 = ahc * 2.0 * rhoi * rho[j] / (rhoi + rho[j]);
                pij -= mu8 * vdotr / (psii * psi[j] * (r2 + eps_h2));
            }
            fx -= pij * f * rx;
            fy -= (pij + pe) * f * ry;
        },
        {
            double im = 1.0 / m[i];
            double axi = fx * im;
            double ayi = fy * im - g;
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
KHSPH__INLINE void forces_grav(khsph_system *s, khsph__parts *P, const int type, const int visc,
                               const int tension)
{
    if (s->g > 0.0)
        forces_impl(s, P, type, visc, tension, 1);
    else
        forces_impl(s, P, type, visc, tension, 0);
}

KHSPH__INLINE void forces_kernel(khsph_system *s, khsph__parts *P, const int type)
{
    int visc = s->param[KHSPH_P_ALPHA] > 0.0, tension = s->sigma > 0.0;
    if (visc && tension)
        forces_grav(s, P, type, 1, 1);
    else if (visc)
        forces_grav(s, P, type, 1, 0);
    else if (tension)
        forces_grav(s, P, type, 0, 1);
    else
        forces_grav(s, P, type, 0, 0);
}

void khsph__pass_forces(khsph_system *s, khsph__parts *P)
{
    KHSPH__DISPATCH(forces_kernel, s, P);
}

/* ---- XSPH ---- */
KHSPH__INLINE void xsph_impl(khsph_system *s, khsph__parts *P, const int type)
{
    const double norm = s->kern.norm, eps = s->param[KHSPH_P_XSPH_EPSILON];
    const double *psi = P->psi, *vx = P->vx, *vy = P->vy;
    double *vxs = s->vxs, *vys = s->vys;
    KHSPH__PAIRS(
        s, P, double sx_ = 0.0; double sy_ = 0.0; const double vxi = vx[i]; const double vyi = vy[i];
        const double pi = psi[i],
        {
            double w = khsph__w(type, norm, q) * 2.0 / (pi + psi[j]);
            sx_ += w * (vx[j] - vxi);
            sy_ += w * (ys * vy[j] - vyi);
        },
        {
            vxs[i] = vxi + eps * sx_;
            vys[i] = vyi + eps * sy_;
        });
}

void khsph__pass_xsph(khsph_system *s, khsph__parts *P)
{
    KHSPH__DISPATCH(xsph_impl, s, P);
}
