/* growth.c -- the amplitude history the library records while stepping,
 * the stop rules checked at each sample, and the measured growth rate: the
 * fit window, the model, the early rate and the quality flags (khsph.h,
 * "The amplitude history" and "the measured growth rate").  The rules live
 * here and nowhere else: the tools, the Python package and the scripts call
 * khsph_growth / khsph_growth_of. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Quality thresholds (khsph.h, "the measured growth rate"). */
#define COMPRESSIBLE_DEVIATION 0.01 /* the weakly compressible 1 %        */
#define NOISY_JUMP 0.05             /* relative jump between samples      */
#define CLUMPED_FACTOR 1.5          /* most neighbours over the start's   */
#define FAR_FROM_THEORY 0.2         /* relative distance from linear theory */
#define EARLY_FRACTION 0.75         /* the early rate's share of the window */

static const char *const column_names[KHSPH_HIST_COUNT_] = {
    "step", "t", "tstar", "amplitude", "amplitude_halfheight", "kinetic_energy",
    "potential_energy", "momentum_x", "density_deviation", "roughness", "max_neighbours",
    "wall_reflections", "vertical_kinetic_energy"};

/* The diagnostic sampled into each column from KHSPH_HIST_AMPLITUDE on. */
static const khsph_diag column_diag[KHSPH_HIST_COUNT_] = {
    [KHSPH_HIST_AMPLITUDE] = KHSPH_DIAG_AMPLITUDE,
    [KHSPH_HIST_AMPLITUDE_HALFHEIGHT] = KHSPH_DIAG_AMPLITUDE_HALFHEIGHT,
    [KHSPH_HIST_KINETIC_ENERGY] = KHSPH_DIAG_KINETIC_ENERGY,
    [KHSPH_HIST_POTENTIAL_ENERGY] = KHSPH_DIAG_POTENTIAL_ENERGY,
    [KHSPH_HIST_MOMENTUM_X] = KHSPH_DIAG_MOMENTUM_X,
    [KHSPH_HIST_DENSITY_DEVIATION] = KHSPH_DIAG_DENSITY_DEVIATION,
    [KHSPH_HIST_ROUGHNESS] = KHSPH_DIAG_ROUGHNESS,
    [KHSPH_HIST_MAX_NEIGHBOURS] = KHSPH_DIAG_MAX_NEIGHBOURS,
    [KHSPH_HIST_WALL_REFLECTIONS] = KHSPH_DIAG_WALL_REFLECTIONS,
    [KHSPH_HIST_VERTICAL_KINETIC_ENERGY] = KHSPH_DIAG_VERTICAL_KINETIC_ENERGY,
};

static const char *const stop_names[] = {"none", "amplitude", "roughness", "saturated"};

static const char *const item_names[KHSPH_GROWTH_COUNT_] = {
    "rate", "model", "tstar_from", "tstar_to", "amp_from", "amp_to", "samples",
    "roughness_tstar", "rate_early", "flags", "theory", "theory_unbounded", "eq22",
    "eq22_tstar", "eq22_level", "zeta0", "max_density_deviation", "max_amplitude_jump",
    "max_neighbours", "start_neighbours", "wall_reflections", "history_samples"};

static const char *const flag_names[] = {"fitted",        "top_reached", "roughness_ended",
                                         "compressible",  "noisy",       "clumped",
                                         "far_from_theory", "reflected"};

KHSPH_API const char *khsph_history_column_name(int column)
{
    return column >= 0 && column < KHSPH_HIST_COUNT_ ? column_names[column] : NULL;
}

KHSPH_API const char *khsph_stop_name(int reason)
{
    return reason >= 0 && reason <= KHSPH_STOP_SATURATED ? stop_names[reason] : NULL;
}

KHSPH_API const char *khsph_growth_item_name(int item)
{
    return item >= 0 && item < KHSPH_GROWTH_COUNT_ ? item_names[item] : NULL;
}

KHSPH_API const char *khsph_growth_flag_name(int bit)
{
    return bit >= 0 && bit < (int)(sizeof flag_names / sizeof flag_names[0]) ? flag_names[bit]
                                                                              : NULL;
}

/* ---- the history ---- */
void khsph__history_free(khsph_system *s)
{
    free(s->hist);
    s->hist = NULL;
    s->hist_n = s->hist_cap = 0;
}

