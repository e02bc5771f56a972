/* params.c -- the parameter table (names, units, defaults, bounds, flags,
 * choices), the presets of the scheme parameter, the effective value and
 * source of every parameter, and the derivation of Ri <-> (gravity, sigma)
 * (eq. 21). */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct param_def {
    const char *name, *units, *desc;
    double def, min, max;
    unsigned flags;
    const char *const *choices; /* NULL-terminated, for KHSPH_PFLAG_CHOICE */
} param_def;

static const char *const kernel_choices[] = {"quintic", "wendland2", NULL};
static const char *const walls_choices[] = {"ghost", "reflect", "barrier", NULL};
static const char *const seed_choices[] = {"displacement", "eigenmode", "flow", NULL};
static const char *const pressure_rule_choices[] = {"scaled", "positive", "dynamic", NULL};
static const char *const reference_choices[] = {"none", "light", NULL};
static const char *const sound_rule_choices[] = {"common", "equal_stiffness", NULL};
static const char *const carrier_choices[] = {"given", "gravity", "sigma", "split", NULL};
static const char *const scheme_choices[] = {"paper", "growth_rate", "shear_layer",
                                             "shear_layer_rate", NULL};

#define S KHSPH_PFLAG_STRUCTURAL
#define I KHSPH_PFLAG_INTEGER
#define C KHSPH_PFLAG_CHOICE
#define D KHSPH_PFLAG_DERIVABLE
#define G KHSPH_PFLAG_PRESET
/* the default of a parameter the preset governs: the preset's value */
#define BY_PRESET NAN

