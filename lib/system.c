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
 * buffer b (10 double and 2 int32 arrays each), the scratch arrays and the
 * neighbour counts, listed once for allocation and release. */
#define KHSPH__NSCRATCH 6
#define KHSPH__NDOUBLE (2 * 11 + KHSPH__NSCRATCH) /* double arrays */
#define KHSPH__NINT32 (2 * 2 + 1)                  /* int32: phase, id; nnb */
#define KHSPH__NUINT8 2                            /* uint8: nrel, mixed */
static void particle_arrays(khsph_system *s, double **d[KHSPH__NDOUBLE],
                            int32_t **e[KHSPH__NINT32], uint8_t **u[KHSPH__NUINT8])
{
    khsph__parts *P[2] = {&s->a, &s->b};
    int k = 0;
    for (int q = 0; q < 2; q++) {
        double **f[] = {&P[q]->x,   &P[q]->y,   &P[q]->vx,  &P[q]->vy, &P[q]->m,
                        &P[q]->psi, &P[q]->rho, &P[q]->p,   &P[q]->ax, &P[q]->ay,
                        &P[q]->dye};
        _Static_assert(sizeof f / sizeof f[0] == 11, "khsph__parts' double arrays");
        for (int l = 0; l < 11; l++)
            d[k++] = f[l];
        e[2 * q] = &P[q]->phase;
        e[2 * q + 1] = &P[q]->id;
    }
    e[4] = &s->nnb;
    double **all[] = {&s->gx, &s->gy, &s->nxn, &s->nyn, &s->pterm, &s->dyedot};
    _Static_assert(sizeof all / sizeof all[0] == KHSPH__NSCRATCH, "KHSPH__NSCRATCH");
    for (int l = 0; l < KHSPH__NSCRATCH; l++)
        d[k++] = all[l];
    u[0] = &s->nrel;
    u[1] = &s->mixed;
}

void khsph__free_state(khsph_system *s)
{
    double **d[KHSPH__NDOUBLE];
    int32_t **e[KHSPH__NINT32];
    uint8_t **u[KHSPH__NUINT8];
    particle_arrays(s, d, e, u);
    for (int k = 0; k < KHSPH__NDOUBLE; k++)
        *d[k] = NULL;
    for (int k = 0; k < KHSPH__NINT32; k++)
        *e[k] = NULL;
    for (int k = 0; k < KHSPH__NUINT8; k++)
        *u[k] = NULL;
    s->vxs = s->vys = NULL;
    free(s->shiftbuf);
    s->shiftbuf = NULL;
    free(s->bulkterm);
    s->bulkterm = NULL;
    free(s->arena);
    s->arena = NULL;
    free(s->nboff);
    s->nboff = NULL;
    free(s->nbj);
    free(s->nbw);
    free(s->nbf);
    s->nbw = s->nbf = NULL;
    free(s->pairbuf);
    free(s->pairjbuf);
    s->pairbuf = NULL;
    s->pairjbuf = NULL;
    s->pairbuf_room = 0;
    free(s->listbase);
    free(s->listpairs);
    s->listbase = s->listpairs = NULL;
    s->list_threads = s->list_room = 0;
    s->nbj = NULL;
    s->nbroom = 0;
    khsph__cells_free(&s->cells);
    s->n = 0;
    s->have_particles = 0;
}

/* Room for n + KHSPH__PAD values of `size` bytes, rounded up to whole pages
 * plus 192 bytes (see khsph__alloc_particles). */
static size_t array_stride(size_t n, size_t size)
{
    return ((n + KHSPH__PAD) * size + 4095) / 4096 * 4096 + 192;
}

/* All per-particle arrays in one zeroed block, each n + KHSPH__PAD values,
 * array k at byte k * stride from a 64-byte boundary (the doubles, then the
 * int32 and the uint8 arrays, each kind with its own stride) with stride =
 * 192 modulo 4096: the arrays that one loop streams through together (up to
 * 18 in the sort's copy) start in different cache sets.  Separate large
 * callocs are page-aligned mmaps that all start at one offset in the page,
 * so such a loop's streams evict each other from L1 (the copy after the sort
 * took 4 times as long in such a layout).  The half list is allocated by the
 * first density pass, as long as the pairs and a little more (forces.c). */
