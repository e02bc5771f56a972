/*
 * khsph.h -- the whole public API of libkhsph.
 *
 * libkhsph simulates the two-phase Kelvin-Helmholtz instability (KHI) by
 * weakly compressible smoothed particle hydrodynamics, following Shadloo &
 * Yildiz, "Kelvin-Helmholtz instability by SPH".  What is not declared in this
 * file is not API.
 *
 * Conventions
 *  - Every function that can fail returns an int status: KHSPH_OK (0) or a
 *    negative KHSPH_ERR_* code.  Codes are pinned forever.  khsph_strerror()
 *    gives the static text of a code; khsph_errmsg() gives the handle's message
 *    about the last failure (what exactly was wrong).
 *  - SI units throughout: m, s, kg/m^3 (2D densities are per unit depth, so a
 *    particle mass is kg/m), Pa, N/m.
 *  - Phases: 1 is the upper, lighter fluid (density rho1); 2 is the lower,
 *    heavier fluid (density rho2 = density_ratio * rho1).
 *  - Threads: distinct handles are independent; one handle must be used by one
 *    thread at a time.  The library has no global mutable state.
 *  - The library never aborts, exits or prints.
 */
#ifndef KHSPH_H
#define KHSPH_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* ---- version ----------------------------------------------------------- */
/* The one place the version is written: meson.build reads these three
 * numbers (scripts/version.py), the string is made from them. */
#define KHSPH_VERSION_MAJOR 0
#define KHSPH_VERSION_MINOR 2
#define KHSPH_VERSION_PATCH 0
#define KHSPH_VERSION_NUMBER \
    (KHSPH_VERSION_MAJOR * 10000 + KHSPH_VERSION_MINOR * 100 + KHSPH_VERSION_PATCH)
#define KHSPH__STRINGIFY(x) #x
#define KHSPH__EXPAND(x) KHSPH__STRINGIFY(x)
#define KHSPH_VERSION_STRING                                                 \
    KHSPH__EXPAND(KHSPH_VERSION_MAJOR) "." KHSPH__EXPAND(KHSPH_VERSION_MINOR) \
        "." KHSPH__EXPAND(KHSPH_VERSION_PATCH)

/* ---- symbol visibility ------------------------------------------------- */
#if defined(_WIN32) && defined(KHSPH_BUILDING_DLL)
#define KHSPH_API __declspec(dllexport)
#elif defined(__GNUC__) && __GNUC__ >= 4
#define KHSPH_API __attribute__((visibility("default")))
#else
#define KHSPH_API
#endif

/** Run-time version: MAJOR*10000 + MINOR*100 + PATCH.  Same major, same ABI. */
KHSPH_API unsigned khsph_version_number(void);
/** Run-time version as "MAJOR.MINOR.PATCH" (static storage). */
KHSPH_API const char *khsph_version_string(void);
/** 1 if the library was built with the named feature ("openmp", "hdf5"), else 0. */
KHSPH_API int khsph_has_feature(const char *name);

/* ---- errors ------------------------------------------------------------ */
/* One list generates the codes and their texts.  Values never change. */
#define KHSPH_ERRNO_MAP(XX)                                                   \
    XX(NULL_ARG,   -1, "a required pointer argument is NULL")                 \
    XX(NOMEM,      -2, "out of memory")                                       \
    XX(PARAM,      -3, "unknown parameter, field or diagnostic")              \
    XX(RANGE,      -4, "value out of range or not finite")                    \
    XX(STAGE,      -5, "call not allowed at this stage of the system")        \
    XX(ARG,        -6, "invalid argument")                                    \
    XX(NONFINITE,  -7, "simulation produced a non-finite value")              \
    XX(DENSITY,    -8, "density deviation beyond the allowed bound")          \
    XX(ESCAPE,     -9, "a particle left the box")                             \
    XX(DT,        -10, "time step collapsed")                                 \
    XX(DERIVED,   -11, "parameter is derived from others in this mode")       \
    XX(IO,        -12, "file input/output failed")                            \
    XX(FORMAT,    -13, "malformed or incompatible file")                      \
    XX(UNSUPPORTED, -14, "feature not available in this build")               \
    XX(NODATA,    -15, "not enough data")

typedef enum khsph_status {
    KHSPH_OK = 0,
    /* Not an error: a stop rule (stop_amplitude, stop_roughness,
     * stop_saturated) ended khsph_step / khsph_advance_to early, after the
     * sample that met it; the state is complete and valid.
     * khsph_stop_reason() says which rule, khsph_errmsg() what it saw. */
    KHSPH_STOPPED = 1,
#define KHSPH__ERR_ENUM(name, code, text) KHSPH_ERR_##name = (code),
    KHSPH_ERRNO_MAP(KHSPH__ERR_ENUM)
#undef KHSPH__ERR_ENUM
} khsph_status;

/** Static text for a status code ("unknown error code" for others). */
KHSPH_API const char *khsph_strerror(int code);
/** Name of a status code, e.g. "KHSPH_ERR_RANGE" or "KHSPH_STOPPED" (static
 *  storage); "KHSPH_ERR_UNKNOWN" for a value that is no code. */
KHSPH_API const char *khsph_errname(int code);

/* ---- the handle -------------------------------------------------------- */
typedef struct khsph_system khsph_system;

/** Create a system with every parameter at its default; writes *out. */
KHSPH_API int khsph_create(khsph_system **out);
/** Destroy a system; NULL is accepted and ignored. */
KHSPH_API void khsph_destroy(khsph_system *sys);
/** The handle's message about its last call that failed or stopped early
 *  ("" if none): what exactly was wrong, or which stop rule ended the run.
 *  Valid until the next call on the handle. */
KHSPH_API const char *khsph_errmsg(const khsph_system *sys);

/* ---- parameters -------------------------------------------------------- */
/*
 * Parameters are set one at a time, by enum or by their stable lower-case
 * name.  Every value is a double (choices and integers too: an integer
 * parameter rejects a non-integral value).  Out of range or non-finite values
 * are rejected with KHSPH_ERR_RANGE, never clamped.  Structural parameters
 * (flag KHSPH_PFLAG_STRUCTURAL) are locked once particles exist
 * (KHSPH_ERR_STAGE).  Units, default and bounds are queryable below;
 * docs/reference.md has the table.
 *
 * Presets.  The scheme parameter chooses a preset (khsph_scheme, below) that
 * fills in every parameter it governs (flag KHSPH_PFLAG_PRESET) unless the
 * caller sets that parameter, before or after choosing the preset: a value
 * the caller set always wins.  khsph_get returns the effective value;
 * khsph_param_source says where it came from.  A preset value may follow
 * another parameter (fit_hi = 2 zeta0 in growth_rate): it is recomputed
 * whenever that one changes, except a structural value once particles
 * exist.
 *
 * Richardson number.  ri_carrier decides how Ri, gravity and sigma relate:
 *   given   (0): gravity and sigma are set; richardson is derived (eq. 21).
 *   gravity (1): richardson is set; gravity = Ri * g1, sigma = 0.
 *   sigma   (2): richardson is set; sigma = Ri * sigma1, gravity = 0.
 *   split   (3): richardson is set; a fraction ri_gravity_fraction of Ri is
 *                carried by gravity and the rest by surface tension.
 * Setting a derived parameter returns KHSPH_ERR_DERIVED.  Reading one returns
 * its current derived value.
 *
 * Enumerations in this header are append-only: a value, once published,
 * keeps its number.  The *_COUNT_ members count the values of this header's
 * version and are not part of the stable ABI; a program that must work with
 * a newer library asks the library (khsph_param_count, or a name function
 * that returns NULL past the last value).
 */