static int history_reserve(khsph_system *s, size_t n)
{
    if (n <= s->hist_cap)
        return KHSPH_OK;
    size_t cap = s->hist_cap ? s->hist_cap : 256;
    while (cap < n)
        cap *= 2;
    double *h = realloc(s->hist, cap * KHSPH_HIST_COUNT_ * sizeof *h);
    if (!h)
        return khsph__fail(s, KHSPH_ERR_NOMEM, "cannot grow the amplitude history to %zu samples",
                           cap);
    s->hist = h;
    s->hist_cap = cap;
    return KHSPH_OK;
}

/* The stop rule the newest sample meets, in the order amplitude, roughness,
 * saturated; its message in the handle. */
static int check_stops(khsph_system *s, const double *row)
{
    const double *P = s->param, H = P[KHSPH_P_HEIGHT], dx = P[KHSPH_P_LENGTH] / P[KHSPH_P_NX];
    const double amp = row[KHSPH_HIST_AMPLITUDE], rough = row[KHSPH_HIST_ROUGHNESS];
    const double ts = row[KHSPH_HIST_TSTAR];
    if (P[KHSPH_P_STOP_AMPLITUDE] > 0.0 && amp > P[KHSPH_P_STOP_AMPLITUDE] * H) {
        s->stop = KHSPH_STOP_AMPLITUDE;
        return khsph__fail(s, KHSPH_STOPPED, "t* = %.6g: amplitude %.4g reached stop_amplitude = "
                           "%g H", ts, amp, P[KHSPH_P_STOP_AMPLITUDE]);
    }
    if (P[KHSPH_P_STOP_ROUGHNESS] > 0.0 && rough > P[KHSPH_P_STOP_ROUGHNESS] * dx) {
        s->stop = KHSPH_STOP_ROUGHNESS;
        return khsph__fail(s, KHSPH_STOPPED, "t* = %.6g: interface roughness %.3g dx reached "
                           "stop_roughness = %g dx", ts, rough / dx, P[KHSPH_P_STOP_ROUGHNESS]);
    }
    /* the growth is over and measured: the amplitude has passed the fit
     * window's top and twice its start (some sample reached them exactly
     * when the peak did) and fallen `frac` below its peak */
    const double frac = P[KHSPH_P_STOP_SATURATED];
    const double need = fmax(P[KHSPH_P_FIT_HI] * H, 2.0 * s->hist[KHSPH_HIST_AMPLITUDE]);
    if (frac > 0.0 && s->hist_peak >= need && amp <= (1.0 - frac) * s->hist_peak) {
        s->stop = KHSPH_STOP_SATURATED;
        return khsph__fail(s, KHSPH_STOPPED, "t* = %.6g: amplitude %.4g saturated: %g below its "
                           "peak %.4g after passing fit_hi = %g H and twice its start "
                           "(stop_saturated)", ts, amp, frac, s->hist_peak, P[KHSPH_P_FIT_HI]);
    }
    return KHSPH_OK;
}

static int append_sample(khsph_system *s)
{
    int rc = history_reserve(s, s->hist_n + 1);
    if (rc)
        return rc;
    double *row = s->hist + s->hist_n * KHSPH_HIST_COUNT_;
    row[KHSPH_HIST_STEP] = (double)s->steps;
    row[KHSPH_HIST_TIME] = s->t;
    khsph_tstar(s, &row[KHSPH_HIST_TSTAR]);
    double v[KHSPH_DIAG_COUNT_];
    if ((rc = khsph__sample_diags(s, v)) != KHSPH_OK)
        return rc;
    for (int c = KHSPH_HIST_AMPLITUDE; c < KHSPH_HIST_COUNT_; c++)
        row[c] = v[column_diag[c]];
    s->hist_n++;
    s->since_sample = 0;
    s->hist_peak = fmax(s->hist_peak, row[KHSPH_HIST_AMPLITUDE]);
    return KHSPH_OK;
}

int khsph__sample(khsph_system *s)
{
    int rc = append_sample(s);
    return rc ? rc : check_stops(s, s->hist + (s->hist_n - 1) * KHSPH_HIST_COUNT_);
}

int khsph__history_start(khsph_system *s)
{
    s->hist_n = 0;
    s->since_sample = 0;
    s->hist_peak = 0.0;
    s->stop = KHSPH_STOP_NONE;
    return s->param[KHSPH_P_SAMPLE_EVERY] > 0.0 ? append_sample(s) : KHSPH_OK;
}

