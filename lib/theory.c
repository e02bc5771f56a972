/* theory.c -- linear stability theory of the two-layer KH problem and the
 * growth-rate measures (exponential fits, the paper's eq. 22).  Pure
 * functions; docs/theory.md states the theory they follow. */
#include "internal.h"

#include <math.h>

static int bad(double v) { return !isfinite(v); }

KHSPH_API int khsph_theory_richardson(double rho1, double rho2, double du, double g,
                                      double sigma, double k, double *ri)
{
    if (!ri)
        return KHSPH_ERR_NULL_ARG;
    if (bad(rho1) || bad(rho2) || bad(du) || bad(g) || bad(sigma) || bad(k) || !(rho1 > 0.0) ||
        !(rho2 >= rho1) || du == 0.0 || !(k > 0.0))
        return KHSPH_ERR_RANGE;
    *ri = (rho1 + rho2) / (k * rho1 * rho2 * du * du) * (g * (rho2 - rho1) + k * k * sigma);
    return KHSPH_OK;
}

static double coth_or_one(double kh)
{
    return (kh > 0.0 && isfinite(kh)) ? 1.0 / tanh(kh) : 1.0;
}

/* The two roots w = wc +- lam (D >= 0, neutral) or wc +- i lam (D < 0,
 * growing and decaying) of
 * rho1 coth(k h1) (w - k U1)^2 + rho2 coth(k h2) (w - k U2)^2 = K. */
int khsph__theory_roots(double rho1, double rho2, double u1, double u2, double g, double sigma,
                        double k, double h1, double h2, double *wc, double *lam, int *growing)
{
    if (bad(rho1) || bad(rho2) || bad(u1) || bad(u2) || bad(g) || bad(sigma) || bad(k) ||
        isnan(h1) || isnan(h2) || !(rho1 > 0.0) || !(rho2 > 0.0) || !(k > 0.0))
        return KHSPH_ERR_RANGE;
    double c1 = rho1 * coth_or_one(k * h1), c2 = rho2 * coth_or_one(k * h2);
    double K = k * g * (rho2 - rho1) + sigma * k * k * k;
    double A = c1 + c2, B = -2.0 * k * (c1 * u1 + c2 * u2);
    double C = k * k * (c1 * u1 * u1 + c2 * u2 * u2) - K;
    double D = B * B - 4.0 * A * C;
    *wc = -B / (2.0 * A);
    *lam = sqrt(fabs(D)) / (2.0 * A);
    *growing = D < 0.0;
    return KHSPH_OK;
}

KHSPH_API int khsph_theory_omega(double rho1, double rho2, double u1, double u2, double g,
                                 double sigma, double k, double h1, double h2, double *omega_re,
                                 double *omega_im)
{
    if (!omega_re || !omega_im)
        return KHSPH_ERR_NULL_ARG;
    double wc, lam;
    int growing;
    int rc = khsph__theory_roots(rho1, rho2, u1, u2, g, sigma, k, h1, h2, &wc, &lam, &growing);
    if (rc)
        return rc;
    *omega_re = growing ? wc : wc + lam;
    *omega_im = growing ? lam : 0.0;
    return KHSPH_OK;
}

KHSPH_API int khsph_theory_growth_rate(double r, double ri, int walls, double *G)
{
    if (!G)
        return KHSPH_ERR_NULL_ARG;
    if (bad(r) || bad(ri) || !(r > 0.0) || ri < 0.0)
        return KHSPH_ERR_RANGE;
    double G0 = 2.0 * KHSPH__PI * sqrt(r) / (1.0 + r);
    double v = 1.0 - ri * (walls ? tanh(KHSPH__PI) : 1.0);
    *G = v > 0.0 ? G0 * sqrt(v) : 0.0;
    return KHSPH_OK;
}