typedef enum khsph_param {
    KHSPH_P_NX = 0,                  /* particles per side of the KHI lattice     */
    KHSPH_P_DENSITY_RATIO = 1,       /* rho2 / rho1                               */
    KHSPH_P_VELOCITY = 2,            /* U: upper at +U, lower at -U [m/s]         */
    KHSPH_P_ZETA0 = 3,               /* initial amplitude / H                     */
    KHSPH_P_RICHARDSON = 4,          /* Ri (eq. 21)                               */
    KHSPH_P_GRAVITY = 5,             /* g, acting in -y [m/s^2]                   */
    KHSPH_P_SIGMA = 6,               /* surface tension coefficient [N/m]         */
    KHSPH_P_ALPHA = 7,               /* artificial viscosity constant (eq. 10-11) */
    KHSPH_P_XSPH_EPSILON = 8,        /* XSPH correction factor (eq. 19)           */
    KHSPH_P_SOUND_SPEED_FACTOR = 9,  /* c = factor * reference speed              */
    KHSPH_P_BACKGROUND_PRESSURE = 10,/* p0 / (rho_heavy c^2), eq. 17              */
    KHSPH_P_KERNEL = 11,             /* khsph_kernel                              */
    KHSPH_P_H_OVER_DX = 12,          /* smoothing length / particle spacing       */
    KHSPH_P_CFL = 13,                /* time-step safety factor                   */
    KHSPH_P_THREADS = 14,            /* OpenMP threads used by this handle        */
    KHSPH_P_RI_CARRIER = 15,         /* khsph_ri_carrier                          */
    KHSPH_P_RI_GRAVITY_FRACTION = 16,/* share of Ri carried by gravity (split)    */
    KHSPH_P_RHO1 = 17,               /* density of the light fluid [kg/m^3]       */
    KHSPH_P_LENGTH = 18,             /* box length L (periodic in x) [m]          */
    KHSPH_P_HEIGHT = 19,             /* box height H (walls at 0 and H) [m]       */
    KHSPH_P_SOUND_SPEED = 20,        /* c [m/s]; 0 = sound_speed_factor * v_ref   */
    KHSPH_P_DT = 21,                 /* fixed time step [s]; 0 = adaptive         */
    KHSPH_P_MAX_DENSITY_DEVIATION = 22, /* failure bound on |rho/rho0 - 1|        */
    KHSPH_P_NORMAL_THRESHOLD = 23,   /* |grad C| h below which normals are unused */
    KHSPH_P_DT_MIN_RATIO = 24,       /* failure when dt < ratio * first dt        */
    KHSPH_P_PROFILE = 25,            /* 1: time each pass (khsph_get_timer)       */
    KHSPH_P_WALLS = 26,              /* khsph_walls                               */
    KHSPH_P_SEED = 27,               /* khsph_seed (KHI set-up)                   */
    KHSPH_P_HYDROSTATIC_COMPRESSION = 28, /* c >= sqrt(g H / this) when > 0       */
    KHSPH_P_BACKGROUND_PRESSURE_RULE = 29, /* khsph_pressure_rule                */
    KHSPH_P_HYDROSTATIC_REFERENCE = 30, /* khsph_hydrostatic_reference          */
    KHSPH_P_SCHEME = 31,             /* khsph_scheme: the preset                  */
    KHSPH_P_SAMPLE_EVERY = 32,       /* steps between history samples (0: none)   */
    KHSPH_P_FIT_LO = 33,             /* growth window's bottom / H (0: zeta(0))   */
    KHSPH_P_FIT_HI = 34,             /* growth window's top / H                   */
    KHSPH_P_FIT_ROUGHNESS = 35,      /* window ends at roughness > this dx (0 off)*/
    KHSPH_P_EQ22_LEVEL = 36,         /* amplitude / H of the paper's eq. 22       */
    KHSPH_P_STOP_AMPLITUDE = 37,     /* stop rule: amplitude > this H (0: off)    */
    KHSPH_P_STOP_ROUGHNESS = 38,     /* stop rule: roughness > this dx (0: off)   */
    KHSPH_P_STOP_SATURATED = 39,     /* stop rule: this fraction below the peak   */
    KHSPH_P_SHEAR_THICKNESS = 40,    /* shear layer's thickness / H (0: a sheet)  */
    KHSPH_P_KINEMATIC_VISCOSITY = 41,/* physical viscosity nu of both fluids [m^2/s] */
    KHSPH_P_LAYER_REYNOLDS = 42,     /* the layer's U delta / nu (0: nu as set)   */
    KHSPH_P_SOUND_SPEED_RULE = 43,   /* khsph_sound_speed_rule                    */
    KHSPH_P_ROUGHNESS_BAND = 44,     /* roughness weight's width / H (0: none)    */
    KHSPH_P_DYE = 45,                /* 1: particles carry a passive dye (below)  */
    KHSPH_P_DYE_THICKNESS = 46,      /* the dye's initial profile width / H       */
    KHSPH_P_DYE_DIFFUSIVITY = 47,    /* the dye's diffusivity D [m^2/s]           */
    KHSPH_P_LAYER_PECLET = 48,       /* the layer's U delta / D (0: D as set)     */
    KHSPH_P_SHIFTING = 49,           /* particle shifting's coefficient (below)   */
    KHSPH_P_BULK_PRESSURE = 50,      /* the bulk's force pressure [Pa] (0: off)   */
    KHSPH_P_BULK_BAND = 51,          /* its band's half-width about H/2, / H      */
    KHSPH_P_COUNT_ = 52              /* this header's count (not ABI; see above)  */
} khsph_param;

/* The dye (dye = 1).  Each particle carries a passive concentration C that
 * moves with it and diffuses at dye_diffusivity D by the SPH Laplacian of
 * Brookshaw (1985) and Cleary & Monaghan (1999):
 *   dC_i/dt = 2 D sum_j V_j (C_i - C_j) (dW/dr)_ij / r_ij,  V_j = 1 / psi_j,
 * whose pair terms conserve the dye's volume sum_i V_i C_i and give the
 * walls no flux (a ghost carries its particle's C).  It is taken with the
 * viscous terms' explicit step, C^{n+1} = C^n + dt dC/dt at the mid-step
 * positions, and the time step keeps dt <= cfl * 0.5 h^2 / D.  The KHI
 * set-up starts it at C = (1 - tanh((y - eta(x)) / (dye_thickness H))) / 2
 * across the set-up's interface eta (dye_thickness 0: the heavy indicator,
 * 1 in the heavy fluid and 0 in the light); khsph_set_particles takes only
 * dye_thickness 0.  The phases, and so the density, do not diffuse; the dye
 * gives the interface's measures a finite Peclet number U delta / D
 * (layer_peclet), the dissipation scale of a well-posed roll-up
 * (KHSPH_DIAG_DYE_AMPLITUDE, KHSPH_DIAG_DYE_MIXING_THICKNESS; Lecoanet et
 * al. 2016).  Without the dye no array is copied and no pass runs. */

/* Particle shifting (shifting = beta > 0).  Each step moves every particle
 * by
 *   dr_i = -D_s dt sum_j grad W_s(r_ij) / psi_i,  D_s = beta h U,
 * U the parameter velocity and W_s the Wendland C2 kernel with support
 * 1.95 dx (dx = h / h_over_dx): away from where its neighbours crowd, so
 * that the particles keep an even spacing (Lind et al. 2012; Sun et al.
 * 2017).  Over every wave vector of the square lattice the linear operator
 * of this W_s is positive definite, so the shift damps every displacement
 * mode of the lattice, the transverse zigzag that a force pressure drives at
 * h = dx included (docs/method.md, the square lattice under pressure); the
 * quintic's own gradient at h = dx would drive it.  The particle keeps its
 * velocity, phase and dye.  The shift is added to the drift of step 6, from
 * the mid-step positions in the XSPH pass; the time step keeps dt <= cfl *
 * 0.8 dx^2 / D_s.  It lowers the shear layer's rate and roughens its
 * sheared interface sooner, so no preset sets it (docs/validation.md).  0
 * (the default): no shift, and no pass or array is spent on it. */

/* The bulk's force pressure (bulk_pressure = p_b > 0; KHI set-up only).
 * The pair force's sum form, sum_j (A_i + A_j) grad W_ij with A = p/psi^2
 * (p - p_ref with a hydrostatic reference), is the difference form
 * sum_j (A_j - A_i) grad W_ij plus 2 A_i sum_j grad W_ij.  The second term is
 * 0 on an even lattice and pulls a disordered one even; at h = dx it also
 * drives the square lattice's transverse zigzag, at a rate growing as the
 * square root of the pressure it carries (docs/method.md).  With p_b > 0
 * particle i's second term is 2 (A_i - q(y_i)/psi_i^2) instead, with
 * d = |y - H/2| and b = bulk_band H: q = 0 for d <= b (the interface's band
 * keeps the sum form, bit for bit), q = s(d) (P_rest(y) - p_b) beyond, P_rest
 * the rest state's force pressure and s a smooth step (every derivative 0 at
 * its ends) from 0 at d = b to 1 at d = 2b.  Beyond 2b the term then carries
 * p_b plus the flow's departure from rest.  On an even lattice the change is
 * 0, so the rest state and the continuum equations are the sum form's to the
 * weak compressibility's order (sum_j grad W_ij is the gradient of the
 * number density); a pair's two forces then differ by 2 (q_i/psi_i^2 -
 * q_j/psi_j^2) grad W_ij, so momentum is not conserved pair by pair where q
 * varies.  khsph_set_particles refuses p_b > 0.  0 (the default): off, and
 * nothing is computed. */

