/* internal.h -- private declarations shared by the translation units of
 * libkhsph.  Nothing here is API.  Names shared across files are khsph__*. */
#ifndef KHSPH_INTERNAL_H
#define KHSPH_INTERNAL_H

#include "khsph.h"

#include <math.h>
#ifdef _OPENMP
#include <omp.h>
#endif
#include <stdarg.h>
#include <stdint.h>

#define KHSPH__PI 3.14159265358979323846

/* ---- kernel (data; evaluated by the inline functions in kernel.h) ---- */
typedef struct khsph__kernel {
    int type;        /* khsph_kernel */
    double h;        /* smoothing length [m] */
    double support;  /* support radius [m]: 3h quintic, 2h Wendland C2 */
    double inv_h;
    double norm;     /* 2D normalisation / h^2 */
} khsph__kernel;

int khsph__kernel_init(khsph__kernel *k, int type, double h);
/* Kernel value and dW/dr / r at distance r (scalar entry points for tests
 * and set-up code; pair loops use kernel.h directly). */
double khsph__kernel_w(const khsph__kernel *k, double r);
double khsph__kernel_f(const khsph__kernel *k, double r);
/* Number density sum_j W of an infinite square lattice of spacing dx. */
double khsph__lattice_psi(const khsph__kernel *k, double dx);

/* ---- particle arrays (structure of arrays) ---- */
typedef struct khsph__parts {
    double *x, *y, *vx, *vy, *m;
    double *psi, *rho, *p, *ax, *ay;
    double *dye;          /* the passive dye C (used when dye = 1) */
    int32_t *phase, *id;
} khsph__parts;

/* ---- cell list ---- */
/* Cells of side >= kernel support tile the box; ncx columns (periodic),
 * ncy rows (walls at the bottom of row 0 and the top of row ncy-1).
 * Particles are stored sorted by cell: cell c holds [start[c], start[c+1]). */
typedef struct khsph__cells {
    int ncx, ncy;
    int nseg;         /* segments a row is cut into for the pair passes (cells.c) */
    double csx, csy;  /* cell sides */
    int *start;       /* ncx*ncy + 1 */
    int *cell_of;     /* per particle: its cell in the sort, then (from the density
                         pass to the next sort) the pairs it owns in the half list */
    int *perm;        /* new order: slot k takes old particle perm[k] */
    int *hist;        /* scratch of the sort: a histogram per thread */
    size_t hist_room;
    int32_t *lo, *hi; /* scratch, ncx*ncy: range of the phase in each cell */
} khsph__cells;

/* One of the 9 neighbour cells of a cell, as the pair loops see it: the
 * source cell and how its particles are imaged (periodic shift in x, mirror
 * in a wall). A neighbour image of particle j is
 * (x_j + sx, ys * y_j + yo) with vy -> ys * vy. */
typedef struct khsph__nref {
    int cell;
    double sx;  /* x shift of the image: 0 or +-L */
    double ys;  /* y sign: +1, or -1 for a mirror */
    double yo;  /* y offset: 0, or 2H for the top mirror */
    double mir; /* 1 for a mirrored (wall ghost) image, else 0 */
    int code;   /* the image as 0..8: x shift (0, -L, +L) + 3 * mirror (none, bottom, top) */
} khsph__nref;

/* Zeroed doubles after the end of each particle array (khsph__parts): the
 * AVX2 candidate walk (forces.c) reads up to three past a range's end. */
#define KHSPH__PAD 4

/* Image of a neighbour by its code (khsph__nref.code): x' = x + sx, y' = ys y + yo. */
typedef struct khsph__images {
    double sx[9], ys[9], yo[9], mir[9];
} khsph__images;
void khsph__images_init(khsph__images *im, double L, double H);

void khsph__neighbour_cells(const khsph__cells *c, double L, double H, int cell,
                            khsph__nref nb[9]);

/* The pair passes' work items (cells.c): phase p (0 to 3) holds the segments
 * of parity p & 1 of the rows of parity p >> 1; item q of a phase is the
 * cells [*c0, *c1) of one segment of one row. */
