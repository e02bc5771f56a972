/* system.c -- the handle: creation, errors and messages, version, memory,
 * queries and field access. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* ---- version and build ---- */
KHSPH_API unsigned khsph_version_number(void) { return KHSPH_VERSION_NUMBER; }
KHSPH_API const char *khsph_version_string(void) { return KHSPH_VERSION_STRING; }

KHSPH_API int khsph_has_feature(const char *name)
{
    if (!name)
        return 0;
#ifdef _OPENMP
    if (strcmp(name, "openmp") == 0)
        return 1;
#endif
#ifdef KHSPH_HAVE_HDF5
    if (strcmp(name, "hdf5") == 0)
        return 1;
#endif
    return 0;
}

double khsph__now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static const char *const timer_names[KHSPH_TIMER_COUNT_] = {
    "cells", "density", "colour", "curvature", "forces", "xsph", "integrate", "checks"};

KHSPH_API const char *khsph_timer_name(khsph_timer t)
{
    return (int)t >= 0 && t < KHSPH_TIMER_COUNT_ ? timer_names[t] : NULL;
}

KHSPH_API int khsph_get_timer(const khsph_system *s, khsph_timer t, double *seconds)
{
    if (!s || !seconds)
        return KHSPH_ERR_NULL_ARG;
    if ((int)t < 0 || t >= KHSPH_TIMER_COUNT_)
        return khsph__fail(s, KHSPH_ERR_PARAM, "unknown timer %d", (int)t);
    *seconds = s->timer[t];
    return KHSPH_OK;
}

/* ---- errors ---- */
KHSPH_API const char *khsph_strerror(int code)
{
    if (code == KHSPH_OK)
        return "success";
    if (code == KHSPH_STOPPED)
        return "stopped early by a stop rule (not an error)";
#define KHSPH__ERR_TEXT(name, value, text) \
    if (code == (value))                   \
        return text;
    KHSPH_ERRNO_MAP(KHSPH__ERR_TEXT)
#undef KHSPH__ERR_TEXT
    return "unknown error code";
}

KHSPH_API const char *khsph_errname(int code)
{
    if (code == KHSPH_OK)
        return "KHSPH_OK";
    if (code == KHSPH_STOPPED)
        return "KHSPH_STOPPED";
#define KHSPH__ERR_NAME(name, value, text) \
    if (code == (value))                   \
        return "KHSPH_ERR_" #name;
    KHSPH_ERRNO_MAP(KHSPH__ERR_NAME)
#undef KHSPH__ERR_NAME
    return "KHSPH_ERR_UNKNOWN";
}

int khsph__fail(const khsph_system *s, int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(s->msg, KHSPH__MSG_LEN, fmt, ap);
    va_end(ap);
    return code;
}

void khsph__clear(const khsph_system *s) { s->msg[0] = '\0'; }

KHSPH_API const char *khsph_errmsg(const khsph_system *s)
{
    return s ? s->msg : "NULL system handle";
}

/* ---- lifetime ---- */
/* The per-particle arrays of the handle: the committed state a and the work
 * buffer b (13 each) and the scratch arrays, listed once for allocation and
 * release. */