/* The presets (parameter scheme).  All govern the same parameters:
 * shear_thickness, seed, zeta0, alpha, background_pressure,
 * background_pressure_rule, hydrostatic_reference, hydrostatic_compression,
 * fit_lo, fit_hi, fit_roughness, stop_roughness, h_over_dx,
 * sound_speed_factor, sound_speed_rule, kinematic_viscosity and
 * layer_reynolds (h = dx, c = 20 v_ref and no physical viscosity under each,
 * but for the two shear-layer presets with surface tension).
 *
 * KHSPH_SCHEME_PAPER: Shadloo & Yildiz's scheme and start exactly as
 *   published: the interface displaced by zeta0 = 0.03 H (seed
 *   displacement), alpha = 0.001, p0 = 0.005 rho_heavy c^2, the force on the
 *   full pressure; its growth is measured by the cosh fit from zeta(0) to
 *   0.05 H.  Use it to reproduce the paper; its rates are well below linear
 *   theory (docs/validation.md).
 * KHSPH_SCHEME_GROWTH_RATE (the default): the same equations set up to
 *   measure the linear growth rate: a flat interface started with the
 *   linear mode's velocity (seed flow, zeta0 = 0.01 H); alpha = 0, since the
 *   viscosity lowers G^2 on the sheet; the light fluid's hydrostatic head
 *   out of the pair force (hydrostatic_reference light) and p0 the least
 *   that keeps the force pressure positive (background_pressure_rule
 *   positive, background_pressure 0), since G^2 rises with the pressure the
 *   sheared interface sees; c raised where gravity would spend more than
 *   half the density bound on the rest state (hydrostatic_compression =
 *   max_density_deviation / 2); the signed sinh fit from 0.2 zeta0 to
 *   2 zeta0, ended where the grid-scale roughness passes 0.001 dx, before
 *   the sheet's own grid modes break the interface; the run stops once the
 *   roughness passes 0.5 dx (stop_roughness).  At 150 x 150 its rates are
 *   within 1.5 % of linear theory for Ri <= 0.9 and density ratios 2-10.
 *   Its interface is a vortex sheet (shear_thickness 0).
 * KHSPH_SCHEME_SHEAR_LAYER: the well-posed problem: the velocity
 *   U tanh((y - H/2)/delta) of a shear layer of thickness delta = 0.05 H
 *   (shear_thickness) across the sharp density interface, started with the
 *   layer's own linear mode (seed flow, zeta0 = 0.002 H; the
 *   Taylor-Goldstein mode of khsph_theory_omega_layer); the other settings
 *   as growth_rate; the signed sinh fit from 0.2 zeta0 to 0.02 H (3.9
 *   e-folds with this zeta0; a smaller zeta0 gives more), ended where the
 *   roughness passes 0.001 dx; no stop rule, since
 *   the layer's roll-up is well posed too.  Its rate is measured against the
 *   layer's theory, which is lower than the sheet's (gravity stabilises a
 *   layer at a lower Ri: docs/theory.md).  docs/validation.md has its
 *   accuracy and convergence.  Where surface tension carries some of Ri
 *   (ri_carrier sigma or split with Ri > 0, or given with sigma > 0) it
 *   widens the kernel, speeds up sound and adds a physical viscosity,
 *   h_over_dx 2, sound_speed_factor 40 and layer_reynolds 250 (the layer's
 *   Reynolds number: kinematic_viscosity U delta / 250; the same time step,
 *   about 3.5 times the work of a step): with h = dx such runs fail at the particle scale
 *   before t* = 2 (before t* = 1 at 150 x 150), and at 150 x 150 without
 *   the viscosity by t* = 4 at Ri 0.9; with them every such point of the
 *   stability map reaches t* = 4 at 80 x 80 (Ri up to 2) and 150 x 150 (Ri
 *   up to 0.9; Ri 2 fails there at t* 2.1-2.3, a particle-scale burst).
 *   The flow is then a viscous layer, whose rate is below the
 *   inviscid layer's theory (by up to 25 % at Ri 0.5; docs/STABILITY.md).
 *   This is the preset for a run into the roll-up; growth_rate is the one
 *   for a rate with surface tension.
 * KHSPH_SCHEME_SHEAR_LAYER_RATE: the same layer set up for its rate over
 *   more e-folds of the mode: a seed ten times smaller (zeta0 = 0.0002 H,
 *   the fit still up to 0.02 H), both fluids at the lighter one's stiffness
 *   (sound_speed_rule equal_stiffness: the heavy fluid's roughening at the
 *   particle scale, driven by its stiffness, comes later), and the window
 *   ended where the roughness passes 0.01 dx; everything else, surface
 *   tension's settings included, as shear_layer (where surface tension
 *   carries Ri its rate is then the viscous layer's, further below the
 *   inviscid theory over the longer window: growth_rate is the preset for a
 *   rate with surface tension).  At 150 x 150 the amplitude follows the
 *   layer's eigenmode within 1.63 % over 3.0-4.7 e-folds of the mode, the
 *   rate within 0.70 % of theory, for density ratios 2, 5 and 10 at
 *   Ri <= 0.2 and ratios 5 and 10 at Ri 0.4 (docs/validation.md).  The
 *   roll-up comes ln(10) / G later than under shear_layer. */
typedef enum khsph_scheme {
    KHSPH_SCHEME_PAPER = 0,
    KHSPH_SCHEME_GROWTH_RATE = 1,
    KHSPH_SCHEME_SHEAR_LAYER = 2,
    KHSPH_SCHEME_SHEAR_LAYER_RATE = 3
} khsph_scheme;

/* Where a parameter's effective value comes from (khsph_source). */
typedef enum khsph_source {
    KHSPH_SOURCE_DEFAULT = 0, /* the parameter's default (no preset governs it) */
    KHSPH_SOURCE_PRESET = 1,  /* filled in by the scheme preset                 */
    KHSPH_SOURCE_CALLER = 2,  /* set by the caller                              */
    KHSPH_SOURCE_DERIVED = 3  /* derived from others (richardson, gravity and
                               * sigma, as ri_carrier says)                     */
} khsph_source;

typedef enum khsph_kernel {
    KHSPH_KERNEL_QUINTIC = 0,   /* quintic spline (Morris 1996), support 3h */
    KHSPH_KERNEL_WENDLAND2 = 1  /* Wendland C2, support 2h                  */
} khsph_kernel;

/* Walls at y = 0 and y = H: mirrored ghost particles in every mode.
 * KHSPH_WALLS_BARRIER (the default) adds a repulsive barrier in a layer of
 * dx/4 at each wall, inside the half spacing that separates the first row of
 * the lattice from the wall: a particle at a gap d < d0 = dx/4 is pushed off
 * the wall with the acceleration c^2/d0 (d0/d - 1)^2, zero (with its slope) at
 * d0 and unbounded at the wall, a conservative force whose potential is
 * c^2 (d0/d + 2 ln(d/d0) - d/d0) (Monaghan 1994's repulsive boundary force,
 * kept inside the layer).  A particle farther than dx/4 from both walls feels
 * nothing of it; one that reaches a wall all the same stops the run
 * (KHSPH_ERR_ESCAPE).  With KHSPH_WALLS_GHOST the mirror ghosts alone hold
 * the fluid and a particle that crosses a wall stops the run; with
 * KHSPH_WALLS_REFLECT it is reflected specularly (y -> -y or 2H - y, vy ->
 * -vy: a free-slip wall, x-momentum and kinetic energy unchanged) and counted
 * (KHSPH_DIAG_WALL_REFLECTIONS). */
typedef enum khsph_walls {
    KHSPH_WALLS_GHOST = 0,   /* a particle through a wall stops the run     */
    KHSPH_WALLS_REFLECT = 1, /* it is reflected (free slip) and counted     */
    KHSPH_WALLS_BARRIER = 2  /* a repulsive layer of dx/4 keeps particles in */
} khsph_walls;