/* Indexed by khsph_param; the order is the enum's. */
static const param_def defs[KHSPH_P_COUNT_] = {
    [KHSPH_P_NX] = {"nx", "1", "particles per box length (dx = L/nx); the lattice is nx x (H/dx)",
                    150, 8, 4096, S | I, NULL},
    [KHSPH_P_DENSITY_RATIO] = {"density_ratio", "1", "rho2/rho1, heavy lower over light upper fluid",
                               2, 1, 1000, S, NULL},
    [KHSPH_P_VELOCITY] = {"velocity", "m/s", "U: upper fluid at +U, lower at -U (KHI set-up)",
                          0.5, 0, 100, S, NULL},
    [KHSPH_P_ZETA0] = {"zeta0", "1", "initial interface amplitude over H (KHI set-up)",
                       BY_PRESET, 0, 0.25, S | G, NULL},
    [KHSPH_P_RICHARDSON] = {"richardson", "1",
                            "Richardson number of eq. 21; set it when ri_carrier is not 'given'",
                            0, 0, 100, D, NULL},
    [KHSPH_P_GRAVITY] = {"gravity", "m/s^2", "gravitational acceleration, acting in -y",
                         0, 0, 1000, D, NULL},
    [KHSPH_P_SIGMA] = {"sigma", "N/m", "surface tension coefficient (CSF, eq. 12-15)",
                       0, 0, 1e6, D, NULL},
    [KHSPH_P_ALPHA] = {"alpha", "1", "artificial viscosity constant (eq. 10-11)",
                       BY_PRESET, 0, 10, G, NULL},
    [KHSPH_P_XSPH_EPSILON] = {"xsph_epsilon", "1", "XSPH velocity-averaging factor (eq. 19)",
                              0.1, 0, 1, 0, NULL},
    [KHSPH_P_SOUND_SPEED_FACTOR] = {"sound_speed_factor", "1",
                                    "c = factor * v_ref when sound_speed is 0 (the shear-layer "
                                    "presets: 40 where surface tension carries Ri)",
                                    BY_PRESET, 1, 1000, S | G, NULL},
    [KHSPH_P_BACKGROUND_PRESSURE] = {"background_pressure", "1",
                                     "p0 of eq. 17 in units of rho_heavy c^2", BY_PRESET, -1, 10,
                                     G, NULL},
    [KHSPH_P_KERNEL] = {"kernel", "1", "smoothing kernel: quintic (support 3h) or wendland2 (2h)",
                        KHSPH_KERNEL_QUINTIC, 0, 1, S | I | C, kernel_choices},
    [KHSPH_P_H_OVER_DX] = {"h_over_dx", "1",
                           "smoothing length over particle spacing (the shear-layer presets: 2 "
                           "where surface tension carries Ri)",
                           BY_PRESET, 0.5, 4, S | G, NULL},
    [KHSPH_P_CFL] = {"cfl", "1", "safety factor on every time-step limit (CFL, force, viscous, capillary)",
                     0.25, 1e-4, 2, 0, NULL},
    [KHSPH_P_THREADS] = {"threads", "1", "OpenMP threads used by this handle",
                         1, 1, 256, I, NULL},
    [KHSPH_P_RI_CARRIER] = {"ri_carrier", "1",
                            "which force carries richardson: given, gravity, sigma or split",
                            KHSPH_RI_GIVEN, 0, 3, I | C, carrier_choices},
    [KHSPH_P_RI_GRAVITY_FRACTION] = {"ri_gravity_fraction", "1",
                                     "share of Ri carried by gravity when ri_carrier is split",
                                     0.5, 0, 1, 0, NULL},
    [KHSPH_P_RHO1] = {"rho1", "kg/m^3", "density of the light (upper) fluid",
                      1000, 1e-3, 1e5, S, NULL},
    [KHSPH_P_LENGTH] = {"length", "m", "box length L, periodic in x", 1, 1e-3, 1e3, S, NULL},
    [KHSPH_P_HEIGHT] = {"height", "m", "box height H, free-slip walls at y = 0 and y = H",
                        1, 1e-3, 1e3, S, NULL},
    [KHSPH_P_SOUND_SPEED] = {"sound_speed", "m/s",
                             "artificial sound speed c; 0 = sound_speed_factor * v_ref", 0, 0,
                             1e5, S, NULL},
    [KHSPH_P_DT] = {"dt", "s", "fixed time step; 0 = adaptive (see cfl)", 0, 0, 1, 0, NULL},
    [KHSPH_P_MAX_DENSITY_DEVIATION] = {"max_density_deviation", "1",
                                       "failure when max abs(rho/rho0 - 1) exceeds this", 0.1, 1e-6,
                                       10, 0, NULL},
    [KHSPH_P_NORMAL_THRESHOLD] = {"normal_threshold", "1",
                                  "normals with h abs(grad C) below this are unreliable and unused",
                                  0.01, 0, 10, 0, NULL},
    [KHSPH_P_DT_MIN_RATIO] = {"dt_min_ratio", "1",
                              "failure when the time step falls below this times the first one",
                              1e-3, 0, 1, 0, NULL},
    [KHSPH_P_PROFILE] = {"profile", "1", "1: accumulate seconds per pass (khsph_get_timer)", 0,
                         0, 1, I, NULL},
    [KHSPH_P_WALLS] = {"walls", "1",
                       "mirror ghosts, and barrier: a repulsive layer of dx/4 at each wall "
                       "keeps particles in; ghost: nothing more; reflect: a particle that "
                       "crosses is reflected (free slip) and counted (a crossing stops the "
                       "run otherwise)",
                       KHSPH_WALLS_BARRIER, 0, 2, I | C, walls_choices},
    [KHSPH_P_SEED] = {"seed", "1",
                      "KHI perturbation: displacement (phases along the sine, the paper's), "
                      "eigenmode (plus the growing linear mode's velocity) or flow (a flat "
                      "interface started at the speed zeta0 G0: zeta0 (G0/G) sinh(G t), "
                      "G0 the rate without gravity and surface tension)",
                      BY_PRESET, 0, 2, S | I | C | G, seed_choices},
    [KHSPH_P_HYDROSTATIC_COMPRESSION] = {"hydrostatic_compression", "1",
                                         "when > 0 and sound_speed is 0, c is at least "
                                         "sqrt(gravity height / this), so that the rest "
                                         "state's compression g H / c^2 stays within it; 0: off",
                                         BY_PRESET, 0, 1, S | G, NULL},
    [KHSPH_P_BACKGROUND_PRESSURE_RULE] = {"background_pressure_rule", "1",
                                          "scaled: p0 = background_pressure rho_heavy c^2 "
                                          "(eq. 17); positive: the least initial force "
                                          "pressure is lifted to rho_light v_ref^2, and "
                                          "background_pressure rho_heavy c^2 is added; "
                                          "dynamic: the same, lifted to rho_heavy v_ref^2",
                                          BY_PRESET, 0, 2, S | I | C | G,
                                          pressure_rule_choices},
    [KHSPH_P_HYDROSTATIC_REFERENCE] = {"hydrostatic_reference", "1",
                                       "none: the pair force uses the pressure p; light: it "
                                       "uses p - rho_light g (H - y), and gravity acts as "
                                       "g (1 - rho_light/rho_i), the same equations with the "
                                       "light fluid's head taken out of the force",
                                       BY_PRESET, 0, 1, S | I | C | G,
                                       reference_choices},
    [KHSPH_P_SCHEME] = {"scheme", "1",
                        "preset: paper (the published scheme and start), growth_rate (set "
                        "up to measure the vortex sheet's linear growth rate), shear_layer "
                        "(a tanh shear layer of thickness 0.05 H, well posed: its rate over "
                        "several e-folds and its roll-up) or shear_layer_rate (the same "
                        "layer set up for its rate over more e-folds: a smaller seed, both "
                        "fluids at one stiffness, a later roughness limit); it fills in the "
                        "parameters marked preset that the caller does not set",
                        KHSPH_SCHEME_GROWTH_RATE, 0, 3, S | I | C, scheme_choices},
    [KHSPH_P_SAMPLE_EVERY] = {"sample_every", "1",
                              "steps between the samples of the amplitude history (0: no "
                              "history)",
                              5, 0, 1e6, I, NULL},
    [KHSPH_P_FIT_LO] = {"fit_lo", "1",
                        "bottom of the growth-rate fit window, fraction of H (0: the first "
                        "sample's amplitude)",
                        BY_PRESET, 0, 1, G, NULL},
    [KHSPH_P_FIT_HI] = {"fit_hi", "1", "top of the growth-rate fit window, fraction of H",
                        BY_PRESET, 1e-6, 1, G, NULL},
    [KHSPH_P_FIT_ROUGHNESS] = {"fit_roughness", "1",
                               "the fit window ends before the first sample whose interface "
                               "roughness exceeds this many dx (0: off)",
                               BY_PRESET, 0, 10, G, NULL},
    [KHSPH_P_EQ22_LEVEL] = {"eq22_level", "1",
                            "amplitude (fraction of H) at which the paper's eq. 22 is taken",
                            0.1, 1e-6, 1, 0, NULL},
    [KHSPH_P_STOP_AMPLITUDE] = {"stop_amplitude", "1",
                                "stop rule: the amplitude exceeds this fraction of H (0: off)",
                                0, 0, 1, 0, NULL},
    [KHSPH_P_STOP_ROUGHNESS] = {"stop_roughness", "1",
                                "stop rule: the interface roughness exceeds this many dx (0: "
                                "off)",
                                BY_PRESET, 0, 10, G, NULL},
    [KHSPH_P_STOP_SATURATED] = {"stop_saturated", "1",
                                "stop rule: past the fit window's top and twice its start, the "
                                "amplitude has fallen this fraction below its peak (0: off)",
                                0, 0, 0.99, 0, NULL},
    [KHSPH_P_SHEAR_THICKNESS] = {"shear_thickness", "1",
                                 "thickness delta of the shear layer over H: the set-up's "
                                 "velocity is U tanh((y - eta)/delta) across the interface eta "
                                 "(0: a vortex sheet, +-U; KHI set-up)",
                                 BY_PRESET, 0, 0.125, S | G, NULL},
    [KHSPH_P_KINEMATIC_VISCOSITY] = {"kinematic_viscosity", "m^2/s",
                                     "physical viscosity nu of both fluids (mu = rho nu), "
                                     "by the term of Morris et al. (1997), beside the "
                                     "artificial viscosity alpha; 0: inviscid (derived from "
                                     "layer_reynolds where that is > 0 and this is not set)",
                                     BY_PRESET, 0, 1e3, G, NULL},
    [KHSPH_P_LAYER_REYNOLDS] = {"layer_reynolds", "1",
                                "the shear layer's Reynolds number U delta / nu: where > 0, "
                                "kinematic_viscosity = velocity shear_thickness height / this "
                                "(0: kinematic_viscosity as set; the shear-layer presets: 250 "
                                "where surface tension carries Ri)",
                                BY_PRESET, 0, 1e9, G, NULL},
    [KHSPH_P_SOUND_SPEED_RULE] = {"sound_speed_rule", "1",
                                  "common: one sound speed c for both fluids; equal_stiffness: "
                                  "the denser fluid's is c sqrt(rho_min / rho0), so that both "
                                  "have the stiffness rho_min c^2 (the lighter keeps c)",
                                  BY_PRESET, 0, 1, S | I | C | G, sound_rule_choices},
    [KHSPH_P_ROUGHNESS_BAND] = {"roughness_band", "1",
                                "the interface roughness weights each heavy particle by "
                                "exp(-(y - y_m)^2 / (2 (band H)^2)), y_m the mean interface "
                                "height: the interface's own grid-scale modes, not the bulk "
                                "lattice's (0: every heavy particle alike)",
                                0, 0, 1, S, NULL},
    [KHSPH_P_DYE] = {"dye", "1",
                     "1: each particle carries a passive dye C, advected with it and diffused "
                     "at dye_diffusivity (khsph.h, the dye); 0: none",
                     0, 0, 1, S | I, NULL},
    [KHSPH_P_DYE_THICKNESS] = {"dye_thickness", "1",
                               "the dye's initial profile (1 - tanh((y - eta) / (this H))) / 2 "
                               "across the KHI set-up's interface eta (0: 1 in the heavy fluid, "
                               "0 in the light)",
                               0, 0, 0.25, S, NULL},
    [KHSPH_P_DYE_DIFFUSIVITY] = {"dye_diffusivity", "m^2/s",
                                 "the dye's diffusivity D (0: carried without diffusion; derived "
                                 "from layer_peclet where that is > 0 and this is not set)",
                                 0, 0, 1e3, 0, NULL},
    [KHSPH_P_LAYER_PECLET] = {"layer_peclet", "1",
                              "the shear layer's Peclet number U delta / D: where > 0, "
                              "dye_diffusivity = velocity shear_thickness height / this (0: "
                              "dye_diffusivity as set)",
                              0, 0, 1e9, 0, NULL},
    [KHSPH_P_SHIFTING] = {"shifting", "1",
                          "particle shifting: each step moves a particle by -this h velocity dt "
                          "sum_j grad W_s / psi_i, W_s the Wendland C2 kernel of support "
                          "1.95 dx, which damps the lattice's zigzag under pressure (khsph.h, "
                          "particle shifting; 0: off)",
                          0, 0, 100, 0, NULL},
    [KHSPH_P_BULK_PRESSURE] = {"bulk_pressure", "Pa",
                               "the pressure that each particle's own term of the pair force "
                               "carries at rest beyond 2 bulk_band H from H/2, in place of the "
                               "rest state's (KHI set-up only; khsph.h, the bulk's force "
                               "pressure; 0: off)",
                               0, 0, 1e9, S, NULL},
    [KHSPH_P_BULK_BAND] = {"bulk_band", "1",
                           "half-width / H of the band about H/2 where the pair force keeps "
                           "its sum form when bulk_pressure > 0 (the change is complete at "
                           "twice this)",
                           0.15, 0.01, 0.25, S, NULL},
};

