/* integrator.c -- velocity-Verlet predictor-corrector with XSPH (eq. 16-19),
 * the time-step limits, and failure detection.
 *
 * One step, with a the committed state and b the work buffer:
 *   1. r^{n+1/2} = r^n + dt/2 v^n                                  (eq. 16)
 *   2. sort into cells at r^{n+1/2}; copy into b in cell order
 *   3. psi, rho, p at r^{n+1/2} (eq. 3, 7, 17); normals and curvature
 *   4. a^{n+1/2} from eq. 8-12, with v^n in the viscous term
 *   5. v^{n+1} = v^n + dt a^{n+1/2}                                (eq. 18)
 *   6. r^{n+1} = r^{n+1/2} + dt/2 v*^{n+1}, v* the XSPH average    (eq. 19)
 *      (with the dye: C^{n+1} = C^n + dt dC/dt from the pairs at r^{n+1/2})
 *   7. checks; on success a and b swap, else a stays as it was.
 *
 * Time step: dt = cfl * min( h/(c + |v|max), sqrt(h/|a|max), 0.5 h^2/nu,
 * 0.5 h^2/D, 0.8 dx^2/D_s, sqrt(rho_min h^3 / (2 pi sigma)) ) with nu = alpha h c / 8 + the
 * physical kinematic_viscosity, D the dye's diffusivity and D_s = shifting h U
 * the shift's (khsph.h, particle shifting); with the default
 * cfl = 0.25 these are the usual 0.25 (CFL and force), 0.125 (viscous) and
 * 0.25 (capillary, Brackbill et al.) limits.  A fixed dt overrides them.
 */
#include "internal.h"

#include <math.h>
#include <string.h>

double khsph__compute_dt(const khsph_system *s)
{
    if (s->param[KHSPH_P_DT] > 0.0)
        return s->param[KHSPH_P_DT];
    const khsph__parts *A = &s->a;
    const int n = (int)s->n, nth = (int)s->param[KHSPH_P_THREADS];
    double v2 = s->max_v2, a2 = s->max_a2;
    (void)nth;
    /* the maxima of the state a step left (its drift found them), else a scan:
     * max is exact, so the result does not depend on the thread count */
    if (s->maxima_generation != s->generation) {
        v2 = a2 = 0.0;
#pragma omp parallel for schedule(static) num_threads(nth) reduction(max : v2, a2)
        for (int i = 0; i < n; i++) {
            double v = A->vx[i] * A->vx[i] + A->vy[i] * A->vy[i];
            double a = A->ax[i] * A->ax[i] + A->ay[i] * A->ay[i];
            v2 = v > v2 ? v : v2;
            a2 = a > a2 ? a : a2;
        }
    }
    const double h = s->kern.h;
    double lim = h / (s->c + sqrt(v2));
    if (a2 > 0.0)
        lim = fmin(lim, sqrt(h / sqrt(a2)));
    double nu = s->param[KHSPH_P_ALPHA] * h * s->c / 8.0 + s->param[KHSPH_P_KINEMATIC_VISCOSITY];
    if (nu > 0.0)
        lim = fmin(lim, 0.5 * h * h / nu);
    const double D = s->param[KHSPH_P_DYE] > 0.0 ? s->param[KHSPH_P_DYE_DIFFUSIVITY] : 0.0;
    if (D > 0.0)
        lim = fmin(lim, 0.5 * h * h / D);
    const double Ds = khsph__shift_diffusivity(s);
    if (Ds > 0.0) /* the shift's explicit step */
        lim = fmin(lim, 0.8 * s->dx * s->dx / Ds);
    if (s->sigma > 0.0)
        lim = fmin(lim, sqrt(fmin(s->rho1, s->rho2) * h * h * h / (2.0 * KHSPH__PI * s->sigma)));
    return s->param[KHSPH_P_CFL] * lim;
}

static void swap_parts(khsph_system *s)
{
    khsph__parts t = s->a;
    s->a = s->b;
    s->b = t;
}