/* How khsph_setup_khi perturbs the interface (k = 2 pi / L).
 * KHSPH_SEED_DISPLACEMENT (the paper's): the phases are switched along
 *   y = H/2 + zeta0 H sin(k x) and the velocities left at +-U; the linear
 *   response is zeta0 cosh(G t*) (growth measured by the cosh fit).
 * KHSPH_SEED_EIGENMODE: the same interface plus the potential-flow velocity
 *   and pressure of the growing linear mode (walls at y = 0 and H, the
 *   system's gravity and sigma; the neutral travelling wave on the stable
 *   side), so the amplitude grows as zeta0 exp(G t*) from the start
 *   (exponential fit).
 * KHSPH_SEED_FLOW: a flat interface (no phase switched) started at the
 *   speed zeta0 G0, G0 the rate of the same shear without gravity and
 *   surface tension: the amplitude grows as zeta0 (G0/G) sinh(G t*), or
 *   oscillates as zeta0 (G0/Omega) sin(Omega t*) beyond the critical Ri
 *   (signed sinh fit).  Its interface has no staircase of switched
 *   particles. */
typedef enum khsph_seed {
    KHSPH_SEED_DISPLACEMENT = 0,
    KHSPH_SEED_EIGENMODE = 1,
    KHSPH_SEED_FLOW = 2
} khsph_seed;

/* How the background pressure p0 of the equation of state (eq. 17) is set.
 * KHSPH_PRESSURE_SCALED (the paper's): p0 = background_pressure rho_heavy c^2.
 * KHSPH_PRESSURE_POSITIVE: the least initial force pressure (the pressure
 * the pair force sees: p, or p - p_ref with a hydrostatic reference, below)
 * is lifted to rho_light v_ref^2,
 * p0 = rho_light v_ref^2 - min_i [c^2 (rho_i - rho0_i) - p_ref(y_i)]
 * + background_pressure rho_heavy c^2, over the particles' initial target
 * densities (for the KHI lattice without a reference the minimum is the top
 * row's hydrostatic head, -rho1 g (H/2 - dx/2); with the light reference it
 * is -rho1 g H/2, the whole light layer's).  v_ref is the speed that scales
 * c: |U| for the KHI lattice, the largest particle speed for
 * khsph_set_particles.  The pressure level at a sheared interface costs
 * accuracy (G^2 rises with it); this is the least that keeps the force
 * pressure positive.
 * KHSPH_PRESSURE_DYNAMIC: the same, with the least force pressure lifted to
 * rho_heavy v_ref^2, the heavy fluid's dynamic pressure: the flow's pressure
 * varies by about that much, and the light fluid's pressure must not fall
 * below zero under it (where it does, its particles clump and pass the
 * density bound; docs/STABILITY.md).  At density ratio 1 it is POSITIVE. */
typedef enum khsph_pressure_rule {
    KHSPH_PRESSURE_SCALED = 0,   /* p0 = background_pressure rho_heavy c^2      */
    KHSPH_PRESSURE_POSITIVE = 1, /* least force pressure lifted to rho_light v^2 */
    KHSPH_PRESSURE_DYNAMIC = 2   /* least force pressure lifted to rho_heavy v^2 */
} khsph_pressure_rule;

/* The sound speed of each fluid in the equation of state, p = p0 +
 * c_k^2 (rho - rho0_k).  KHSPH_SOUND_COMMON: c_k = c for both (the paper's).
 * KHSPH_SOUND_EQUAL_STIFFNESS: the denser fluid's c_k is lowered to
 * c sqrt(rho_min / rho0_k), so that both fluids have the stiffness rho0 c^2
 * of the lighter one, rho_min c^2: the same pressure for the same relative
 * compression on both sides of the interface.  The lighter fluid keeps c,
 * and so does the time step.  With hydrostatic_compression > 0 and gravity
 * (and no explicit sound_speed) c_k is kept at or above sqrt(g H /
 * hydrostatic_compression), as c is.  The denser fluid is then the more
 * compressible: its density varies by about (v_ref / c_k)^2, ratio times
 * that of the lighter one.  At density ratios of 5 and more it delays the
 * particle-scale roughening of a sheared interface (docs/validation.md). */
typedef enum khsph_sound_speed_rule {
    KHSPH_SOUND_COMMON = 0,          /* one c for both fluids                     */
    KHSPH_SOUND_EQUAL_STIFFNESS = 1  /* rho0_k c_k^2 = rho_min c^2 for each fluid  */
} khsph_sound_speed_rule;

/* Which hydrostatic pressure the pair force leaves out (the same continuum
 * equations either way).  KHSPH_REFERENCE_NONE (the paper's): the force
 * uses p and every particle feels -g.  KHSPH_REFERENCE_LIGHT: the force
 * uses p - p_ref(y), p_ref = rho_light g (H - y), the light fluid's head
 * from the top wall, and particle i feels -g (1 - rho_light / rho_i), its
 * buoyancy in the light fluid; a ghost's hydrostatic increment uses
 * rho_j - rho_light.  The pressure the pair force sees at the KHI interface
 * then no longer grows with g.  Reported pressures are p either way. */
typedef enum khsph_hydrostatic_reference {
    KHSPH_REFERENCE_NONE = 0, /* the pair force uses p                        */
    KHSPH_REFERENCE_LIGHT = 1 /* it uses p - rho_light g (H - y)              */
} khsph_hydrostatic_reference;

/* Which force carries the Richardson number (see "Richardson number" above). */
typedef enum khsph_ri_carrier {
    KHSPH_RI_GIVEN = 0,   /* gravity and sigma set; richardson derived         */
    KHSPH_RI_GRAVITY = 1, /* richardson set; carried by gravity alone          */
    KHSPH_RI_SIGMA = 2,   /* richardson set; carried by surface tension alone  */
    KHSPH_RI_SPLIT = 3    /* richardson set; ri_gravity_fraction by gravity    */
} khsph_ri_carrier;

/* Parameter flags (bit set). */
#define KHSPH_PFLAG_STRUCTURAL 1u /* locked once particles exist          */
#define KHSPH_PFLAG_INTEGER    2u /* value must be integral               */
#define KHSPH_PFLAG_CHOICE     4u /* value is one of named choices        */
#define KHSPH_PFLAG_DERIVABLE  8u /* may be derived, see ri_carrier       */
#define KHSPH_PFLAG_PRESET    16u /* governed by the scheme preset        */

KHSPH_API int khsph_set(khsph_system *sys, khsph_param p, double value);
KHSPH_API int khsph_get(const khsph_system *sys, khsph_param p, double *value);
/** Set by name; value as a double. */
KHSPH_API int khsph_set_by_name(khsph_system *sys, const char *name, double value);
KHSPH_API int khsph_get_by_name(const khsph_system *sys, const char *name, double *value);
/** Set by name from text: a number, or a choice name ("quintic", "split"). */
KHSPH_API int khsph_set_text(khsph_system *sys, const char *name, const char *text);

/** Number of parameters (KHSPH_P_COUNT_). */
KHSPH_API int khsph_param_count(void);
/** Look a parameter up by name. */
KHSPH_API int khsph_param_lookup(const char *name, khsph_param *p);
/** Static name, units ("1" for dimensionless) and one-line description; NULL if p is invalid. */
KHSPH_API const char *khsph_param_name(khsph_param p);
KHSPH_API const char *khsph_param_units(khsph_param p);
KHSPH_API const char *khsph_param_description(khsph_param p);
/** Default, inclusive bounds and flags of a parameter.  The default is the
 *  value a new system has: for a parameter the preset governs, the default
 *  preset's (growth_rate) value with every other parameter at its default. */
KHSPH_API int khsph_param_info(khsph_param p, double *def, double *min, double *max,
                               unsigned *flags);
/** Name of choice `value` of a choice parameter; NULL if none. */
KHSPH_API const char *khsph_param_choice(khsph_param p, int value);
/** Name of parameter flag bit `bit` (0 for KHSPH_PFLAG_STRUCTURAL, 1 for
 *  KHSPH_PFLAG_INTEGER, ...): "structural", "integer", "choice",
 *  "derivable", "preset"; NULL past the last. */
KHSPH_API const char *khsph_param_flag_name(int bit);
/** Where the effective value of p comes from (khsph_source). */
KHSPH_API int khsph_param_source(const khsph_system *sys, khsph_param p,
                                 khsph_source *source);
/** "default", "preset", "caller" or "derived"; NULL for another value. */
KHSPH_API const char *khsph_param_source_name(int source);