#undef S
#undef I
#undef C
#undef D
#undef G
#undef BY_PRESET

/* The presets: the value of each governed parameter under each scheme
 * (khsph.h says why), filled in in this order; a value with `of` >= 0 is a
 * multiple of parameter `of`'s effective value (filled in before it), kept
 * within the parameter's range. */
typedef struct preset_value {
    double v;
    int of;
} preset_value;

static const struct {
    khsph_param p;
    preset_value by[4]; /* indexed by khsph_scheme */
} presets[] = {
    /* paper, growth_rate, shear_layer, shear_layer_rate */
    {KHSPH_P_SHEAR_THICKNESS, {{0.0, -1}, {0.0, -1}, {0.05, -1}, {0.05, -1}}},
    {KHSPH_P_KINEMATIC_VISCOSITY, {{0.0, -1}, {0.0, -1}, {0.0, -1}, {0.0, -1}}},
    {KHSPH_P_LAYER_REYNOLDS, {{0.0, -1}, {0.0, -1}, {0.0, -1}, {0.0, -1}}},
    {KHSPH_P_SEED,
     {{KHSPH_SEED_DISPLACEMENT, -1}, {KHSPH_SEED_FLOW, -1}, {KHSPH_SEED_FLOW, -1},
      {KHSPH_SEED_FLOW, -1}}},
    {KHSPH_P_ZETA0, {{0.03, -1}, {0.01, -1}, {0.002, -1}, {0.0002, -1}}},
    {KHSPH_P_ALPHA, {{0.001, -1}, {0.0, -1}, {0.0, -1}, {0.0, -1}}},
    {KHSPH_P_BACKGROUND_PRESSURE, {{0.005, -1}, {0.0, -1}, {0.0, -1}, {0.0, -1}}},
    {KHSPH_P_BACKGROUND_PRESSURE_RULE,
     {{KHSPH_PRESSURE_SCALED, -1}, {KHSPH_PRESSURE_POSITIVE, -1}, {KHSPH_PRESSURE_POSITIVE, -1},
      {KHSPH_PRESSURE_POSITIVE, -1}}},
    {KHSPH_P_HYDROSTATIC_REFERENCE,
     {{KHSPH_REFERENCE_NONE, -1}, {KHSPH_REFERENCE_LIGHT, -1}, {KHSPH_REFERENCE_LIGHT, -1},
      {KHSPH_REFERENCE_LIGHT, -1}}},
    {KHSPH_P_HYDROSTATIC_COMPRESSION,
     {{0.0, -1}, {0.5, KHSPH_P_MAX_DENSITY_DEVIATION}, {0.5, KHSPH_P_MAX_DENSITY_DEVIATION},
      {0.5, KHSPH_P_MAX_DENSITY_DEVIATION}}},
    {KHSPH_P_FIT_LO, {{0.0, -1}, {0.2, KHSPH_P_ZETA0}, {0.2, KHSPH_P_ZETA0}, {0.2, KHSPH_P_ZETA0}}},
    {KHSPH_P_FIT_HI, {{0.05, -1}, {2.0, KHSPH_P_ZETA0}, {0.02, -1}, {0.02, -1}}},
    {KHSPH_P_FIT_ROUGHNESS, {{0.0, -1}, {0.001, -1}, {0.001, -1}, {0.01, -1}}},
    {KHSPH_P_STOP_ROUGHNESS, {{0.0, -1}, {0.5, -1}, {0.0, -1}, {0.0, -1}}},
    {KHSPH_P_H_OVER_DX, {{1.0, -1}, {1.0, -1}, {1.0, -1}, {1.0, -1}}},
    {KHSPH_P_SOUND_SPEED_FACTOR, {{20.0, -1}, {20.0, -1}, {20.0, -1}, {20.0, -1}}},
    {KHSPH_P_SOUND_SPEED_RULE,
     {{KHSPH_SOUND_COMMON, -1}, {KHSPH_SOUND_COMMON, -1}, {KHSPH_SOUND_COMMON, -1},
      {KHSPH_SOUND_EQUAL_STIFFNESS, -1}}},
};
#define NPRESET (sizeof presets / sizeof presets[0])