static inline int khsph__phase_items(const khsph__cells *c, int p)
{
    return ((c->ncy - (p >> 1) + 1) / 2) * ((c->nseg - (p & 1) + 1) / 2);
}
static inline void khsph__phase_item(const khsph__cells *c, int p, int q, int *c0, int *c1)
{
    const int ns = (c->nseg - (p & 1) + 1) / 2;
    const int row = (p >> 1) + 2 * (q / ns), seg = (p & 1) + 2 * (q % ns);
    *c0 = row * c->ncx + seg * c->ncx / c->nseg;
    *c1 = row * c->ncx + (seg + 1) * c->ncx / c->nseg;
}

/* This thread's number and its team's size inside a parallel region (0 and
 * 1 without OpenMP). */
static inline void khsph__team(int *t, int *nt)
{
#ifdef _OPENMP
    *t = omp_get_thread_num();
    *nt = omp_get_num_threads();
#else
    *t = 0;
    *nt = 1;
#endif
}

/* The items [*q0, *q1) of `items` that thread t of nt takes: a contiguous
 * share (a phase's items in the density pass, forces.c; particles in the
 * predictor and the cell sort, integrator.c). */
static inline void khsph__thread_items(int items, int t, int nt, int *q0, int *q1)
{
    *q0 = (int)((int64_t)items * t / nt);
    *q1 = (int)((int64_t)items * (t + 1) / nt);
}

int khsph__cells_init(khsph__cells *c, double L, double H, double support, size_t n);
void khsph__cells_free(khsph__cells *c);
/* Bin positions (x in [0,L), y clamped to the rows) and compute perm and
 * start (stable counting sort on nth threads: the same for any nth);
 * KHSPH_ERR_NOMEM when its histograms cannot be allocated. */
int khsph__cells_sort(khsph__cells *c, const double *x, const double *y, size_t n, int nth);
/* The same in two parts: room for the histograms of nth threads
 * (KHSPH_ERR_NOMEM), then the sort, called by every thread t of a team of
 * nt <= nth inside a parallel region (it binds thread t's share of the
 * particles, khsph__thread_items, then has a barrier; perm is complete after
 * the caller's next barrier). */
int khsph__cells_reserve(khsph__cells *c, int nth);
void khsph__cells_sort_team(khsph__cells *c, const double *x, const double *y, size_t n, int t,
                            int nt);

/* ---- the system ---- */
struct khsph_system {
    double param[KHSPH_P_COUNT_];           /* effective values (params.c)    */
    double user[KHSPH_P_COUNT_];            /* the caller's values            */
    unsigned char user_set[KHSPH_P_COUNT_]; /* set explicitly by the caller   */
    unsigned char source[KHSPH_P_COUNT_];   /* khsph_param_source of param    */
    char *msg;            /* KHSPH__MSG_LEN bytes; writable through a const handle */

    /* state */
    int have_particles;
    size_t n;
    khsph__parts a, b;    /* a is the committed state; b is the work buffer */
    /* scratch of a step; arrays that one step uses one after the other share
     * their memory (forces.c, integrator.c) */
    double *gx, *gy;      /* colour gradient; after the curvature pass, the
                             surface force per unit mass */
    double *nxn, *nyn;    /* unit normals (0 where unreliable) */
    double *vxs, *vys;    /* XSPH velocities: the memory of nxn, nyn */
    double *pterm;        /* p / psi^2; between steps, the sampling's scratch */
    double *dyedot;       /* the dye's dC/dt (khsph__pass_dye) */
    double *shiftbuf;     /* particle shifting's sums, 2 arrays of n (forces.c; allocated
                             at the first step that shifts, khsph__shift_reserve) */
    double *bulkterm;     /* the bulk's force pressure: each particle's own pair term
                             (forces.c; allocated at the first step, khsph__bulk_reserve) */
    uint8_t *nrel;        /* 1 where the normal is reliable, else 0 */
    uint8_t *mixed;       /* 1 where the 3 x 3 cell block holds two phases, else 0 */
    khsph__cells cells;
    khsph__kernel kern;