/* ---- set-up -------------------------------------------------------------- */
/**
 * Lay out the paper's KHI case from the parameters: nx*nx particles on a
 * lattice, interface at y = H/2 + zeta0*H*sin(2 pi x / L) applied by switching
 * particle phase, upper fluid at +U, lower at -U, masses chosen so that the
 * initial density is the hydrostatic one.  Fails with KHSPH_ERR_STAGE if the
 * system already has particles.
 */
KHSPH_API int khsph_setup_khi(khsph_system *sys);
/**
 * Supply particles: n positions inside the box [0,L) x (0,H), velocities and
 * phases (1 or 2), all copied in.  mass may be NULL: each particle then gets
 * mass rho0(phase)/psi_i at the given positions, so its initial density is
 * exactly its phase's reference density.  Particle ids are the input indices.
 */
KHSPH_API int khsph_set_particles(khsph_system *sys, size_t n, const double *x,
                                  const double *y, const double *vx, const double *vy,
                                  const int32_t *phase, const double *mass);

/* ---- stepping ------------------------------------------------------------ */
/*
 * On failure (non-finite value, density deviation, escaped particle,
 * collapsed time step) the system stays in the state of the last completed
 * step, the code says which failure, and khsph_errmsg() names the step, the
 * particle (by id) and the quantity.
 *
 * The amplitude history.  While stepping, the library samples the
 * diagnostics of the history (khsph_history_column) after set-up, after
 * every sample_every steps since the last sample, and when a call that was
 * given a target time ends on it (khsph_advance_to, khsph_advance), so the
 * end state of a run is always in the history.  The samples depend only on
 * the sequence of calls, never on the thread count.
 *
 * Stop rules, checked at every sample: stop_amplitude (the amplitude above
 * that fraction of H), stop_roughness (the roughness above that many dx),
 * stop_saturated (the amplitude, once it has passed the fit window's top
 * and twice its start, that fraction below its peak: the growth is over and
 * measured).  A rule that is met ends the call with KHSPH_STOPPED (not an
 * error) and stays met: later calls return KHSPH_STOPPED at once, without
 * stepping, until a stop parameter is set again.
 */
/** Advance by nsteps time steps (nsteps >= 0). */
KHSPH_API int khsph_step(khsph_system *sys, int64_t nsteps);
/** Advance until time t_end [s]; the last step is shortened to land on it. */
KHSPH_API int khsph_advance_to(khsph_system *sys, double t_end);
/** khsph_advance_to, but at most max_steps steps in this call (max_steps < 0:
 *  no limit): a caller that polls between calls (signals, progress) gets the
 *  steps and samples of one uninterrupted khsph_advance_to. */
KHSPH_API int khsph_advance(khsph_system *sys, double t_end, int64_t max_steps);
/** The time t [s] of the dimensionless time t* = t |U1 - U2| / H (eq. 23):
 *  the one conversion every caller should use, so that targets agree bit for
 *  bit.  velocity = 0: KHSPH_ERR_RANGE. */
KHSPH_API int khsph_time_of_tstar(const khsph_system *sys, double tstar, double *t);

/* Why the last stepping call stopped early (KHSPH_STOPPED). */
typedef enum khsph_stop {
    KHSPH_STOP_NONE = 0,      /* no stop rule has been met                 */
    KHSPH_STOP_AMPLITUDE = 1, /* stop_amplitude                            */
    KHSPH_STOP_ROUGHNESS = 2, /* stop_roughness                            */
    KHSPH_STOP_SATURATED = 3  /* stop_saturated                            */
} khsph_stop;

/** The stop rule that has been met (KHSPH_STOP_NONE if none). */
KHSPH_API int khsph_stop_reason(const khsph_system *sys, khsph_stop *reason);
/** "none", "amplitude", "roughness", "saturated"; NULL for another value. */
KHSPH_API const char *khsph_stop_name(int reason);

/* ---- queries ------------------------------------------------------------- */
KHSPH_API int khsph_time(const khsph_system *sys, double *t);
/** t* = t |U1 - U2| / H (eq. 23). */
KHSPH_API int khsph_tstar(const khsph_system *sys, double *tstar);
KHSPH_API int khsph_step_count(const khsph_system *sys, int64_t *steps);
/** The time step the next step would take [s] (the last one taken if failed). */
KHSPH_API int khsph_dt(const khsph_system *sys, double *dt);
KHSPH_API int khsph_particle_count(const khsph_system *sys, size_t *n);
/** Incremented by every call that moves or replaces particle data; borrowed
 *  field pointers obtained at another generation are stale. */
KHSPH_API int khsph_generation(const khsph_system *sys, uint64_t *gen);

typedef enum khsph_field {
    KHSPH_FIELD_X = 0,        /* double, m                                   */
    KHSPH_FIELD_Y = 1,        /* double, m                                   */
    KHSPH_FIELD_VX = 2,       /* double, m/s                                 */
    KHSPH_FIELD_VY = 3,       /* double, m/s                                 */
    KHSPH_FIELD_DENSITY = 4,  /* double, kg/m^3 (at the last step's midpoint) */
    KHSPH_FIELD_PRESSURE = 5, /* double, Pa (at the last step's midpoint)    */
    KHSPH_FIELD_MASS = 6,     /* double, kg/m                                */
    KHSPH_FIELD_PHASE = 7,    /* int32, 1 (light, upper) or 2 (heavy, lower) */
    KHSPH_FIELD_ID = 8,       /* int32, stable particle identifier           */
    KHSPH_FIELD_DYE = 9,      /* double, the dye's concentration (dye = 1
                               * only; without it KHSPH_ERR_NODATA)          */
    KHSPH_FIELD_COUNT_ = 10
} khsph_field;

KHSPH_API const char *khsph_field_name(khsph_field f);
KHSPH_API int khsph_field_lookup(const char *name, khsph_field *f);
/** 1 for an int32 field (phase, id), 0 for a double field, <0 if invalid. */
KHSPH_API int khsph_field_is_int(khsph_field f);
/**
 * Borrow a field (particle order is the library's cell order; use the id field
 * to map back).  The pointer is read-only and valid until the next call that
 * steps, sets up or destroys the system (see khsph_generation()).
 * Wrong type for the field: KHSPH_ERR_ARG.  No particles: KHSPH_ERR_STAGE.
 */
KHSPH_API int khsph_field_f64(const khsph_system *sys, khsph_field f, const double **data);
KHSPH_API int khsph_field_i32(const khsph_system *sys, khsph_field f, const int32_t **data);
/** Copy any field out as doubles into dst, which holds capacity values. */
KHSPH_API int khsph_copy_field(const khsph_system *sys, khsph_field f, double *dst,
                               size_t capacity);

typedef enum khsph_diag {
    KHSPH_DIAG_AMPLITUDE = 0,            /* first-Fourier-mode amplitude [m]      */
    KHSPH_DIAG_AMPLITUDE_HALFHEIGHT = 1, /* (max - min)/2 of column heights [m]   */
    KHSPH_DIAG_KINETIC_ENERGY = 2,       /* sum m v^2 / 2 [J/m]                   */
    KHSPH_DIAG_POTENTIAL_ENERGY = 3,     /* sum m g y [J/m]                       */
    KHSPH_DIAG_MOMENTUM_X = 4,           /* sum m vx [kg/s]                       */
    KHSPH_DIAG_MOMENTUM_Y = 5,           /* sum m vy [kg/s]                       */
    KHSPH_DIAG_DENSITY_DEVIATION = 6,    /* max |rho/rho0(phase) - 1|             */
    KHSPH_DIAG_MASS = 7,                 /* sum m [kg/m]                          */
    KHSPH_DIAG_PAIRS = 8,                /* neighbour pairs within the support at
                                            the last evaluation (self included)   */
    KHSPH_DIAG_MAX_NEIGHBOURS = 9,       /* most neighbours of one particle at the
                                            last evaluation: clumping raises it   */
    KHSPH_DIAG_WALL_REFLECTIONS = 10,    /* particles reflected at a wall since t = 0
                                          * (walls = reflect)                     */
    KHSPH_DIAG_ROUGHNESS = 11,           /* interface roughness at the grid scale
                                          * [m]: (2/L) sqrt(sum_m |sum_heavy V_i
                                          * e^{-i m k x_i}|^2) over the Fourier
                                          * modes m = max(2, nx/8) .. max(2, nx/4)
                                          * (wavelengths 4 .. 8 dx); 0 to
                                          * round-off for a flat or smooth
                                          * interface on the lattice.  With
                                          * roughness_band = 0 the sum runs over
                                          * every heavy particle, so the bulk
                                          * lattice's disorder counts too (under
                                          * gravity at h = dx the rows by the
                                          * bottom wall pass the interface
                                          * first: docs/method.md, the square
                                          * lattice under pressure); with b > 0
                                          * each V_i is weighted by exp(-(y_i -
                                          * y_m)^2 / (2 (b H)^2)), y_m the mean
                                          * interface height (heavy volume / L),
                                          * so it is the interface's own        */
    KHSPH_DIAG_MIXING_THICKNESS = 12,    /* mixing-layer thickness [m]: the
                                          * integral over y of 4 f (1 - f), f
                                          * the heavy volume fraction of bands
                                          * dx high (khsph_mixing_thickness_of) */
    KHSPH_DIAG_VERTICAL_KINETIC_ENERGY = 13, /* sum m vy^2 / 2 [J/m]: the energy of
                                          * the motion across the layer, which
                                          * the instability feeds from the
                                          * shear's (0 for the undisturbed
                                          * parallel flow)                      */
    KHSPH_DIAG_DYE_AMPLITUDE = 14,       /* the dye's first Fourier mode [m]:
                                          * (2/L) |sum_i V_i C_i e^{-i k x_i}|,
                                          * the amplitude with the dye C for the
                                          * heavy indicator (khsph_dye_amplitude_of;
                                          * dye = 1 only, else KHSPH_ERR_NODATA) */
    KHSPH_DIAG_DYE_MIXING_THICKNESS = 15, /* the mixing thickness with the dye's
                                          * band averages for f [m]
                                          * (khsph_dye_mixing_thickness_of; dye = 1
                                          * only, else KHSPH_ERR_NODATA)        */
    KHSPH_DIAG_COUNT_ = 16
} khsph_diag;