/* shear_layer (and shear_layer_rate) where surface tension carries some of
 * Ri: a kernel twice as
 * wide and a sound speed twice as fast (the same time step, about 3.5 times
 * the work of a step), and a physical viscosity nu = U delta / 250 (the
 * layer's Reynolds number 250: a damping of the particle scale that does not
 * shrink with the grid), which carry its runs to t* = 4 where the particle
 * scale fails first otherwise (docs/STABILITY.md) */
static const struct {
    khsph_param p;
    double v;
} layer_tension[] = {{KHSPH_P_H_OVER_DX, 2.0},
                     {KHSPH_P_SOUND_SPEED_FACTOR, 40.0},
                     {KHSPH_P_LAYER_REYNOLDS, 250.0}};

/* Does surface tension carry some of Ri (or, with ri_carrier given, is
 * sigma set)?  From the effective values before derive(). */
static int carries_tension(const double *eff)
{
    const double ri = eff[KHSPH_P_RICHARDSON];
    switch ((int)eff[KHSPH_P_RI_CARRIER]) {
    case KHSPH_RI_SIGMA:
        return ri > 0.0;
    case KHSPH_RI_SPLIT:
        return ri > 0.0 && eff[KHSPH_P_RI_GRAVITY_FRACTION] < 1.0;
    case KHSPH_RI_GIVEN:
        return eff[KHSPH_P_SIGMA] > 0.0;
    default:
        return 0;
    }
}