/* Steps 1-2: predictor by `half` (dt/2) and reorder a into b by cell, then
 * (with surface tension) the interface's marks, in one parallel region.  The
 * mid-step positions in a's order go to b's ax, ay, free until the force
 * pass; each thread predicts the share of particles that it then bins, so
 * the sort needs no barrier before it. */
static int predict_and_sort(khsph_system *s, double half)
{
    const khsph__parts *A = &s->a;
    khsph__parts *B = &s->b;
    double *xh = B->ax, *yh = B->ay;
    const int n = (int)s->n, nth = (int)s->param[KHSPH_P_THREADS];
    const double L = s->L, H = s->H;
    const int reflect = s->param[KHSPH_P_WALLS] == KHSPH_WALLS_REFLECT;
    khsph__cells *C = &s->cells;
    if (khsph__cells_reserve(C, nth) != KHSPH_OK)
        return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for the cell sort's histograms");
    const int mark = s->sigma > 0.0, dye = s->param[KHSPH_P_DYE] > 0.0;
#pragma omp parallel num_threads(nth)
    {
        int t, nt;
        khsph__team(&t, &nt);
        int i0, i1;
        khsph__thread_items(n, t, nt, &i0, &i1);
        for (int i = i0; i < i1; i++) {
            double x = A->x[i] + half * A->vx[i];
            x = x < 0.0 ? x + L : (x >= L ? x - L : x);
            double y = A->y[i] + half * A->vy[i];
            if (reflect) /* the mid-step position stays inside; the velocity is flipped at step 6 */
                y = y < 0.0 ? -y : (y > H ? 2.0 * H - y : y);
            xh[i] = x;
            yh[i] = y;
        }
        khsph__cells_sort_team(C, xh, yh, s->n, t, nt);
#pragma omp barrier
        const int *perm = C->perm;
#pragma omp for schedule(static)
        for (int k = 0; k < n; k++) {
            int o = perm[k];
            B->x[k] = xh[o];
            B->y[k] = yh[o];
            B->vx[k] = A->vx[o];
            B->vy[k] = A->vy[o];
            B->m[k] = A->m[o];
            B->phase[k] = A->phase[o];
            B->id[k] = A->id[o];
            B->rho[k] = A->rho[o]; /* target density at set-up (see khsph__evaluate) */
        }
        if (dye) { /* the marks below read phases only: no barrier after it */
#pragma omp for schedule(static) nowait
            for (int k = 0; k < n; k++)
                B->dye[k] = A->dye[perm[k]];
        }
        if (mark) /* the interface passes' particles, from b's phases */
            khsph__mark_interface(s, B);
    }
    return KHSPH_OK;
}

/* Step 3-4 on b, and the step's end that e asks the force pass for (NULL: none). */
static void compute_accelerations(khsph_system *s, khsph__parts *B, khsph__step_end *e)
{
    if (s->sigma > 0.0) {
        KHSPH__TIMED(s, KHSPH_TIMER_COLOUR, khsph__pass_colour(s, B));
        KHSPH__TIMED(s, KHSPH_TIMER_CURVATURE, khsph__pass_curvature(s, B));
    }
    KHSPH__TIMED(s, KHSPH_TIMER_FORCES, khsph__pass_forces(s, B, e));
}

int khsph__evaluate(khsph_system *s, int set_mass)
{
    int rc = predict_and_sort(s, 0.0);
    if (rc != KHSPH_OK)
        return rc;
    khsph__parts *B = &s->b;
    rc = khsph__pass_density(s, B);
    if (rc != KHSPH_OK)
        return rc;
    if (set_mass)
        for (size_t i = 0; i < s->n; i++)
            B->m[i] = B->rho[i] / B->psi[i];
    compute_accelerations(s, B, NULL);
    swap_parts(s);
    return KHSPH_OK;
}

static const char *const qty_names[] = {"x", "y", "vx", "vy", "density", "pressure", "ax", "ay"};

/* Step 7: the new state in b must be finite, inside the box, and within the
 * density bound.  Report the first offending particle in cell order: the one
 * at or after `first` (the index that the drift's scan found, n when none),
 * as a serial scan would. */