KHSPH_API const char *khsph_diag_name(khsph_diag d);
/**
 * Compute a diagnostic of the current state.  Amplitude: with V_i = 1/psi_i
 * the particle volume and k = 2 pi / L, the interface height eta(x) has first
 * Fourier mode  zeta = (2/L) | sum_{i heavy} V_i exp(-i k x_i) |,  which does
 * not depend on where the crest has drifted.  The half-height amplitude bins
 * the heavy volume into columns of width 2 dx and takes (max - min)/2.
 */
KHSPH_API int khsph_get_diag(const khsph_system *sys, khsph_diag d, double *value);

/**
 * The two amplitudes for any particle data (another code's too): n particles
 * at x in [0, L) with phases 1/2 and volumes (NULL: all L*H/n).  col_width is
 * the column width of the half-height measure (<= 0: 2 sqrt(L H / n)).
 * Either output may be NULL.
 */
KHSPH_API int khsph_amplitude_of(size_t n, const double *x, const int32_t *phase,
                                 const double *volume, double L, double H, double col_width,
                                 double *zeta, double *halfheight);

/**
 * The mixing-layer thickness of any particle data: the heavy volume fraction
 * f_j of horizontal bands [j band, (j+1) band) and  delta_mix = sum_j
 * 4 f_j (1 - f_j) band  (empty bands count 0).  It is 0 for a flat interface
 * that lies on a band edge, about 1.62 zeta for a sinusoidal one of amplitude
 * zeta much larger than the band, and H for fluids fully mixed: it goes on
 * measuring the roll-up after the first-mode amplitude saturates.  volumes
 * NULL: all L*H/n; band <= 0: sqrt(L H / n).
 */
KHSPH_API int khsph_mixing_thickness_of(size_t n, const double *y, const int32_t *phase,
                                        const double *volume, double L, double H, double band,
                                        double *thickness);

/** The dye's first Fourier mode, (2/L) |sum_i V_i C_i exp(-i k x_i)| with
 *  k = 2 pi / L: the interface amplitude of khsph_amplitude_of with the dye
 *  C in place of the heavy indicator (the same for C = 1 heavy, 0 light; a
 *  column's integral of C is its interface height, whatever the profile's
 *  width).  volumes NULL: all L*H/n. */
KHSPH_API int khsph_dye_amplitude_of(size_t n, const double *x, const double *dye,
                                     const double *volume, double L, double H, double *zeta);
/** The mixing thickness of khsph_mixing_thickness_of with f_j the bands'
 *  volume-weighted mean dye, sum V C / sum V, in place of the heavy fraction:
 *  for a smooth profile it counts the profile's own width too (for
 *  C = (1 - tanh(y / w)) / 2, 2 w for a flat interface). */
KHSPH_API int khsph_dye_mixing_thickness_of(size_t n, const double *y, const double *dye,
                                            const double *volume, double L, double H,
                                            double band, double *thickness);

/* ---- the amplitude history ------------------------------------------------ */
/* One row per sample (see "The amplitude history" under stepping). */
typedef enum khsph_history_column {
    KHSPH_HIST_STEP = 0,                 /* step count                          */
    KHSPH_HIST_TIME = 1,                 /* t [s]                               */
    KHSPH_HIST_TSTAR = 2,                /* t*                                  */
    KHSPH_HIST_AMPLITUDE = 3,            /* KHSPH_DIAG_AMPLITUDE [m]            */
    KHSPH_HIST_AMPLITUDE_HALFHEIGHT = 4, /* KHSPH_DIAG_AMPLITUDE_HALFHEIGHT [m] */
    KHSPH_HIST_KINETIC_ENERGY = 5,       /* KHSPH_DIAG_KINETIC_ENERGY [J/m]     */
    KHSPH_HIST_POTENTIAL_ENERGY = 6,     /* KHSPH_DIAG_POTENTIAL_ENERGY [J/m]   */
    KHSPH_HIST_MOMENTUM_X = 7,           /* KHSPH_DIAG_MOMENTUM_X [kg/s]        */
    KHSPH_HIST_DENSITY_DEVIATION = 8,    /* KHSPH_DIAG_DENSITY_DEVIATION        */
    KHSPH_HIST_ROUGHNESS = 9,            /* KHSPH_DIAG_ROUGHNESS [m]            */
    KHSPH_HIST_MAX_NEIGHBOURS = 10,      /* KHSPH_DIAG_MAX_NEIGHBOURS           */
    KHSPH_HIST_WALL_REFLECTIONS = 11,    /* KHSPH_DIAG_WALL_REFLECTIONS         */
    KHSPH_HIST_VERTICAL_KINETIC_ENERGY = 12, /* KHSPH_DIAG_VERTICAL_KINETIC_ENERGY
                                          * [J/m]                               */
    KHSPH_HIST_COUNT_ = 13               /* this header's count (not ABI)       */
} khsph_history_column;

/** Name of a history column ("step", "t", "tstar", then the diagnostics'
 *  names); NULL past the last. */
KHSPH_API const char *khsph_history_column_name(int column);
/** Number of samples in the history. */
KHSPH_API int khsph_history_count(const khsph_system *sys, size_t *n);
/** Copy samples [first, first + count) of one column of the history into dst
 *  (beyond the last sample: KHSPH_ERR_RANGE). */
KHSPH_API int khsph_history(const khsph_system *sys, int column, size_t first, size_t count,
                            double *dst);

/* ---- snapshots (HDF5) ----------------------------------------------------- */
/*
 * A snapshot is the particle fields of one instant with its time, step and
 * case parameters.  On disk: one HDF5 file per snapshot, file attributes
 * format = "khsph-snapshot", format_version = 1, n, time, tstar, step and one
 * double attribute per parameter name; one 1-D dataset per field present
 * (x, y, vx, vy, density, pressure, mass as float64; phase, id as int32).
 * x, y and phase are required.  Writes are atomic: the file is built in
 * memory, written under a temporary name in the same folder, synced, then
 * renamed over the target, so a crash never leaves a torn file in place of a
 * good one.  Every file is sealed: HDF5's 512-byte user block holds a magic
 * line, the file length and a 64-bit FNV-1a hash of the rest, and readers
 * refuse (KHSPH_ERR_FORMAT) a file whose seal is missing or does not match
 * before HDF5 parses it.  Without HDF5 in the build, reads and writes return
 * KHSPH_ERR_UNSUPPORTED.
 * Functions without a handle report their message into err (errlen bytes;
 * err may be NULL).  In memory every field is held as double.
 */
typedef struct khsph_snapshot khsph_snapshot;

/** A snapshot of n particles with no fields, time 0 and no parameters. */
KHSPH_API int khsph_snapshot_new(size_t n, khsph_snapshot **out);
/** A copy of the system's current state: all fields, time, step, parameters. */
KHSPH_API int khsph_snapshot_from_system(const khsph_system *sys, khsph_snapshot **out);
KHSPH_API void khsph_snapshot_free(khsph_snapshot *snap);
KHSPH_API int khsph_snapshot_read(const char *path, khsph_snapshot **out, char *err,
                                  size_t errlen);