int khsph__param_valid(khsph_param p) { return (int)p >= 0 && (int)p < KHSPH_P_COUNT_; }

static int derive(double *param, char *buf, size_t len);
static const char *const source_names[] = {"default", "preset", "caller", "derived"};

/* The effective values and their sources from the caller's values (user,
 * set) and the preset they choose: caller's value, else the preset's, else
 * the default; then the derived Ri or forces.  Once particles exist
 * (`fixed` non-NULL: the current effective values and sources) a structural
 * parameter keeps its value: what it set up stays what it reports. */
static int resolve(const double *user, const unsigned char *set, const double *fixed,
                   const unsigned char *fixed_src, double *eff, unsigned char *src, char *why,
                   size_t whylen)
{
    for (int p = 0; p < KHSPH_P_COUNT_; p++) {
        eff[p] = set[p] ? user[p] : defs[p].def;
        src[p] = set[p] ? KHSPH_SOURCE_CALLER : KHSPH_SOURCE_DEFAULT;
    }
    const int scheme = (int)eff[KHSPH_P_SCHEME];
    for (size_t k = 0; k < NPRESET; k++) {
        const khsph_param p = presets[k].p;
        const preset_value pv = presets[k].by[scheme];
        if (set[p])
            continue;
        eff[p] = pv.of >= 0 ? fmin(pv.v * eff[pv.of], defs[p].max) : pv.v;
        src[p] = KHSPH_SOURCE_PRESET;
    }
    const int layer_tension_on =
        (scheme == KHSPH_SCHEME_SHEAR_LAYER || scheme == KHSPH_SCHEME_SHEAR_LAYER_RATE) &&
        carries_tension(eff);
    if (layer_tension_on)
        for (size_t k = 0; k < sizeof layer_tension / sizeof layer_tension[0]; k++)
            if (!set[layer_tension[k].p])
                eff[layer_tension[k].p] = layer_tension[k].v;
    if (fixed)
        for (int p = 0; p < KHSPH_P_COUNT_; p++)
            if (defs[p].flags & KHSPH_PFLAG_STRUCTURAL) {
                eff[p] = fixed[p];
                src[p] = fixed_src[p];
            }
    /* nu from the layer's Reynolds number, with the velocity, thickness and
     * height that the particles were set up with; the caller's nu wins over a
     * preset's Reynolds number */
    const double re = eff[KHSPH_P_LAYER_REYNOLDS], delta = eff[KHSPH_P_SHEAR_THICKNESS];
    if (re > 0.0 && set[KHSPH_P_LAYER_REYNOLDS] && set[KHSPH_P_KINEMATIC_VISCOSITY]) {
        snprintf(why, whylen, "layer_reynolds = %g and kinematic_viscosity = %g are both set; "
                 "set one (layer_reynolds gives nu = velocity shear_thickness height / "
                 "layer_reynolds), the other to 0", re, eff[KHSPH_P_KINEMATIC_VISCOSITY]);
        return KHSPH_ERR_PARAM;
    }
    if (re > 0.0 && !set[KHSPH_P_KINEMATIC_VISCOSITY]) {
        eff[KHSPH_P_KINEMATIC_VISCOSITY] = eff[KHSPH_P_VELOCITY] * delta * eff[KHSPH_P_HEIGHT] / re;
        src[KHSPH_P_KINEMATIC_VISCOSITY] = KHSPH_SOURCE_DERIVED;
    }
    /* D from the layer's Peclet number, as nu from its Reynolds number */
    const double pe = eff[KHSPH_P_LAYER_PECLET];
    if (pe > 0.0 && set[KHSPH_P_DYE_DIFFUSIVITY] && eff[KHSPH_P_DYE_DIFFUSIVITY] > 0.0) {
        snprintf(why, whylen, "layer_peclet = %g and dye_diffusivity = %g are both set; set one "
                 "(layer_peclet gives D = velocity shear_thickness height / layer_peclet), the "
                 "other to 0", pe, eff[KHSPH_P_DYE_DIFFUSIVITY]);
        return KHSPH_ERR_PARAM;
    }
    if (pe > 0.0) {
        eff[KHSPH_P_DYE_DIFFUSIVITY] = eff[KHSPH_P_VELOCITY] * delta * eff[KHSPH_P_HEIGHT] / pe;
        src[KHSPH_P_DYE_DIFFUSIVITY] = KHSPH_SOURCE_DERIVED;
    }
    /* the shift's kernel reaches KHSPH__SHIFT_SUPPORT dx: the pair list's support must */
    const double reach = ((int)eff[KHSPH_P_KERNEL] == KHSPH_KERNEL_QUINTIC ? 3.0 : 2.0) *
                         eff[KHSPH_P_H_OVER_DX];
    if (eff[KHSPH_P_SHIFTING] > 0.0 && reach < KHSPH__SHIFT_SUPPORT) {
        snprintf(why, whylen, "shifting = %g needs the kernel's support to reach %g dx, the "
                 "shift's kernel's; with h_over_dx = %g it reaches %g dx (raise h_over_dx or "
                 "set shifting = 0)", eff[KHSPH_P_SHIFTING], KHSPH__SHIFT_SUPPORT,
                 eff[KHSPH_P_H_OVER_DX], reach);
        return KHSPH_ERR_PARAM;
    }
    const int given = (int)eff[KHSPH_P_RI_CARRIER] == KHSPH_RI_GIVEN;
    src[KHSPH_P_RICHARDSON] = given ? KHSPH_SOURCE_DERIVED : src[KHSPH_P_RICHARDSON];
    if (!given)
        src[KHSPH_P_GRAVITY] = src[KHSPH_P_SIGMA] = KHSPH_SOURCE_DERIVED;
    return derive(eff, why, whylen);
}