static int check_state(khsph_system *s, int64_t step, int first)
{
    const khsph__parts *B = &s->b;
    const double bound = s->param[KHSPH_P_MAX_DENSITY_DEVIATION], H = s->H;
    for (size_t i = (size_t)first; i < s->n; i++) {
        const double v[8] = {B->x[i], B->y[i], B->vx[i], B->vy[i],
                             B->rho[i], B->p[i], B->ax[i], B->ay[i]};
        for (int k = 0; k < 8; k++)
            if (!isfinite(v[k]))
                return khsph__fail(s, KHSPH_ERR_NONFINITE,
                                   "step %lld (t = %.6g s): particle id %d has non-finite %s; "
                                   "state kept at the last completed step",
                                   (long long)step, s->t, (int)B->id[i], qty_names[k]);
        double rho0 = khsph__rest_density(s, B->phase[i]);
        double dev = fabs(B->rho[i] / rho0 - 1.0);
        if (dev > bound)
            return khsph__fail(s, KHSPH_ERR_DENSITY,
                               "step %lld (t = %.6g s): particle id %d has density %.6g, "
                               "deviation %.3g from rho0 = %g beyond max_density_deviation = %g; "
                               "state kept at the last completed step",
                               (long long)step, s->t, (int)B->id[i], B->rho[i], dev, rho0, bound);
        if (!(B->y[i] > 0.0 && B->y[i] < H))
            return khsph__fail(s, KHSPH_ERR_ESCAPE,
                               "step %lld (t = %.6g s): particle id %d left the box through the %s "
                               "wall (y = %.6g, box 0 < y < %g); state kept at the last completed "
                               "step",
                               (long long)step, s->t, (int)B->id[i], B->y[i] <= 0.0 ? "bottom" : "top",
                               B->y[i], H);
    }
    return KHSPH_OK;
}

static int one_step(khsph_system *s, double dt)
{
    int rc;
    const int shifting = s->param[KHSPH_P_SHIFTING] > 0.0;
    if (shifting && (rc = khsph__shift_reserve(s)) != KHSPH_OK)
        return rc;
    if (s->param[KHSPH_P_BULK_PRESSURE] > 0.0 && (rc = khsph__bulk_reserve(s)) != KHSPH_OK)
        return rc;
    KHSPH__TIMED(s, KHSPH_TIMER_CELLS, rc = predict_and_sort(s, 0.5 * dt));
    if (rc != KHSPH_OK)
        return rc;
    khsph__parts *B = &s->b;
    KHSPH__TIMED(s, KHSPH_TIMER_DENSITY, rc = khsph__pass_density(s, B));
    if (rc != KHSPH_OK)
        return rc;
    /* steps 5 and 6 in the last passes: the kick in the force pass, the drift
     * in the XSPH pass, or in the force pass without XSPH */
    const int xsph = s->param[KHSPH_P_XSPH_EPSILON] > 0.0 || shifting;
    khsph__step_end e = {.dt = dt,
                         .kick = 1,
                         .drift = !xsph,
                         .reflect = s->param[KHSPH_P_WALLS] == KHSPH_WALLS_REFLECT,
                         .bound = s->param[KHSPH_P_MAX_DENSITY_DEVIATION]};
    compute_accelerations(s, B, &e);
    if (xsph) {
        e.kick = 0, e.drift = 1;
        KHSPH__TIMED(s, KHSPH_TIMER_XSPH, khsph__pass_xsph(s, B, &e));
    }
    if (s->param[KHSPH_P_DYE] > 0.0 && s->param[KHSPH_P_DYE_DIFFUSIVITY] > 0.0)
        KHSPH__TIMED(s, KHSPH_TIMER_FORCES, khsph__pass_dye(s, B, dt));
    s->flips = e.flips;
    KHSPH__TIMED(s, KHSPH_TIMER_CHECKS, rc = check_state(s, s->steps + 1, e.first));
    if (rc == KHSPH_OK) /* the next time step's maxima (khsph__advance marks them a's) */
        s->max_v2 = e.v2, s->max_a2 = e.a2;
    return rc;
}