#define KHSPH__NSCRATCH 13
#define KHSPH__NDOUBLE (2 * 11 + KHSPH__NSCRATCH) /* double arrays */
#define KHSPH__NINT32 (2 * 2)                      /* int32 arrays: phase, id */
#define KHSPH__NARRAYS (KHSPH__NDOUBLE + KHSPH__NINT32)
static void particle_arrays(khsph_system *s, double **d[KHSPH__NDOUBLE],
                            int32_t **e[KHSPH__NINT32])
{
    khsph__parts *P[2] = {&s->a, &s->b};
    int k = 0;
    for (int q = 0; q < 2; q++) {
        double **f[] = {&P[q]->x,   &P[q]->y,   &P[q]->vx, &P[q]->vy, &P[q]->m,
                        &P[q]->colour, &P[q]->psi, &P[q]->rho, &P[q]->p, &P[q]->ax,
                        &P[q]->ay};
        _Static_assert(sizeof f / sizeof f[0] == 11, "khsph__parts' double arrays");
        for (int l = 0; l < 11; l++)
            d[k++] = f[l];
        e[2 * q] = &P[q]->phase;
        e[2 * q + 1] = &P[q]->id;
    }
    double **all[] = {&s->xh,  &s->yh,   &s->gx,    &s->gy,    &s->nxn,   &s->nyn, &s->nrel,
                      &s->mixed, &s->plain, &s->kappa, &s->pterm, &s->vxs, &s->vys};
    _Static_assert(sizeof all / sizeof all[0] == KHSPH__NSCRATCH, "KHSPH__NSCRATCH");
    for (int l = 0; l < KHSPH__NSCRATCH; l++)
        d[k++] = all[l];
}

void khsph__free_state(khsph_system *s)
{
    double **d[KHSPH__NDOUBLE];
    int32_t **e[KHSPH__NINT32];
    particle_arrays(s, d, e);
    for (int k = 0; k < KHSPH__NDOUBLE; k++)
        *d[k] = NULL;
    for (int k = 0; k < KHSPH__NINT32; k++)
        *e[k] = NULL;
    free(s->arena);
    s->arena = NULL;
    free(s->nnb);
    s->nnb = NULL;
    free(s->nbj);
    free(s->nbw);
    free(s->nbf);
    s->nbj = NULL;
    s->nbw = s->nbf = NULL;
    s->nbcap = 0;
    khsph__cells_free(&s->cells);
    s->n = 0;
    s->have_particles = 0;
}

/* All per-particle arrays in one zeroed block, each n + KHSPH__PAD doubles
 * (the int32 arrays take as much room), array k at byte k * stride from a
 * 64-byte boundary with stride = 192 modulo 4096: the arrays that one loop
 * streams through together (up to 18 in the sort's copy) start in different
 * cache sets.  Separate large callocs are page-aligned mmaps that all start at
 * one offset in the page, so such a loop's streams evict each other from L1
 * (the copy after the sort took 4 times as long in such a layout). */
int khsph__alloc_particles(khsph_system *s, size_t n)
{
    int rc = KHSPH_OK;
    const size_t bytes = (n + KHSPH__PAD) * sizeof(double);
    const size_t stride = (bytes + 4095) / 4096 * 4096 + 192;
    if (n > SIZE_MAX / (KHSPH__NARRAYS * sizeof(double)) - 1024) /* the block's size overflows */
        rc = KHSPH_ERR_NOMEM;
    else if (!(s->arena = calloc(KHSPH__NARRAYS * stride + 64, 1)))
        rc = KHSPH_ERR_NOMEM;
    if (rc == KHSPH_OK) {
        char *base = (char *)s->arena + (64 - (uintptr_t)s->arena % 64) % 64;
        double **d[KHSPH__NDOUBLE];
        int32_t **e[KHSPH__NINT32];
        particle_arrays(s, d, e);
        for (int k = 0; k < KHSPH__NDOUBLE; k++)
            *d[k] = (double *)(void *)(base + (size_t)k * stride);
        for (int k = 0; k < KHSPH__NINT32; k++)
            *e[k] = (int32_t *)(void *)(base + (size_t)(KHSPH__NDOUBLE + k) * stride);
    }
    if (rc == KHSPH_OK && !(s->nnb = calloc(n, sizeof *s->nnb)))
        rc = KHSPH_ERR_NOMEM;
    s->n = n;
    if (rc == KHSPH_OK) {
        /* room for 1.5 times the neighbours of a uniform lattice; grown on demand */
        double r = s->kern.support / s->dx;
        rc = khsph__grow_neighbours(s, (int)ceil(1.5 * KHSPH__PI * r * r) + 8);
    }
    if (rc != KHSPH_OK) {
        khsph__free_state(s);
        return khsph__fail(s, rc, "cannot allocate %zu particles", n);
    }
    return KHSPH_OK;
}