KHSPH_API int khsph_linear_growth(const khsph_system *s, double *g_inf, double *g_walls)
{
    if (!s)
        return KHSPH_ERR_NULL_ARG;
    const double *P = s->param;
    double U = P[KHSPH_P_VELOCITY], H = P[KHSPH_P_HEIGHT], rho1 = P[KHSPH_P_RHO1];
    double rho2 = rho1 * P[KHSPH_P_DENSITY_RATIO], k = 2.0 * KHSPH__PI / P[KHSPH_P_LENGTH];
    if (!(U > 0.0))
        return khsph__fail(s, KHSPH_ERR_RANGE,
                           "linear growth needs velocity > 0 (t* is undefined without shear)");
    double re, im;
    for (int walls = 0; walls <= 1; walls++) {
        double *out = walls ? g_walls : g_inf;
        if (!out)
            continue;
        double d = walls ? 0.5 * H : INFINITY;
        int rc = khsph_theory_omega_layer(rho1, rho2, U, -U, P[KHSPH_P_GRAVITY], P[KHSPH_P_SIGMA],
                                          k, d, d, P[KHSPH_P_SHEAR_THICKNESS] * H, &re, &im);
        if (rc)
            return khsph__fail(s, rc, "no linear theory for these parameters (shear_thickness "
                               "%g: the walls must be 4 thicknesses from the interface)",
                               P[KHSPH_P_SHEAR_THICKNESS]);
        *out = im * H / (2.0 * U);
    }
    return KHSPH_OK;
}

/* ---- fits ---- */
KHSPH_API const char *khsph_fit_model_name(int model)
{
    static const char *const names[] = {"exp", "cosh", "sinh", "by_seed"};
    return model >= 0 && model <= KHSPH_FIT_BY_SEED ? names[model] : NULL;
}


/* Window [i0, i1): from the first sample >= lo to before the first sample
 * > hi after it. */
int khsph__fit_window(const double *amp, size_t n, double lo, double hi, size_t *i0, size_t *i1)
{
    size_t a = 0;
    while (a < n && !(amp[a] >= lo))
        a++;
    size_t b = a;
    while (b < n && amp[b] <= hi && amp[b] > 0.0)
        b++;
    *i0 = a;
    *i1 = b;
    return b - a >= 4 ? KHSPH_OK : KHSPH_ERR_NODATA;
}

/* Relative least squares of amp ~ a e^{G t} + b e^{-G t}; returns the residual
 * and leaves the best (a, b) implicit.  Times are taken from t0. */
static double cosh_residual(const double *t, const double *amp, size_t i0, size_t i1, double t0,
                            double G)
{
    double s11 = 0, s12 = 0, s22 = 0, r1 = 0, r2 = 0;
    for (size_t i = i0; i < i1; i++) {
        double w = 1.0 / (amp[i] * amp[i]);
        double e1 = exp(G * (t[i] - t0)), e2 = exp(-G * (t[i] - t0));
        s11 += w * e1 * e1;
        s12 += w * e1 * e2;
        s22 += w * e2 * e2;
        r1 += w * e1 * amp[i];
        r2 += w * e2 * amp[i];
    }
    double det = s11 * s22 - s12 * s12;
    if (!(fabs(det) > 1e-14 * s11 * s22))
        return INFINITY;
    double a = (r1 * s22 - r2 * s12) / det, b = (s11 * r2 - s12 * r1) / det;
    double res = 0.0;
    for (size_t i = i0; i < i1; i++) {
        double m = a * exp(G * (t[i] - t0)) + b * exp(-G * (t[i] - t0));
        res += (m - amp[i]) * (m - amp[i]) / (amp[i] * amp[i]);
    }
    return res;
}

/* The flow seed's linear response with signed rate G: sinh(G t) for G > 0,
 * sin(-G t) for G < 0 (the stable side, Omega = -G), t at G = 0. */
static double sinh_signed(double G, double t)
{
    return G > 0.0 ? sinh(G * t) : G < 0.0 ? sin(-G * t) : t;
}

/* Relative least squares of amp ~ a sinh_signed(G, t), t from 0 (the flow
 * seed's start, zeta(0) = 0); the best a for this G is implicit. */
static double sinh_residual(const double *t, const double *amp, size_t i0, size_t i1, double G)
{
    double ss = 0, sz = 0;
    for (size_t i = i0; i < i1; i++) {
        double w = 1.0 / (amp[i] * amp[i]), e = sinh_signed(G, t[i]);
        ss += w * e * e;
        sz += w * e * amp[i];
    }
    if (!(ss > 0.0))
        return INFINITY;
    double a = sz / ss, res = 0.0;
    for (size_t i = i0; i < i1; i++) {
        double m = a * sinh_signed(G, t[i]);
        res += (m - amp[i]) * (m - amp[i]) / (amp[i] * amp[i]);
    }
    return res;
}

/* residual of the model at G, over the window */
static double model_residual(khsph_fit_model model, const double *t, const double *amp, size_t i0,
                             size_t i1, double G)
{
    return model == KHSPH_FIT_COSH ? cosh_residual(t, amp, i0, i1, t[i0], G)
                                   : sinh_residual(t, amp, i0, i1, G);
}