void khsph__params_init(khsph_system *s)
{
    char why[8];
    memset(s->user_set, 0, sizeof s->user_set);
    for (int p = 0; p < KHSPH_P_COUNT_; p++)
        s->user[p] = 0.0;
    (void)resolve(s->user, s->user_set, NULL, NULL, s->param, s->source, why, sizeof why);
}

void khsph__params_restore(khsph_system *s, const double *value, const unsigned char *source)
{
    for (int p = 0; p < KHSPH_P_COUNT_; p++) {
        s->param[p] = s->user[p] = value[p];
        s->source[p] = source[p];
        s->user_set[p] = source[p] == KHSPH_SOURCE_CALLER;
    }
}

KHSPH_API int khsph_param_count(void) { return KHSPH_P_COUNT_; }

KHSPH_API int khsph_param_lookup(const char *name, khsph_param *p)
{
    if (!name || !p)
        return KHSPH_ERR_NULL_ARG;
    for (int i = 0; i < KHSPH_P_COUNT_; i++)
        if (strcmp(defs[i].name, name) == 0) {
            *p = (khsph_param)i;
            return KHSPH_OK;
        }
    return KHSPH_ERR_PARAM;
}

KHSPH_API const char *khsph_param_name(khsph_param p)
{
    return khsph__param_valid(p) ? defs[p].name : NULL;
}

KHSPH_API const char *khsph_param_units(khsph_param p)
{
    return khsph__param_valid(p) ? defs[p].units : NULL;
}

KHSPH_API const char *khsph_param_description(khsph_param p)
{
    return khsph__param_valid(p) ? defs[p].desc : NULL;
}

KHSPH_API int khsph_param_info(khsph_param p, double *def, double *min, double *max,
                               unsigned *flags)
{
    if (!khsph__param_valid(p))
        return KHSPH_ERR_PARAM;
    if (def) { /* a new system's value */
        double user[KHSPH_P_COUNT_] = {0}, eff[KHSPH_P_COUNT_];
        unsigned char set[KHSPH_P_COUNT_] = {0}, src[KHSPH_P_COUNT_];
        char why[8];
        (void)resolve(user, set, NULL, NULL, eff, src, why, sizeof why);
        *def = eff[p];
    }
    if (min)
        *min = defs[p].min;
    if (max)
        *max = defs[p].max;
    if (flags)
        *flags = defs[p].flags;
    return KHSPH_OK;
}