int khsph__grow_neighbours(khsph_system *s, int cap)
{
    size_t slots = (size_t)cap * s->n;
    int32_t *j = malloc(slots * sizeof *j);
    double *c = malloc(slots * sizeof *c), *d = malloc(slots * sizeof *d);
    if (!j || !c || !d) {
        free(j), free(c), free(d);
        return khsph__fail(s, KHSPH_ERR_NOMEM,
                           "cannot allocate a neighbour list of %d per particle (%zu particles)",
                           cap, s->n);
    }
    free(s->nbj), free(s->nbw), free(s->nbf);
    s->nbj = j, s->nbw = c, s->nbf = d;
    s->nbcap = cap;
    return KHSPH_OK;
}

KHSPH_API int khsph_create(khsph_system **out)
{
    if (!out)
        return KHSPH_ERR_NULL_ARG;
    *out = NULL;
    khsph_system *s = calloc(1, sizeof *s);
    char *msg = calloc(KHSPH__MSG_LEN, 1);
    if (!s || !msg) {
        free(s);
        free(msg);
        return KHSPH_ERR_NOMEM;
    }
    s->msg = msg;
    khsph__params_init(s);
    *out = s;
    return KHSPH_OK;
}

KHSPH_API void khsph_destroy(khsph_system *s)
{
    if (!s)
        return;
    khsph__free_state(s);
    khsph__history_free(s);
    free(s->msg);
    free(s);
}

/* ---- queries ---- */
#define KHSPH__CHECK(s, out)          \
    do {                              \
        if (!(s) || !(out))           \
            return KHSPH_ERR_NULL_ARG; \
    } while (0)

KHSPH_API int khsph_time(const khsph_system *s, double *t)
{
    KHSPH__CHECK(s, t);
    *t = s->t;
    return KHSPH_OK;
}

KHSPH_API int khsph_tstar(const khsph_system *s, double *ts)
{
    KHSPH__CHECK(s, ts);
    *ts = s->t * 2.0 * s->param[KHSPH_P_VELOCITY] / s->param[KHSPH_P_HEIGHT];
    return KHSPH_OK;
}

KHSPH_API int khsph_time_of_tstar(const khsph_system *s, double tstar, double *t)
{
    KHSPH__CHECK(s, t);
    const double U = s->param[KHSPH_P_VELOCITY], H = s->param[KHSPH_P_HEIGHT];
    if (!(U > 0.0))
        return khsph__fail(s, KHSPH_ERR_RANGE,
                           "t* is undefined when velocity = 0 (t* = t |U1 - U2| / H)");
    if (!isfinite(tstar))
        return khsph__fail(s, KHSPH_ERR_RANGE, "t* = %g is not finite", tstar);
    *t = tstar * (H / (2.0 * U));
    return KHSPH_OK;
}

KHSPH_API int khsph_step_count(const khsph_system *s, int64_t *steps)
{
    KHSPH__CHECK(s, steps);
    *steps = s->steps;
    return KHSPH_OK;
}

KHSPH_API int khsph_dt(const khsph_system *s, double *dt)
{
    KHSPH__CHECK(s, dt);
    *dt = s->have_particles ? khsph__compute_dt(s) : 0.0;
    return KHSPH_OK;
}

KHSPH_API int khsph_particle_count(const khsph_system *s, size_t *n)
{
    KHSPH__CHECK(s, n);
    *n = s->n;
    return KHSPH_OK;
}

KHSPH_API int khsph_generation(const khsph_system *s, uint64_t *gen)
{
    KHSPH__CHECK(s, gen);
    *gen = s->generation;
    return KHSPH_OK;
}

/* ---- fields ---- */
static const char *const field_names[KHSPH_FIELD_COUNT_] = {
    "x", "y", "vx", "vy", "density", "pressure", "mass", "phase", "id"};