/* Has the time reached t_end (the landing tolerance of the step loop)? */
static int at_target(const khsph_system *s, double t_end)
{
    return t_end >= 0.0 && t_end - s->t <= 1e-12 * (s->t > 1.0 ? s->t : 1.0);
}

int khsph__advance(khsph_system *s, int64_t nsteps, double t_end)
{
    if (s->stop != KHSPH_STOP_NONE)
        return khsph__fail(s, KHSPH_STOPPED,
                           "stop rule stop_%s was met at step %lld; set a stop parameter "
                           "again to go on", khsph_stop_name(s->stop), (long long)s->steps);
    const int64_t every = (int64_t)s->param[KHSPH_P_SAMPLE_EVERY];
    for (int64_t k = 0; nsteps < 0 || k < nsteps; k++) {
        double dt;
        KHSPH__TIMED(s, KHSPH_TIMER_CHECKS, dt = khsph__compute_dt(s));
        if (t_end >= 0.0) {
            double left = t_end - s->t;
            if (at_target(s, t_end))
                break;
            if (dt >= left || left - dt < 1e-6 * dt)
                dt = left;
        }
        if (!isfinite(dt) || !(dt > 0.0))
            return khsph__fail(s, KHSPH_ERR_DT,
                               "step %lld (t = %.6g s): time step is %g; state kept at the last "
                               "completed step", (long long)(s->steps + 1), s->t, dt);
        if (s->dt_first <= 0.0)
            s->dt_first = dt;
        double floor_dt = s->param[KHSPH_P_DT_MIN_RATIO] * s->dt_first;
        if (dt < floor_dt && (t_end < 0.0 || dt < t_end - s->t))
            return khsph__fail(s, KHSPH_ERR_DT,
                               "step %lld (t = %.6g s): time step collapsed to %.3g s, below "
                               "dt_min_ratio = %g times the first step %.3g s; state kept at the "
                               "last completed step",
                               (long long)(s->steps + 1), s->t, dt,
                               s->param[KHSPH_P_DT_MIN_RATIO], s->dt_first);
        int rc = one_step(s, dt);
        s->dt_last = dt;
        if (rc != KHSPH_OK)
            return rc;
        swap_parts(s);
        s->reflections += (double)s->flips;
        s->t += dt;
        s->steps++;
        s->generation++;
        s->maxima_generation = s->generation; /* the drift's maxima are a's */
        if (every > 0 && ++s->since_sample >= every && (rc = khsph__sample(s)) != KHSPH_OK)
            return rc;
    }
    /* the end of a run that landed on its target is always in the history */
    if (every > 0 && s->since_sample > 0 && at_target(s, t_end))
        return khsph__sample(s);
    return KHSPH_OK;
}

/* ---- public stepping ---- */
static int can_step(khsph_system *s)
{
    if (!s->have_particles)
        return khsph__fail(s, KHSPH_ERR_STAGE, "no particles yet: call khsph_setup_khi or "
                                               "khsph_set_particles before stepping");
    return KHSPH_OK;
}

KHSPH_API int khsph_step(khsph_system *s, int64_t nsteps)
{
    if (!s)
        return KHSPH_ERR_NULL_ARG;
    khsph__clear(s);
    if (nsteps < 0)
        return khsph__fail(s, KHSPH_ERR_RANGE, "nsteps = %lld must be >= 0", (long long)nsteps);
    int rc = can_step(s);
    return rc ? rc : khsph__advance(s, nsteps, -1.0);
}

KHSPH_API int khsph_advance(khsph_system *s, double t_end, int64_t max_steps)
{
    if (!s)
        return KHSPH_ERR_NULL_ARG;
    khsph__clear(s);
    int rc = can_step(s);
    if (rc)
        return rc;
    if (!isfinite(t_end) || t_end < s->t)
        return khsph__fail(s, KHSPH_ERR_RANGE,
                           "t_end = %g must be finite and not before the current time %g", t_end,
                           s->t);
    return khsph__advance(s, max_steps < 0 ? -1 : max_steps, t_end);
}

KHSPH_API int khsph_advance_to(khsph_system *s, double t_end)
{
    return khsph_advance(s, t_end, -1);
}