int khsph__history_restore(khsph_system *s, const double *rows, size_t n)
{
    int rc = history_reserve(s, n);
    if (rc)
        return rc;
    if (n)
        memcpy(s->hist, rows, n * KHSPH_HIST_COUNT_ * sizeof *rows);
    s->hist_n = n;
    s->hist_peak = 0.0;
    for (size_t i = 0; i < n; i++)
        s->hist_peak = fmax(s->hist_peak, rows[i * KHSPH_HIST_COUNT_ + KHSPH_HIST_AMPLITUDE]);
    return KHSPH_OK;
}

KHSPH_API int khsph_history_count(const khsph_system *s, size_t *n)
{
    if (!s || !n)
        return KHSPH_ERR_NULL_ARG;
    *n = s->hist_n;
    return KHSPH_OK;
}

KHSPH_API int khsph_history(const khsph_system *s, int column, size_t first, size_t count,
                            double *dst)
{
    if (!s || (!dst && count))
        return KHSPH_ERR_NULL_ARG;
    if (column < 0 || column >= KHSPH_HIST_COUNT_)
        return khsph__fail(s, KHSPH_ERR_PARAM, "unknown history column %d (valid: 0 to %d)",
                           column, KHSPH_HIST_COUNT_ - 1);
    if (first > s->hist_n || count > s->hist_n - first)
        return khsph__fail(s, KHSPH_ERR_RANGE, "samples %zu..%zu asked for, but the history has "
                           "%zu", first, first + count, s->hist_n);
    for (size_t i = 0; i < count; i++)
        dst[i] = s->hist[(first + i) * KHSPH_HIST_COUNT_ + column];
    return KHSPH_OK;
}

KHSPH_API int khsph_stop_reason(const khsph_system *s, khsph_stop *reason)
{
    if (!s || !reason)
        return KHSPH_ERR_NULL_ARG;
    *reason = (khsph_stop)s->stop;
    return KHSPH_OK;
}

/* ---- the measured growth rate ---- */
/* One history to measure: t*, amplitude and optional columns (NULL). */
typedef struct series {
    size_t n;
    const double *ts, *amp, *rough, *dev, *nb;
    double reflections; /* NaN when unknown */
} series;

static khsph_fit_model model_of_seed(const double *P)
{
    const int seed = (int)P[KHSPH_P_SEED];
    return seed == KHSPH_SEED_EIGENMODE ? KHSPH_FIT_EXP
         : seed == KHSPH_SEED_FLOW      ? KHSPH_FIT_SINH
                                        : KHSPH_FIT_COSH;
}

/* The quality items of a series into v (khsph_growth_item), its flag bits
 * returned; floor: the window's bottom, from which amplitude jumps count. */
static unsigned quality(const series *h, double floor, double *v)
{
    double dev = NAN, jump = 0.0, nb_max = NAN, nb0 = NAN;
    for (size_t i = 0; i < h->n; i++) {
        if (h->dev)
            dev = i ? fmax(dev, h->dev[i]) : h->dev[i];
        if (h->nb) {
            nb_max = i ? fmax(nb_max, h->nb[i]) : h->nb[i];
            if (!isgreater(nb0, 0.0)) /* quiet: nb0 starts as NaN */
                nb0 = h->nb[i];
        }
        const double prev = i ? h->amp[i - 1] : 0.0;
        if (prev > 0.0 && prev >= floor)
            jump = fmax(jump, fabs(h->amp[i] / prev - 1.0));
    }
    v[KHSPH_GROWTH_MAX_DENSITY_DEVIATION] = dev;
    v[KHSPH_GROWTH_MAX_AMPLITUDE_JUMP] = jump;
    v[KHSPH_GROWTH_MAX_NEIGHBOURS] = nb_max;
    v[KHSPH_GROWTH_START_NEIGHBOURS] = nb0;
    v[KHSPH_GROWTH_WALL_REFLECTIONS] = h->reflections;
    unsigned flags = 0;
    /* isgreater: dev, nb0 and nb_max are NaN for a history without them, and an
     * ordered comparison with NaN would raise FE_INVALID */
    if (isgreater(dev, COMPRESSIBLE_DEVIATION))
        flags |= KHSPH_GROWTH_COMPRESSIBLE;
    if (jump > NOISY_JUMP)
        flags |= KHSPH_GROWTH_NOISY;
    if (isgreater(nb0, 0.0) && isgreater(nb_max, CLUMPED_FACTOR * nb0))
        flags |= KHSPH_GROWTH_CLUMPED;
    if (isgreater(h->reflections, 0.0))
        flags |= KHSPH_GROWTH_REFLECTED;
    return flags;
}