KHSPH_API const char *khsph_param_choice(khsph_param p, int value)
{
    if (!khsph__param_valid(p) || !defs[p].choices || value < 0)
        return NULL;
    for (int i = 0; defs[p].choices[i]; i++)
        if (i == value)
            return defs[p].choices[i];
    return NULL;
}

KHSPH_API const char *khsph_param_flag_name(int bit)
{
    static const char *const names[] = {"structural", "integer", "choice", "derivable",
                                        "preset"};
    return bit >= 0 && bit < (int)(sizeof names / sizeof names[0]) ? names[bit] : NULL;
}

KHSPH_API const char *khsph_param_source_name(int source)
{
    return source >= 0 && source <= KHSPH_SOURCE_DERIVED ? source_names[source] : NULL;
}

KHSPH_API int khsph_param_source(const khsph_system *s, khsph_param p,
                                 khsph_source *source)
{
    if (!s || !source)
        return KHSPH_ERR_NULL_ARG;
    if (!khsph__param_valid(p))
        return khsph__fail(s, KHSPH_ERR_PARAM, "unknown parameter %d (valid: 0 to %d)", (int)p,
                           KHSPH_P_COUNT_ - 1);
    *source = (khsph_source)s->source[p];
    return KHSPH_OK;
}

/* Is p derived (not settable) under the current ri_carrier? */
static int is_derived(const double *param, khsph_param p)
{
    int carrier = (int)param[KHSPH_P_RI_CARRIER];
    if (p == KHSPH_P_RICHARDSON)
        return carrier == KHSPH_RI_GIVEN;
    if (p == KHSPH_P_GRAVITY || p == KHSPH_P_SIGMA)
        return carrier != KHSPH_RI_GIVEN;
    return 0;
}

/* eq. 21 with k = 2 pi / L, U1 = +U, U2 = -U. On an impossible combination
 * returns an error and a message in buf. */
static int derive(double *param, char *buf, size_t len)
{
    double rho1 = param[KHSPH_P_RHO1], rho2 = rho1 * param[KHSPH_P_DENSITY_RATIO];
    double du = 2.0 * param[KHSPH_P_VELOCITY], k = 2.0 * KHSPH__PI / param[KHSPH_P_LENGTH];
    /* Ri per unit of (g drho + k^2 sigma); undefined without shear */
    double scale = du > 0.0 ? (rho1 + rho2) / (k * rho1 * rho2 * du * du) : 0.0;
    int carrier = (int)param[KHSPH_P_RI_CARRIER];
    if (carrier == KHSPH_RI_GIVEN) {
        double num = param[KHSPH_P_GRAVITY] * (rho2 - rho1) + k * k * param[KHSPH_P_SIGMA];
        param[KHSPH_P_RICHARDSON] = du > 0.0 ? scale * num : (num > 0.0 ? INFINITY : 0.0);
        return KHSPH_OK;
    }
    double ri = param[KHSPH_P_RICHARDSON];
    double fg = carrier == KHSPH_RI_GRAVITY ? 1.0
              : carrier == KHSPH_RI_SIGMA   ? 0.0
                                            : param[KHSPH_P_RI_GRAVITY_FRACTION];
    double g = 0.0, sigma = 0.0;
    if (ri > 0.0 && !(du > 0.0)) {
        snprintf(buf, len, "richardson = %g cannot be carried by forces when velocity = 0 "
                 "(Ri is undefined without shear); set ri_carrier = given", ri);
        return KHSPH_ERR_RANGE;
    }
    if (ri > 0.0 && fg > 0.0 && !(rho2 > rho1)) {
        snprintf(buf, len, "richardson = %g cannot be carried by gravity when density_ratio = 1 "
                 "(no buoyancy); use ri_carrier = sigma", ri);
        return KHSPH_ERR_RANGE;
    }
    if (ri > 0.0) {
        if (fg > 0.0)
            g = fg * ri / (scale * (rho2 - rho1));
        sigma = (1.0 - fg) * ri / (scale * k * k);
    }
    param[KHSPH_P_GRAVITY] = g;
    param[KHSPH_P_SIGMA] = sigma;
    return KHSPH_OK;
}

/* Structural parameters lock once particles exist.  Ri may still be re-derived
 * after set-up: what it depends on (rho, U, L) is structural already. */
static int is_locked(const khsph_system *s, khsph_param p)
{
    return s->have_particles && (defs[p].flags & KHSPH_PFLAG_STRUCTURAL);
}