KHSPH_API const char *khsph_field_name(khsph_field f)
{
    return (int)f >= 0 && f < KHSPH_FIELD_COUNT_ ? field_names[f] : NULL;
}

KHSPH_API int khsph_field_lookup(const char *name, khsph_field *f)
{
    if (!name || !f)
        return KHSPH_ERR_NULL_ARG;
    for (int i = 0; i < KHSPH_FIELD_COUNT_; i++)
        if (strcmp(field_names[i], name) == 0) {
            *f = (khsph_field)i;
            return KHSPH_OK;
        }
    return KHSPH_ERR_PARAM;
}

KHSPH_API int khsph_field_is_int(khsph_field f)
{
    if ((int)f < 0 || f >= KHSPH_FIELD_COUNT_)
        return KHSPH_ERR_PARAM;
    return f == KHSPH_FIELD_PHASE || f == KHSPH_FIELD_ID;
}

static const double *field_f64(const khsph__parts *P, khsph_field f)
{
    switch (f) {
    case KHSPH_FIELD_X: return P->x;
    case KHSPH_FIELD_Y: return P->y;
    case KHSPH_FIELD_VX: return P->vx;
    case KHSPH_FIELD_VY: return P->vy;
    case KHSPH_FIELD_DENSITY: return P->rho;
    case KHSPH_FIELD_PRESSURE: return P->p;
    case KHSPH_FIELD_MASS: return P->m;
    default: return NULL;
    }
}

/* Common checks of the field accessors; the message goes to a const handle's
 * buffer only through this cast, as in sqlite3_errmsg's design. */
static int field_check(const khsph_system *s, khsph_field f, int want_int)
{
        int is_int = khsph_field_is_int(f);
    if (is_int < 0)
        return khsph__fail(s, KHSPH_ERR_PARAM, "unknown field %d", (int)f);
    if (!s->have_particles)
        return khsph__fail(s, KHSPH_ERR_STAGE, "no particles yet: call khsph_setup_khi or "
                                               "khsph_set_particles first");
    if (want_int >= 0 && is_int != want_int)
        return khsph__fail(s, KHSPH_ERR_ARG, "field '%s' is %s; use khsph_field_%s",
                           field_names[f], is_int ? "int32" : "double", is_int ? "i32" : "f64");
    return KHSPH_OK;
}

KHSPH_API int khsph_field_f64(const khsph_system *s, khsph_field f, const double **data)
{
    KHSPH__CHECK(s, data);
    *data = NULL;
    int rc = field_check(s, f, 0);
    if (rc == KHSPH_OK)
        *data = field_f64(&s->a, f);
    return rc;
}

KHSPH_API int khsph_field_i32(const khsph_system *s, khsph_field f, const int32_t **data)
{
    KHSPH__CHECK(s, data);
    *data = NULL;
    int rc = field_check(s, f, 1);
    if (rc == KHSPH_OK)
        *data = f == KHSPH_FIELD_PHASE ? s->a.phase : s->a.id;
    return rc;
}

KHSPH_API int khsph_copy_field(const khsph_system *s, khsph_field f, double *dst,
                               size_t capacity)
{
    KHSPH__CHECK(s, dst);
    int rc = field_check(s, f, -1);
    if (rc != KHSPH_OK)
        return rc;
    if (capacity < s->n)
        return khsph__fail(s, KHSPH_ERR_ARG,
                           "destination holds %zu values but field '%s' has %zu", capacity,
                           field_names[f], s->n);
    if (khsph_field_is_int(f)) {
        const int32_t *src = f == KHSPH_FIELD_PHASE ? s->a.phase : s->a.id;
        for (size_t i = 0; i < s->n; i++)
            dst[i] = (double)src[i];
    } else {
        memcpy(dst, field_f64(&s->a, f), s->n * sizeof(double));
    }
    return KHSPH_OK;
}