    /* constants fixed at set-up */
    double L, H, dx, rho1, rho2, c, p0, g, sigma;
    double vref;          /* the speed that scales c (set-up only: a restart does not keep it) */
    double c2_phase[2];   /* c_k^2 of the light (phase 1) and heavy (phase 2) fluid in the
                           * equation of state (sound_speed_rule) */
    double p0_lift;       /* p0's part set by background_pressure_rule [Pa] */
    /* the bulk's force pressure (khsph.h; khsph__set_p0 sets it): the band's
     * half-width b, the rest state's force pressure at H/2 and its slopes
     * above and below */
    double bulk_b, bulk_pi, bulk_above, bulk_below;
    double dt_first;      /* first time step (for collapse detection) */
    double reflections;   /* particles reflected at a wall since t = 0 (walls = reflect) */
    long flips;           /* reflections of the step being taken (counted once it succeeds) */
    void *arena;          /* the block holding every per-particle array (system.c) */
    int scalar_walk;      /* tests only: 1 makes the density pass take the scalar walk */

    int32_t *nnb;         /* neighbours of each particle at the last density pass
                             (itself and every neighbour and ghost) */
    /* the half list (forces.c): particle i owns entries [nboff[i], nboff[i] + nbn[i]),
     * nbn the memory of cells.cell_of; the entries that thread t of the density
     * pass writes are in [listbase[t], listbase[t + 1]) */
    int64_t *nboff;       /* n + 1 */
    size_t nbroom;        /* entries allocated */
    int64_t *listbase;    /* list_threads + 1 */
    int64_t *listpairs;   /* the pairs each thread's share had when the list was laid out */
    int list_threads;     /* the team the list is laid out for (0: none yet) */
    int list_room;        /* threads that listbase and listpairs have room for */
    int64_t list_layouts; /* times the list was laid out from a counting walk */
    int32_t *nbj;         /* j << 4 | image code */
    double *nbw, *nbf;    /* W, (dW/dr)/r */
    double *pairbuf;      /* the density pass's per-thread r^2 buffers (forces.c) */
    int32_t *pairjbuf;    /* and its per-thread code buffers, as long */
    size_t pairbuf_room;
    khsph__images img;
    double timer[KHSPH_TIMER_COUNT_];

    double t;
    int64_t steps;
    double dt_last;
    uint64_t generation;
    /* the largest |v|^2 and |a|^2 of the state a, found by the step that left
     * it; valid while generation == maxima_generation (khsph__compute_dt) */
    double max_v2, max_a2;
    uint64_t maxima_generation;

    /* the amplitude history (growth.c): hist_n rows of KHSPH_HIST_COUNT_ */
    double *hist;
    size_t hist_n, hist_cap;
    int64_t since_sample; /* steps since the last sample */
    double hist_peak;     /* largest sampled amplitude (stop_saturated) */
    int stop;             /* khsph_stop met, KHSPH_STOP_NONE until then */
};

/* messages (system.c) */
#define KHSPH__MSG_LEN 512
/* Record a message for the handle and return code.  Queries on a const
 * handle report through this too: the message buffer is not part of the
 * handle's logical state (as sqlite3_errmsg). */