static int measure(const khsph_system *s, const series *h, khsph_fit_model model, double *out,
                   size_t count)
{
    double v[KHSPH_GROWTH_COUNT_];
    for (int k = 0; k < KHSPH_GROWTH_COUNT_; k++)
        v[k] = NAN;
    const double *P = s->param, H = P[KHSPH_P_HEIGHT], dx = P[KHSPH_P_LENGTH] / P[KHSPH_P_NX];
    if (model == KHSPH_FIT_BY_SEED)
        model = model_of_seed(P);
    const size_t n = h->n;
    const double zeta0 = n ? h->amp[0] : NAN;
    const double lo = P[KHSPH_P_FIT_LO] > 0.0 ? P[KHSPH_P_FIT_LO] * H : zeta0;
    const double hi = P[KHSPH_P_FIT_HI] * H;
    v[KHSPH_GROWTH_MODEL] = model;
    v[KHSPH_GROWTH_AMP_FROM] = lo;
    v[KHSPH_GROWTH_AMP_TO] = hi;
    v[KHSPH_GROWTH_ZETA0] = zeta0;
    v[KHSPH_GROWTH_HISTORY_SAMPLES] = (double)n;
    v[KHSPH_GROWTH_SAMPLES] = 0.0;
    v[KHSPH_GROWTH_EQ22_LEVEL] = P[KHSPH_P_EQ22_LEVEL] * H;
    if (khsph_linear_growth(s, &v[KHSPH_GROWTH_THEORY_UNBOUNDED], &v[KHSPH_GROWTH_THEORY]))
        v[KHSPH_GROWTH_THEORY] = v[KHSPH_GROWTH_THEORY_UNBOUNDED] = NAN;
    unsigned flags = quality(h, P[KHSPH_P_FIT_LO] * H, v);
    /* the samples before the roughness limit */
    size_t nf = n;
    const double limit = P[KHSPH_P_FIT_ROUGHNESS] * dx;
    if (limit > 0.0 && h->rough)
        for (size_t i = 0; i < n; i++)
            if (h->rough[i] > limit) {
                nf = i;
                v[KHSPH_GROWTH_ROUGHNESS_TSTAR] = h->ts[i];
                break;
            }
    for (size_t i = 0; i < n; i++)
        if (h->amp[i] >= hi) {
            flags |= KHSPH_GROWTH_TOP_REACHED;
            break;
        }
    double g22, t22;
    if (n > 1 && khsph_growth_eq22(h->ts, h->amp, n, zeta0, P[KHSPH_P_EQ22_LEVEL] * H, &g22,
                                   &t22) == KHSPH_OK) {
        v[KHSPH_GROWTH_EQ22] = g22;
        v[KHSPH_GROWTH_EQ22_TSTAR] = t22;
    }
    int rc = KHSPH_OK;
    size_t i0 = 0, i1 = 0;
    if (!(lo > 0.0) || !(lo < hi)) {
        rc = lo > 0.0 ? khsph__fail(s, KHSPH_ERR_RANGE,
                                    "the fit window's bottom %.4g m (fit_lo = %g H, or the first "
                                    "sample's amplitude when 0) is not below its top fit_hi = "
                                    "%g H", lo, P[KHSPH_P_FIT_LO], P[KHSPH_P_FIT_HI])
                      : khsph__fail(s, KHSPH_ERR_NODATA,
                                    "no growth rate: the fit window's bottom is %g m (%s); set "
                                    "fit_lo", lo, n ? "the first sample's amplitude"
                                                    : "no samples");
    } else {
        khsph__fit_window(h->amp, nf, lo, hi, &i0, &i1);
        double G, t0, t1;
        rc = khsph_fit_growth(h->ts, h->amp, nf, lo, hi, model, &G, &t0, &t1);
        if (rc == KHSPH_OK) {
            flags |= KHSPH_GROWTH_FITTED;
            v[KHSPH_GROWTH_RATE] = G;
            v[KHSPH_GROWTH_TSTAR_FROM] = t0;
            v[KHSPH_GROWTH_TSTAR_TO] = t1;
            v[KHSPH_GROWTH_SAMPLES] = (double)(i1 - i0);
            if (i1 == nf && nf < n)
                flags |= KHSPH_GROWTH_ROUGHNESS_ENDED;
            const double gw = v[KHSPH_GROWTH_THEORY];
            if (gw > 0.0 && fabs(G / gw - 1.0) > FAR_FROM_THEORY)
                flags |= KHSPH_GROWTH_FAR_FROM_THEORY;
            /* the early rate: up to 3/4 of the window's end in t* */
            const double t_end = nf < n ? h->ts[nf] : i1 < nf ? h->ts[i1] : h->ts[nf - 1];
            size_t m = 0;
            while (m < nf && h->ts[m] < EARLY_FRACTION * t_end)
                m++;
            double ge;
            if (khsph_fit_growth(h->ts, h->amp, m, lo, hi, model, &ge, NULL, NULL) == KHSPH_OK)
                v[KHSPH_GROWTH_RATE_EARLY] = ge;
        } else if (rc == KHSPH_ERR_NODATA) {
            rc = khsph__fail(s, rc, "no growth rate: %zu samples in the window %.4g..%.4g m (4 "
                             "needed) of %zu in the history%s", i1 - i0, lo, hi, n,
                             nf < n ? ", which the roughness limit (fit_roughness) cut short"
                                    : "");
        } else {
            rc = khsph__fail(s, rc, "the amplitude history is not finite");
        }
    }
    v[KHSPH_GROWTH_FLAGS] = (double)flags;
    memcpy(out, v, (count < KHSPH_GROWTH_COUNT_ ? count : KHSPH_GROWTH_COUNT_) * sizeof *v);
    return rc;
}