int khsph__alloc_particles(khsph_system *s, size_t n)
{
    int rc = KHSPH_OK;
    if (n > SIZE_MAX / (64 * sizeof(double)) - 1024) /* the block's size overflows */
        return khsph__fail(s, KHSPH_ERR_NOMEM, "cannot allocate %zu particles", n);
    const size_t s8 = array_stride(n, 8), s4 = array_stride(n, 4), s1 = array_stride(n, 1);
    if (!(s->arena = calloc(KHSPH__NDOUBLE * s8 + KHSPH__NINT32 * s4 + KHSPH__NUINT8 * s1 + 64,
                            1)))
        rc = KHSPH_ERR_NOMEM;
    if (rc == KHSPH_OK) {
        char *base = (char *)s->arena + (64 - (uintptr_t)s->arena % 64) % 64;
        double **d[KHSPH__NDOUBLE];
        int32_t **e[KHSPH__NINT32];
        uint8_t **u[KHSPH__NUINT8];
        particle_arrays(s, d, e, u);
        for (int k = 0; k < KHSPH__NDOUBLE; k++, base += s8)
            *d[k] = (double *)(void *)base;
        for (int k = 0; k < KHSPH__NINT32; k++, base += s4)
            *e[k] = (int32_t *)(void *)base;
        for (int k = 0; k < KHSPH__NUINT8; k++, base += s1)
            *u[k] = (uint8_t *)base;
        s->vxs = s->nxn;
        s->vys = s->nyn;
    }
    if (rc == KHSPH_OK && !(s->nboff = calloc(n + 1, sizeof *s->nboff)))
        rc = KHSPH_ERR_NOMEM;
    s->n = n;
    if (rc != KHSPH_OK) {
        khsph__free_state(s);
        return khsph__fail(s, rc, "cannot allocate %zu particles", n);
    }
    return KHSPH_OK;
}

int khsph__grow_neighbours(khsph_system *s, size_t room)
{
    /* the old entries are rewritten: free them first, so the peak is the new list */
    free(s->nbj), free(s->nbw), free(s->nbf);
    s->list_threads = 0; /* the next density pass lays the list out again */
    s->nbj = malloc(room * sizeof *s->nbj);
    s->nbw = malloc(room * sizeof *s->nbw);
    s->nbf = malloc(room * sizeof *s->nbf);
    if (!s->nbj || !s->nbw || !s->nbf) {
        free(s->nbj), free(s->nbw), free(s->nbf);
        s->nbj = NULL, s->nbw = s->nbf = NULL;
        s->nbroom = 0;
        return khsph__fail(s, KHSPH_ERR_NOMEM,
                           "cannot allocate a neighbour list of %zu pairs (%zu particles)", room,
                           s->n);
    }
    s->nbroom = room;
    return KHSPH_OK;
}

int khsph__grow_pair_buffers(khsph_system *s, size_t room, int nth)
{
    if (nth > s->list_room) {
        free(s->listbase);
        free(s->listpairs);
        s->listbase = calloc((size_t)nth + 1, sizeof *s->listbase);
        s->listpairs = calloc((size_t)nth, sizeof *s->listpairs);
        s->list_threads = 0; /* laid out again */
        s->list_room = s->listbase && s->listpairs ? nth : 0;
        if (!s->list_room)
            return khsph__fail(s, KHSPH_ERR_NOMEM,
                               "cannot allocate the neighbour list's layout (%d threads)", nth);
    }
    room *= (size_t)nth;
    if (room <= s->pairbuf_room)
        return KHSPH_OK;
    room += room / 4;
    free(s->pairbuf);
    free(s->pairjbuf);
    s->pairbuf = malloc(room * sizeof *s->pairbuf);
    s->pairjbuf = malloc(room * sizeof *s->pairjbuf);
    s->pairbuf_room = s->pairbuf && s->pairjbuf ? room : 0;
    if (!s->pairbuf_room)
        return khsph__fail(s, KHSPH_ERR_NOMEM,
                           "cannot allocate the density pass's buffers (%zu values)", room);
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
    "x", "y", "vx", "vy", "density", "pressure", "mass", "phase", "id", "dye"};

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
    case KHSPH_FIELD_DYE: return P->dye;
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
    if (f == KHSPH_FIELD_DYE && s->param[KHSPH_P_DYE] == 0.0)
        return khsph__fail(s, KHSPH_ERR_NODATA, "no dye: this system was set up with dye = 0");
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