KHSPH_API int khsph_snapshot_write(const khsph_snapshot *snap, const char *path, char *err,
                                   size_t errlen);
KHSPH_API int khsph_snapshot_count(const khsph_snapshot *snap, size_t *n);
KHSPH_API int khsph_snapshot_get_time(const khsph_snapshot *snap, double *t, double *tstar,
                                      int64_t *step);
KHSPH_API int khsph_snapshot_set_time(khsph_snapshot *snap, double t, double tstar,
                                      int64_t step);
/** Borrow a field (valid until the snapshot is freed or the field set again);
 *  a field the snapshot lacks: KHSPH_ERR_NODATA. */
KHSPH_API int khsph_snapshot_field(const khsph_snapshot *snap, khsph_field f,
                                   const double **data);
/** Copy n values in (phase must be 1 or 2, id integral; finite values only). */
KHSPH_API int khsph_snapshot_set_field(khsph_snapshot *snap, khsph_field f, const double *data);
/** A case parameter recorded in the snapshot; absent: KHSPH_ERR_NODATA. */
KHSPH_API int khsph_snapshot_param(const khsph_snapshot *snap, khsph_param p, double *value);
KHSPH_API int khsph_snapshot_set_param(khsph_snapshot *snap, khsph_param p, double value);
/** Amplitudes of a snapshot (khsph_amplitude_of with volumes mass/density when
 *  both fields are present; L, H from the length and height parameters,
 *  default 1; column width 2 L / nx when nx is recorded). */
KHSPH_API int khsph_snapshot_amplitude(const khsph_snapshot *snap, double *zeta,
                                       double *halfheight);
/** The interface roughness of a snapshot (KHSPH_DIAG_ROUGHNESS) with the same
 *  volumes, nx from the recorded parameter (else the lattice of n particles
 *  over L x H). */
KHSPH_API int khsph_snapshot_roughness(const khsph_snapshot *snap, double *roughness);
/** The mixing-layer thickness of a snapshot (khsph_mixing_thickness_of) with
 *  the same volumes, bands dx = L / nx high when nx is recorded. */
KHSPH_API int khsph_snapshot_mixing_thickness(const khsph_snapshot *snap, double *thickness);
/** The dye's amplitude and mixing thickness of a snapshot
 *  (khsph_dye_amplitude_of, khsph_dye_mixing_thickness_of) with the same
 *  volumes and bands; a snapshot without the dye field: KHSPH_ERR_NODATA.
 *  Either output may be NULL. */
KHSPH_API int khsph_snapshot_dye_measures(const khsph_snapshot *snap, double *zeta,
                                          double *thickness);
/**
 * Write an XDMF 3 file (atomically) that lets ParaView and VisIt open a series
 * of snapshots as a temporal collection of points: h5_paths as they should
 * appear in the XDMF (relative to its folder), times and particle counts.
 */
KHSPH_API int khsph_xdmf_write(const char *path, size_t nsnap, const char *const *h5_paths,
                               const double *times, const size_t *counts, char *err,
                               size_t errlen);
/** The same with the points' data named: the nfields fields (not x or y,
 *  the geometry) that every one of the files holds.  khsph_xdmf_write names
 *  vx, vy, density, pressure, mass, phase and id, a system's snapshot
 *  without the dye. */
KHSPH_API int khsph_xdmf_write_fields(const char *path, size_t nsnap,
                                      const char *const *h5_paths, const double *times,
                                      const size_t *counts, const khsph_field *fields,
                                      size_t nfields, char *err, size_t errlen);

/* ---- profiling ------------------------------------------------------------ */
/* Seconds spent per pass since set-up, accumulated only while the profile
 * parameter is 1 (off: one branch per pass, no clock reads). */
typedef enum khsph_timer {
    KHSPH_TIMER_CELLS = 0,     /* predictor, cell sort, reordering and
                                  (with surface tension) the interface's marks */
    KHSPH_TIMER_DENSITY = 1,   /* number density (and neighbour search) */
    KHSPH_TIMER_COLOUR = 2,    /* colour gradient and normals           */
    KHSPH_TIMER_CURVATURE = 3, /* curvature                             */
    KHSPH_TIMER_FORCES = 4,    /* equation of state, momentum and the
                                  velocity update (and, without XSPH, the
                                  position update)                      */
    KHSPH_TIMER_XSPH = 5,      /* XSPH velocity and the position update */
    KHSPH_TIMER_INTEGRATE = 6, /* kept for the API: 0, as the updates
                                  run in the force and XSPH passes      */
    KHSPH_TIMER_CHECKS = 7,    /* failure report and time step          */
    KHSPH_TIMER_COUNT_ = 8
} khsph_timer;

KHSPH_API const char *khsph_timer_name(khsph_timer t);
KHSPH_API int khsph_get_timer(const khsph_system *sys, khsph_timer t, double *seconds);

/* ---- checkpoints ----------------------------------------------------------- */
/**
 * Write the complete state of a system (HDF5, atomically like snapshots):
 * every particle array the next step reads, time, step count, all parameters
 * with their sources, the sound speed and background pressure in use, the
 * amplitude history and the stop state.  A system restarted
 * from it continues bit for bit as the uninterrupted run would (same build,
 * same thread-independent arithmetic).  The file is also a valid snapshot
 * (format "khsph-snapshot" plus checkpoint datasets), so the tools read it.
 */
KHSPH_API int khsph_checkpoint_write(const khsph_system *sys, const char *path);
/** Restore a checkpoint into a system without particles (KHSPH_ERR_STAGE
 *  otherwise): parameters with their sources, particles, time, step count,
 *  the amplitude history and the stop state.  Errors report through
 *  khsph_errmsg(sys). */
KHSPH_API int khsph_restart(khsph_system *sys, const char *path);

/* ---- linear theory and growth-rate measurement (pure functions) ---------- */
/** Ri of eq. 21 for densities rho1 (upper) < rho2, velocity jump du, wave number k. */
KHSPH_API int khsph_theory_richardson(double rho1, double rho2, double du, double g,
                                      double sigma, double k, double *ri);
/**
 * Complex frequency of the KH dispersion relation with layer depths h1 (upper)
 * and h2 (lower); a depth <= 0 or infinite means unbounded.  Writes the real
 * part (k times the phase speed) and the imaginary part (growth rate, >= 0;
 * 0 on the stable side) in 1/s; stable side: *omega_im = 0 and *omega_re is
 * the larger root.
 */
KHSPH_API int khsph_theory_omega(double rho1, double rho2, double u1, double u2,
                                 double g, double sigma, double k, double h1, double h2,
                                 double *omega_re, double *omega_im);
/**
 * The same for a shear layer of finite thickness: U(y) = (u1 + u2)/2 +
 * (u1 - u2)/2 tanh((y - y0)/thickness) across the interface y0, the density
 * jump, gravity and surface tension at y0, walls at h1 above and h2 below
 * (<= 0 or infinite: unbounded; a wall nearer than 4 thickness is
 * KHSPH_ERR_RANGE).  The Taylor-Goldstein (here Rayleigh's, the density being
 * constant in each layer) eigenvalue problem, solved by shooting and followed
 * from the vortex sheet's unstable mode (docs/theory.md).  thickness = 0 is
 * khsph_theory_omega.  Only growing modes are computed: where the mode has
 * stabilised (or the vortex sheet is stable), *omega_im = 0 and *omega_re is
 * NaN (a neutral mode of a smooth layer has a critical layer).
 */
KHSPH_API int khsph_theory_omega_layer(double rho1, double rho2, double u1, double u2,
                                       double g, double sigma, double k, double h1, double h2,
                                       double thickness, double *omega_re, double *omega_im);
/**
 * The paper's dimensionless growth rate G = Im(omega) H / |U1 - U2| for L = H,
 * lambda = L: G = 2 pi sqrt(r)/(1+r) sqrt(1 - Ri T), with T = 1 for unbounded
 * layers (eq. 20) and T = tanh(pi) with walls at H/2 (walls != 0).  0 when stable.
 */
KHSPH_API int khsph_theory_growth_rate(double density_ratio, double ri, int walls,
                                       double *G);
/** The same for this system's parameters (any L, H): G_e without (*g_inf) and
 *  with (*g_walls) the finite depths H/2.  Either pointer may be NULL. */