KHSPH_API int khsph_set(khsph_system *s, khsph_param p, double value)
{
    if (!s)
        return KHSPH_ERR_NULL_ARG;
    khsph__clear(s);
    if (!khsph__param_valid(p))
        return khsph__fail(s, KHSPH_ERR_PARAM, "unknown parameter %d (valid: 0 to %d)", (int)p,
                           KHSPH_P_COUNT_ - 1);
    const param_def *d = &defs[p];
    if (!isfinite(value))
        return khsph__fail(s, KHSPH_ERR_RANGE, "%s = %g is not finite; allowed range [%g, %g]",
                           d->name, value, d->min, d->max);
    if (value < d->min || value > d->max)
        return khsph__fail(s, KHSPH_ERR_RANGE, "%s = %g is out of range; allowed range [%g, %g]",
                           d->name, value, d->min, d->max);
    if ((d->flags & KHSPH_PFLAG_INTEGER) && value != floor(value))
        return khsph__fail(s, KHSPH_ERR_RANGE, "%s = %g must be an integer in [%g, %g]", d->name,
                           value, d->min, d->max);
    if (is_locked(s, p))
        return khsph__fail(s, KHSPH_ERR_STAGE,
                           "%s is structural and cannot change once particles exist", d->name);
    if (is_derived(s->param, p))
        return khsph__fail(s, KHSPH_ERR_DERIVED,
                           "%s is derived while ri_carrier = %s; %s", d->name,
                           carrier_choices[(int)s->param[KHSPH_P_RI_CARRIER]],
                           p == KHSPH_P_RICHARDSON
                               ? "set ri_carrier to gravity, sigma or split to set it"
                               : "set ri_carrier = given to set it directly");
    double user[KHSPH_P_COUNT_], eff[KHSPH_P_COUNT_];
    unsigned char set[KHSPH_P_COUNT_], src[KHSPH_P_COUNT_];
    memcpy(user, s->user, sizeof user);
    memcpy(set, s->user_set, sizeof set);
    user[p] = value;
    set[p] = 1;
    char why[256];
    int rc = resolve(user, set, s->have_particles ? s->param : NULL, s->source, eff, src, why,
                     sizeof why);
    if (rc != KHSPH_OK)
        return khsph__fail(s, rc, "%s = %g rejected: %s", d->name, value, why);
    memcpy(s->user, user, sizeof user);
    memcpy(s->user_set, set, sizeof set);
    memcpy(s->param, eff, sizeof eff);
    memcpy(s->source, src, sizeof src);
    if (p == KHSPH_P_STOP_AMPLITUDE || p == KHSPH_P_STOP_ROUGHNESS ||
        p == KHSPH_P_STOP_SATURATED)
        s->stop = KHSPH_STOP_NONE; /* a stop rule set again is checked afresh */
    if (s->have_particles) {
        s->g = s->param[KHSPH_P_GRAVITY];
        s->sigma = s->param[KHSPH_P_SIGMA];
        khsph__set_p0(s);
    }
    return KHSPH_OK;
}

KHSPH_API int khsph_get(const khsph_system *s, khsph_param p, double *value)
{
    if (!s || !value)
        return KHSPH_ERR_NULL_ARG;
    if (!khsph__param_valid(p))
        return KHSPH_ERR_PARAM;
    *value = s->param[p];
    return KHSPH_OK;
}

static int lookup_or_fail(khsph_system *s, const char *name, khsph_param *p)
{
    if (khsph_param_lookup(name, p) == KHSPH_OK)
        return KHSPH_OK;
    return khsph__fail(s, KHSPH_ERR_PARAM, "unknown parameter '%s'", name);
}

KHSPH_API int khsph_set_by_name(khsph_system *s, const char *name, double value)
{
    if (!s || !name)
        return KHSPH_ERR_NULL_ARG;
    khsph_param p;
    int rc = lookup_or_fail(s, name, &p);
    return rc ? rc : khsph_set(s, p, value);
}

KHSPH_API int khsph_get_by_name(const khsph_system *s, const char *name, double *value)
{
    if (!s || !name || !value)
        return KHSPH_ERR_NULL_ARG;
    khsph_param p;
    if (khsph_param_lookup(name, &p) != KHSPH_OK)
        return KHSPH_ERR_PARAM;
    return khsph_get(s, p, value);
}

KHSPH_API int khsph_set_text(khsph_system *s, const char *name, const char *text)
{
    if (!s || !name || !text)
        return KHSPH_ERR_NULL_ARG;
    khsph_param p;
    int rc = lookup_or_fail(s, name, &p);
    if (rc)
        return rc;
    const param_def *d = &defs[p];
    if (d->choices)
        for (int i = 0; d->choices[i]; i++)
            if (strcmp(d->choices[i], text) == 0)
                return khsph_set(s, p, (double)i);
    char *end = NULL;
    double v = strtod(text, &end);
    while (end && (*end == ' ' || *end == '\t'))
        end++;
    if (end == text || !end || *end != '\0') {
        if (d->choices) {
            char list[128] = "";
            for (int i = 0; d->choices[i]; i++) {
                strncat(list, i ? ", " : "", sizeof list - strlen(list) - 1);
                strncat(list, d->choices[i], sizeof list - strlen(list) - 1);
            }
            return khsph__fail(s, KHSPH_ERR_RANGE, "%s = '%s' is not one of: %s", name, text,
                               list);
        }
        return khsph__fail(s, KHSPH_ERR_RANGE, "%s = '%s' is not a number; allowed range [%g, %g]",
                           name, text, d->min, d->max);
    }
    return khsph_set(s, p, v);
}