KHSPH_API int khsph_fit_growth(const double *t, const double *amp, size_t n, double lo, double hi,
                               khsph_fit_model model, double *rate, double *t_from, double *t_to)
{
    if (!t || !amp || !rate)
        return KHSPH_ERR_NULL_ARG;
    if (bad(lo) || bad(hi) || !(lo > 0.0) || !(hi > lo) ||
        (model != KHSPH_FIT_EXP && model != KHSPH_FIT_COSH && model != KHSPH_FIT_SINH))
        return KHSPH_ERR_RANGE;
    for (size_t i = 0; i < n; i++)
        if (bad(t[i]) || bad(amp[i]))
            return KHSPH_ERR_RANGE;
    size_t i0, i1;
    int rc = khsph__fit_window(amp, n, lo, hi, &i0, &i1);
    if (rc)
        return rc;
    /* log-linear least squares: the exponential rate and the start of the search */
    double st = 0, sl = 0, stt = 0, stl = 0, m = (double)(i1 - i0);
    for (size_t i = i0; i < i1; i++) {
        double l = log(amp[i]);
        st += t[i];
        sl += l;
        stt += t[i] * t[i];
        stl += t[i] * l;
    }
    double den = m * stt - st * st;
    if (!(den > 0.0))
        return KHSPH_ERR_NODATA;
    double gexp = (m * stl - st * sl) / den;
    double G = gexp;
    if (model != KHSPH_FIT_EXP) {
        /* scan then golden-section refinement of the 1-D residual in G */
        double span = t[i1 - 1] - t[i0];
        if (model == KHSPH_FIT_SINH)
            span = t[i1 - 1]; /* the model's clock starts at t = 0 */
        if (!(span > 0.0))
            return KHSPH_ERR_NODATA;
        double gmax = fmax(4.0 * fabs(gexp), 20.0 / span), best = INFINITY, gb = 0.0;
        const int nscan = 400;
        /* the sinh model's rate is signed (negative: the stable side's sin) */
        const int k0 = model == KHSPH_FIT_SINH ? -nscan : 1;
        for (int k = k0; k <= nscan; k++) {
            double g = gmax * k / nscan, r = model_residual(model, t, amp, i0, i1, g);
            if (r < best)
                best = r, gb = g;
        }
        double a = gb - gmax / nscan, b = gb + gmax / nscan;
        if (model == KHSPH_FIT_COSH)
            a = fmax(a, 1e-9);
        const double phi = 0.6180339887498949;
        double c = b - phi * (b - a), d = a + phi * (b - a);
        double fc = model_residual(model, t, amp, i0, i1, c);
        double fd = model_residual(model, t, amp, i0, i1, d);
        for (int it = 0; it < 100 && b - a > 1e-12 * fmax(fabs(a), fabs(b)); it++) {
            if (fc < fd) {
                b = d, d = c, fd = fc;
                c = b - phi * (b - a);
                fc = model_residual(model, t, amp, i0, i1, c);
            } else {
                a = c, c = d, fc = fd;
                d = a + phi * (b - a);
                fd = model_residual(model, t, amp, i0, i1, d);
            }
        }
        G = 0.5 * (a + b);
    }
    *rate = G;
    if (t_from)
        *t_from = t[i0];
    if (t_to)
        *t_to = t[i1 - 1];
    return KHSPH_OK;
}

KHSPH_API int khsph_growth_eq22(const double *tstar, const double *amp, size_t n, double zeta0,
                                double level, double *gn, double *t_at)
{
    if (!tstar || !amp || !gn)
        return KHSPH_ERR_NULL_ARG;
    if (bad(zeta0) || bad(level) || !(zeta0 > 0.0) || !(level > 0.0))
        return KHSPH_ERR_RANGE;
    for (size_t i = 1; i < n; i++) {
        if (bad(amp[i]) || bad(tstar[i]))
            return KHSPH_ERR_RANGE;
        if (amp[i] >= level && amp[i - 1] < level) {
            double f = (level - amp[i - 1]) / (amp[i] - amp[i - 1]);
            double ta = tstar[i - 1] + f * (tstar[i] - tstar[i - 1]);
            if (!(ta > 0.0))
                return KHSPH_ERR_NODATA;
            *gn = (level / zeta0 - 1.0) / ta;
            if (t_at)
                *t_at = ta;
            return KHSPH_OK;
        }
    }
    return KHSPH_ERR_NODATA;
}