static int check_model(const khsph_system *s, khsph_fit_model model)
{
    if ((int)model < KHSPH_FIT_EXP || model > KHSPH_FIT_BY_SEED)
        return khsph__fail(s, KHSPH_ERR_RANGE, "unknown fit model %d (valid: 0 to %d)", (int)model,
                           KHSPH_FIT_BY_SEED);
    return KHSPH_OK;
}

KHSPH_API int khsph_growth(const khsph_system *s, khsph_fit_model model, double *out,
                           size_t count)
{
    if (!s || !out)
        return KHSPH_ERR_NULL_ARG;
    khsph__clear(s);
    int rc = check_model(s, model);
    if (rc)
        return rc;
    const size_t n = s->hist_n;
    double *col = malloc((n ? n : 1) * 5 * sizeof *col);
    if (!col)
        return khsph__fail(s, KHSPH_ERR_NOMEM, "out of memory for %zu samples", n);
    static const int cols[5] = {KHSPH_HIST_TSTAR, KHSPH_HIST_AMPLITUDE, KHSPH_HIST_ROUGHNESS,
                                KHSPH_HIST_DENSITY_DEVIATION, KHSPH_HIST_MAX_NEIGHBOURS};
    for (int c = 0; c < 5; c++)
        khsph_history(s, cols[c], 0, n, col + (size_t)c * n);
    series h = {n, col, col + n, col + 2 * n, col + 3 * n, col + 4 * n,
                s->have_particles ? s->reflections : NAN};
    rc = measure(s, &h, model, out, count);
    free(col);
    return rc;
}

KHSPH_API int khsph_growth_of(const khsph_system *s, size_t n, const double *tstar,
                              const double *amplitude, const double *roughness,
                              khsph_fit_model model, double *out, size_t count)
{
    if (!s || !out || (n && (!tstar || !amplitude)))
        return KHSPH_ERR_NULL_ARG;
    khsph__clear(s);
    int rc = check_model(s, model);
    if (rc)
        return rc;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(tstar[i]) || !isfinite(amplitude[i]) ||
            (roughness && !isfinite(roughness[i])) || (i && !(tstar[i] > tstar[i - 1])))
            return khsph__fail(s, KHSPH_ERR_RANGE, "sample %zu: t* and amplitude must be finite "
                               "and t* increasing", i);
    series h = {n, tstar, amplitude, roughness, NULL, NULL, NAN};
    return measure(s, &h, model, out, count);
}