int khsph__fail(const khsph_system *s, int code, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
void khsph__clear(const khsph_system *s);

/* parameters (params.c) */
/* Every parameter at its default or preset value, none set by the caller. */
void khsph__params_init(khsph_system *s);
/* Effective values and sources exactly as recorded (a checkpoint); the
 * caller's values are those whose source is the caller. */
void khsph__params_restore(khsph_system *s, const double *value, const unsigned char *source);
int khsph__param_valid(khsph_param p);

/* memory (system.c) */
int khsph__alloc_particles(khsph_system *s, size_t n);
void khsph__free_state(khsph_system *s);

/* forces (forces.c): every pass reads buffer `b` sorted by cells.  The
 * density pass builds the half list the others read (each pair once, owned
 * by one of its particles); it fails only when the list cannot grow
 * (KHSPH_ERR_NOMEM). */
int khsph__pass_density(khsph_system *s, khsph__parts *P);
int khsph__simd_walk_available(void); /* 1 where the density pass walks in AVX2 */
/* (system.c) make room for `room` entries of the half list */
int khsph__grow_neighbours(khsph_system *s, size_t room);
/* (system.c) make room for nth threads' density pass buffers of `room`
 * entries each, and for the list's layout for nth threads */
int khsph__grow_pair_buffers(khsph_system *s, size_t room, int nth);
/* With surface tension: mark the particles near the interface (s->mixed),
 * by every thread of a parallel region, P in cell order (forces.c) */
void khsph__mark_interface(khsph_system *s, const khsph__parts *P);
/* the colour gradient and normals of the marked particles */
void khsph__pass_colour(khsph_system *s, khsph__parts *P);
void khsph__pass_curvature(khsph_system *s, khsph__parts *P);
typedef struct khsph__step_end khsph__step_end; /* (below) */
/* rho, p (eq. 17) and the pair term of every particle, then a (with the
 * walls' repulsion where walls = barrier); then, per particle, the step's
 * end where e asks for it (e->kick, e->drift; NULL: none) */
void khsph__pass_forces(khsph_system *s, khsph__parts *P, khsph__step_end *e);
/* the XSPH velocity into vxs, vys; then the drift where e->drift (e may be NULL) */
/* the XSPH velocity into vxs, vys (v itself where xsph_epsilon = 0), with
 * shifting > 0 plus the shift over dt/2 (khsph.h, particle shifting); then
 * the drift where e->drift (e may be NULL) */
void khsph__pass_xsph(khsph_system *s, khsph__parts *P, khsph__step_end *e);
/* room for the shift's sums (shiftbuf): KHSPH_ERR_NOMEM with a message */
int khsph__shift_reserve(khsph_system *s);
/* room for the bulk's own pair terms (bulkterm): KHSPH_ERR_NOMEM with a message */
int khsph__bulk_reserve(khsph_system *s);
/* the dye's diffusion (dye_diffusivity > 0): C += dt dC/dt from the half
 * list's pairs and psi, so after any of the step's passes (khsph.h, the dye) */
void khsph__pass_dye(khsph_system *s, khsph__parts *P, double dt);

/* profiling (system.c): run STMT, adding its wall time to timer K when the
 * profile parameter is on. */
double khsph__now(void);
#define KHSPH__TIMED(s, k, STMT)                                \
    do {                                                        \
        if ((s)->param[KHSPH_P_PROFILE] > 0.0) {                \
            double t0_ = khsph__now();                          \
            STMT;                                               \
            (s)->timer[k] += khsph__now() - t0_;                \
        } else {                                                \
            STMT;                                               \
        }                                                       \
    } while (0)

/* theory.c: the fit window over amp[0, n): [*i0, *i1) from the first sample
 * >= lo to before the first sample > hi (or <= 0) after it; KHSPH_OK when it
 * holds at least 4 samples, else KHSPH_ERR_NODATA */
int khsph__fit_window(const double *amp, size_t n, double lo, double hi, size_t *i0, size_t *i1);
/* theory.c: the two roots of the linear dispersion relation, wc +- lam
 * (neutral) or wc +- i lam (*growing = 1) */
int khsph__theory_roots(double rho1, double rho2, double u1, double u2, double g, double sigma,
                        double k, double h1, double h2, double *wc, double *lam, int *growing);

/* diagnostics (diagnostics.c): sum over heavy (phase 2) particles of
 * V_i e^{-i k x_i} as (re, im), V_i = volume[i], or vdef when volume is NULL,
 * serially in particle order; (2/L) times it is the interface's first
 * Fourier mode.  The set-up's phase of the seed (scene.c); the diagnostics
 * sum in blocks (diagnostics.c). */
void khsph__heavy_mode(size_t n, const double *x, const int32_t *phase, const double *volume,
                       double vdef, double k, double *re, double *im);

/* scene (scene.c): constants, cell grid and arrays for n particles */
int khsph__prepare(khsph_system *s, size_t n, double vref);
/* p0 = background_pressure rho_heavy c^2 + p0_lift: the one place p0 is set,
 * and with it the bulk's force pressure's constants, which follow from p0 */
void khsph__set_p0(khsph_system *s);
/* c2_phase from c and sound_speed_rule (set-up and restart) */
void khsph__set_phase_sound(khsph_system *s);
/* c_k^2 of a particle's phase in the equation of state */
static inline double khsph__c2(const khsph_system *s, int32_t phase)
{
    return s->c2_phase[phase == 2];
}
/* KHSPH_REFERENCE_LIGHT (khsph.h): the pair force leaves out the light
 * fluid's head p_ref(y) = rho_ref g (H - y); rho_ref = rho_light, 0 without */
static inline double khsph__reference_density(const khsph_system *s)
{
    if ((int)s->param[KHSPH_P_HYDROSTATIC_REFERENCE] != KHSPH_REFERENCE_LIGHT)
        return 0.0;
    return s->rho1 < s->rho2 ? s->rho1 : s->rho2;
}
/* The bulk's q(y) (khsph.h, the bulk's force pressure): 0 within bulk_b of
 * H/2, s(d) (P_rest(y) - p_b) beyond, with s rising from 0 at b to 1 at 2b as
 * the smooth step e(t) / (e(t) + e(1 - t)), e(t) = exp(-1/t),
 * t = (d - b) / b: every derivative of s vanishes at both ends. */
static inline double khsph__bulk_reference(const khsph_system *s, double y)
{
    const double yc = y - 0.5 * s->H, d = fabs(yc);
    if (d <= s->bulk_b)
        return 0.0;
    const double slope = yc > 0.0 ? s->bulk_above : s->bulk_below;
    const double excess = s->bulk_pi + slope * yc - s->param[KHSPH_P_BULK_PRESSURE];
    if (d >= 2.0 * s->bulk_b) /* excess: P_rest(y) - p_b */
        return excess;
    const double t = (d - s->bulk_b) / s->bulk_b;
    const double et = exp(-1.0 / t), eu = exp(-1.0 / (1.0 - t));
    return et / (et + eu) * excess;
}

/* the colour C of a particle of this phase: 0 light (1), 1 heavy (2) */
static inline double khsph__colour(int32_t phase) { return phase == 2 ? 1.0 : 0.0; }

/* Particle shifting (khsph.h): its kernel's support in dx, and its
 * diffusivity D_s = shifting h U (0: no shift). */
#define KHSPH__SHIFT_SUPPORT 1.95
static inline double khsph__shift_diffusivity(const khsph_system *s)
{
    return s->param[KHSPH_P_SHIFTING] * s->kern.h * s->param[KHSPH_P_VELOCITY];
}

/* the rest density of a particle of this phase */
static inline double khsph__rest_density(const khsph_system *s, int32_t phase)
{
    return s->rho1 + (s->rho2 - s->rho1) * khsph__colour(phase);
}

/* The end of a step (integrator.c, steps 5-7), taken for each particle by the
 * step's last pass as soon as that particle's terms are complete, in the
 * pass's parallel region: the force pass kicks, and drifts where there is no
 * XSPH; with XSPH the XSPH pass drifts.  A pass given NULL only computes its
 * terms (at set-up). */
typedef struct khsph__step_end {
    double dt;
    int kick;      /* forces: v^{n+1} = v^n + dt a^{n+1/2} (eq. 18) */
    int drift;     /* r^{n+1} = r^{n+1/2} + dt/2 u (eq. 19), then the checks' scan */
    int reflect;   /* walls = reflect: mirror a particle back at a wall */
    double bound;  /* the checks' density bound, max_density_deviation */
    /* results of the drift: */
    long flips;    /* particles mirrored back at a wall (walls = reflect) */
    int first;     /* the first particle, in cell order, that breaks a check; n if none */
    double v2, a2; /* the largest |v|^2 and |a|^2 of the new state (the next time step) */
} khsph__step_end;

/* Does particle i of B break a check of the step (non-finite, beyond the
 * density bound, out of the box)?  integrator.c's check_state says which. */
static inline int khsph__breaks_check(const khsph_system *s, const khsph__parts *B, int i,
                                      double bound)
{
    const double v[8] = {B->x[i], B->y[i], B->vx[i], B->vy[i], B->rho[i], B->p[i], B->ax[i], B->ay[i]};
    for (int k = 0; k < 8; k++)
        if (!isfinite(v[k]))
            return 1;
    double rho0 = khsph__rest_density(s, B->phase[i]);
    return fabs(B->rho[i] / rho0 - 1.0) > bound || !(B->y[i] > 0.0 && B->y[i] < s->H);
}

/* Step 6 for particle i of B with transport velocity (ux, uy), as e says: x
 * wraps; with e->reflect a particle beyond a wall, or at it and moving out,
 * is mirrored back with vy reversed and counted in *flips.  Then the checks'
 * scan (*first: the least index that breaks one) and the maxima of |v|^2 and
 * |a|^2.  min, max and the count are exact, so the results do not depend on
 * which thread takes which particle. */
static inline void khsph__drift(const khsph_system *s, khsph__parts *B, int i, double ux,
                                double uy, const khsph__step_end *e, long *flips, int *first,
                                double *v2, double *a2)
{
    const double L = s->L, H = s->H, dt = e->dt;
    double x = B->x[i] + 0.5 * dt * ux;
    B->x[i] = x < 0.0 ? x + L : (x >= L ? x - L : x);
    double y = B->y[i] + 0.5 * dt * uy;
    if (e->reflect) {
        /* moving outwards at a wall-hugging position, or beyond the wall */
        int below = y < 0.0 || (y == 0.0 && B->vy[i] < 0.0);
        int above = y > H || (y == H && B->vy[i] > 0.0);
        if (below | above) {
            y = below ? -y : 2.0 * H - y;
            B->vy[i] = -B->vy[i];
            ++*flips;
        }
    }
    B->y[i] = y;
    if (i < *first && khsph__breaks_check(s, B, i, e->bound))
        *first = i;
    const double v = B->vx[i] * B->vx[i] + B->vy[i] * B->vy[i];
    const double a = B->ax[i] * B->ax[i] + B->ay[i] * B->ay[i];
    *v2 = v > *v2 ? v : *v2;
    *a2 = a > *a2 ? a : *a2;
}

/* The seed's perturbation for a shear layer (shear_layer.c): the layer's
 * growing mode with interface Re[(zr + i zi) e^{ikx}] (flat = 0), or, flat =
 * 1, it and its decaying conjugate with a flat interface, started at the
 * speed lam0 zeta; added to the state's vx, vy and target density.  0 when
 * seeded, 1 when the layer has no growing mode, < 0 on failure. */
int khsph__seed_layer(khsph_system *s, double U, double zr, double zi, double zeta, double lam0,
                      int flat);

/* Every diagnostic the history samples (growth.c) into v[KHSPH_DIAG_*], in
 * one parallel pass, each the value khsph_get_diag gives bit for bit.  Uses
 * the step's scratch arrays pterm, gx and gy: call it between steps. */
int khsph__sample_diags(khsph_system *s, double *v);

/* integrator (integrator.c) */
double khsph__compute_dt(const khsph_system *s);
/* Evaluate density, pressure and accelerations of the committed state a
 * (sorts it by cell first).  Used at set-up.  With set_mass, the mass of each
 * particle becomes (its rho field on entry) / psi, so that its density equals
 * that target at the given positions. */
int khsph__evaluate(khsph_system *s, int set_mass);
/* Take up to nsteps steps (< 0: no limit) or until t_end (< 0: none),
 * sampling the history and checking the stop rules (growth.c). */
int khsph__advance(khsph_system *s, int64_t nsteps, double t_end);

/* history and growth measurement (growth.c) */
/* Append a sample of the current state; KHSPH_STOPPED if it meets a stop
 * rule (the message says which), KHSPH_ERR_NOMEM if the history cannot
 * grow. */
int khsph__sample(khsph_system *s);
/* A new history: empty, then the set-up's sample (when sample_every > 0). */
int khsph__history_start(khsph_system *s);
void khsph__history_free(khsph_system *s);
/* Replace the history with n rows (a checkpoint's), peak recomputed. */
int khsph__history_restore(khsph_system *s, const double *rows, size_t n);
/* The grid-scale roughness of heavy particles (KHSPH_DIAG_ROUGHNESS) for
 * any data: modes m = max(2, nx/8) .. max(2, nx/4) of the heavy volume
 * (volume: each particle's, not NULL), weighted about the mean interface
 * height when band (roughness_band) > 0. */
double khsph__roughness_of(size_t n, const double *x, const double *y, const int32_t *phase,
                           const double *volume, double L, double H, int nx, double band,
                           int *nomem);


#endif