KHSPH_API int khsph_linear_growth(const khsph_system *sys, double *g_inf, double *g_walls);

typedef enum khsph_fit_model {
    KHSPH_FIT_EXP = 0,     /* zeta = a exp(G t*), least squares on log(zeta)   */
    KHSPH_FIT_COSH = 1,    /* zeta = a exp(G t*) + b exp(-G t*), least squares */
    KHSPH_FIT_SINH = 2,    /* zeta = a sinh(G t*), t* from 0 (seed = flow), least
                              squares; signed: G < 0 is a sin(-G t*), the stable
                              side's oscillation at Omega = -G                 */
    KHSPH_FIT_BY_SEED = 3  /* khsph_growth only: the model of the seed's linear
                              response: cosh for displacement, exp for
                              eigenmode, sinh for flow                         */
} khsph_fit_model;

/** "exp", "cosh", "sinh", "by_seed"; NULL for another value. */
KHSPH_API const char *khsph_fit_model_name(int model);

/**
 * Fit a growth rate to an amplitude history over the samples whose amplitude
 * lies in [amp_lo, amp_hi], up to the first sample above amp_hi.  Writes G in
 * the units of 1/t (pass t* for the paper's G) and the window used.  The
 * cosh and sinh fits minimise the relative residual sum ((model - amp)/amp)^2.
 * Fewer than 4 samples in the window: KHSPH_ERR_NODATA.
 */
KHSPH_API int khsph_fit_growth(const double *t, const double *amp, size_t n, double amp_lo,
                               double amp_hi, khsph_fit_model model, double *rate,
                               double *t_from, double *t_to);
/**
 * The paper's eq. 22: G_n = (zeta/zeta0 - 1)/t* at the first sample where the
 * amplitude reaches `level`, linearly interpolated between samples.  Writes
 * G_n and the t* at which the level was reached.  Never reached: NODATA.
 */
KHSPH_API int khsph_growth_eq22(const double *tstar, const double *amp, size_t n,
                                double zeta0, double level, double *gn, double *t_at);

/* ---- the measured growth rate -------------------------------------------- */
/*
 * khsph_growth measures the growth rate of the system's own amplitude history
 * by the rules below, which the parameters fit_lo, fit_hi, fit_roughness and
 * eq22_level (set by the scheme preset unless the caller sets them) adjust:
 *  - the window's bottom is fit_lo H, or the first sample's amplitude when
 *    fit_lo = 0; its top is fit_hi H;
 *  - with fit_roughness > 0, only the samples before the first one whose
 *    roughness exceeds fit_roughness dx (dx = length / nx) count: from there
 *    the sheet's grid-scale modes break the interface;
 *  - the window runs from the first counted sample at or above the bottom to
 *    before the first one above the top (khsph_fit_growth), at least 4
 *    samples;
 *  - the model is the caller's, or with KHSPH_FIT_BY_SEED the seed's;
 *  - the early rate is the same fit over the samples before 3/4 of the
 *    window's end in t* (the roughness limit's t* when it was met, else the
 *    sample that ended the window): how much the rate moves with the end.
 * Quality flags (khsph_growth_flag) with their thresholds: the largest
 * density deviation of the samples above 1 %; a jump of the amplitude
 * between consecutive samples above 5 % (counted from the window's bottom
 * up); the most neighbours of one particle above 1.5 times the first
 * sample's; the rate more than 20 % from linear theory (walls at H/2); any
 * particle reflected at a wall.
 */
typedef enum khsph_growth_item {
    KHSPH_GROWTH_RATE = 0,             /* G [1/t*]; NaN when none was fitted */
    KHSPH_GROWTH_MODEL = 1,            /* the khsph_fit_model used           */
    KHSPH_GROWTH_TSTAR_FROM = 2,       /* t* of the window's first sample    */
    KHSPH_GROWTH_TSTAR_TO = 3,         /* t* of the window's last sample     */
    KHSPH_GROWTH_AMP_FROM = 4,         /* the window's bottom [m]            */
    KHSPH_GROWTH_AMP_TO = 5,           /* the window's top [m]               */
    KHSPH_GROWTH_SAMPLES = 6,          /* samples in the window              */
    KHSPH_GROWTH_ROUGHNESS_TSTAR = 7,  /* t* of the first sample past the
                                          roughness limit; NaN if none       */
    KHSPH_GROWTH_RATE_EARLY = 8,       /* the early rate (rules above)       */
    KHSPH_GROWTH_FLAGS = 9,            /* khsph_growth_flag bits             */
    KHSPH_GROWTH_THEORY = 10,          /* linear theory, walls at H/2 [1/t*] */
    KHSPH_GROWTH_THEORY_UNBOUNDED = 11,/* linear theory, no walls [1/t*]     */
    KHSPH_GROWTH_EQ22 = 12,            /* the paper's eq. 22 G_n at
                                          eq22_level; NaN if not reached     */
    KHSPH_GROWTH_EQ22_TSTAR = 13,      /* t* at which that level was reached */
    KHSPH_GROWTH_EQ22_LEVEL = 14,      /* eq22_level H [m]                   */
    KHSPH_GROWTH_ZETA0 = 15,           /* the first sample's amplitude [m]   */
    KHSPH_GROWTH_MAX_DENSITY_DEVIATION = 16, /* largest over the samples     */
    KHSPH_GROWTH_MAX_AMPLITUDE_JUMP = 17,    /* largest relative jump        */
    KHSPH_GROWTH_MAX_NEIGHBOURS = 18,  /* most neighbours, over the samples  */
    KHSPH_GROWTH_START_NEIGHBOURS = 19,/* most neighbours at the first sample */
    KHSPH_GROWTH_WALL_REFLECTIONS = 20,/* particles reflected at a wall      */
    KHSPH_GROWTH_HISTORY_SAMPLES = 21, /* samples in the history             */
    KHSPH_GROWTH_COUNT_ = 22           /* this header's count (not ABI)      */
} khsph_growth_item;

/* Bits of KHSPH_GROWTH_FLAGS. */
typedef enum khsph_growth_flag {
    KHSPH_GROWTH_FITTED = 1,           /* a rate was fitted                  */
    KHSPH_GROWTH_TOP_REACHED = 2,      /* some sample reached the window's
                                          top: the amplitude grew through it */
    KHSPH_GROWTH_ROUGHNESS_ENDED = 4,  /* the roughness limit ended the window */
    KHSPH_GROWTH_COMPRESSIBLE = 8,     /* density deviation above 1 %        */
    KHSPH_GROWTH_NOISY = 16,           /* an amplitude jump above 5 %        */
    KHSPH_GROWTH_CLUMPED = 32,         /* neighbours above 1.5 x the start   */
    KHSPH_GROWTH_FAR_FROM_THEORY = 64, /* rate more than 20 % from theory    */
    KHSPH_GROWTH_REFLECTED = 128       /* particles were reflected at a wall */
} khsph_growth_flag;

/** Name of a growth item ("rate", "model", ...); NULL past the last. */
KHSPH_API const char *khsph_growth_item_name(int item);
/** Name of growth flag bit `bit` (0: "fitted", 1: "top_reached", ...);
 *  NULL past the last. */
KHSPH_API const char *khsph_growth_flag_name(int bit);
/**
 * The measured growth rate of the system's history: writes the first
 * `count` items (khsph_growth_item) into out.  KHSPH_OK when a rate was
 * fitted; KHSPH_ERR_NODATA when none could be (fewer than 4 samples in the
 * window: every item is still written, the rate NaN) with khsph_errmsg()
 * saying why; KHSPH_ERR_RANGE when fit_lo H is not below fit_hi H.
 */
KHSPH_API int khsph_growth(const khsph_system *sys, khsph_fit_model model, double *out,
                           size_t count);
/**
 * The same measurement for an amplitude history from elsewhere (snapshots,
 * another code): n samples of t* and amplitude [m], and the roughness [m]
 * (NULL: no roughness limit).  `settings` supplies the parameters (seed,
 * zeta0, fit_*, eq22_level, nx, length, height, densities, Ri); it needs no
 * particles, and its errors go to its message.  The quality items that need
 * particle data are NaN.
 */
KHSPH_API int khsph_growth_of(const khsph_system *settings, size_t n, const double *tstar,
                              const double *amplitude, const double *roughness,
                              khsph_fit_model model, double *out, size_t count);

#ifdef __cplusplus
}
#endif

#endif /* KHSPH_H */
