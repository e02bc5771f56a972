#!/usr/bin/env python3
"""Reproduce the paper (Shadloo & Yildiz, Figs. 2, 3a, 3b, the critical
Richardson number) and validate against linear theory, with one command.

    python3 scripts/reproduce.py --quick                        # nx = 40, minutes on 2 cores
    python3 scripts/reproduce.py --full                         # the paper's 150 x 150 and 300 x 300
    python3 scripts/reproduce.py --quick --scheme growth_rate   # the same with the other preset

--scheme is the library's preset (parameter scheme): paper (default here: the study
reproduces the paper) or growth_rate (the library's default and its recommendation for
growth rates).  Runs go through build/tools/khsph-run (KHI) and scripts/components.py
(component scenes), submitted through dask.distributed (scripts/study.py, docs/cluster.md):
a local cluster of one worker per core by default, --scheduler ADDR or --slurm for more
machines; each run with --threads OpenMP threads (default 1).  --smoke is a handful of runs
at nx 16-24; --plan prints the runs and their estimated core-hours.  A run whose result file exists with the same settings
is not run again, so an interrupted study continues where it stopped: the same case and sets
(run.json) and, for a KHI run, the same library parameters and runner keys as khsph-run
resolves them now (khsph-run --print-settings), presets and defaults included, so that a
changed preset or default makes a stored result stale.  Results go to
out/reproduce/<mode>-<scheme>/<run>/, tables and figures to --docs (default
docs/validation/<mode>-<scheme>/): fig2.png, fig3a.png, fig3b.png, resolution.png, and
fig3a.csv, fig3b.csv, critical.csv, stable.csv (the oscillation beyond the critical Ri),
resolution.csv, components.csv, and summary.json.

Measures: the growth rate is the library's measurement of each run (summary.json's
growth.rate, khsph_growth: the fit model of the seed, the preset's window; docs/theory.md,
"What each start grows as"), judged against G_e with the walls at H/2:
  paper        the cosh fit zeta = a e^{G t*} + b e^{-G t*} over zeta(0)..0.05 H;
               G_eq22 is the paper's secant (zeta/zeta0 - 1)/t* at zeta = 0.1 H, compared
               with its value for the linear response from the run's start,
               G_e (z - 1)/arccosh(z), z = 0.1 H / zeta(0) (1.245 G_e at zeta0 = 0.03 H).
  growth_rate  the signed sinh fit zeta = a sinh(G t*) over 0.2 zeta0..2 zeta0, ended where
               the grid-scale roughness passes 0.001 dx; G < 0 is the stable side's
               a sin(Omega t*), Omega = -G (stable.csv compares it with
               G0 sqrt(Ri tanh(pi) - 1)); no eq. 22 (its zeta(0) is 0).  Its runs stop once
               the roughness passes 0.5 dx (the preset's stop_roughness; the Fig. 2 runs go on).
Stability criterion for the critical Ri: a run is unstable when the first-mode amplitude
reaches 2 zeta(0) before t* = T_END (the mode's t_end: 5 quick, 4 full) and before it has
first fallen 10 % below its running peak; in linear theory that needs G_e > arccosh(2)/T_END
(0.263 at 5, 0.329 at 4), i.e. Ri below the criterion's own border Ri_crit_theory (density
ratios 2, 5, 10: 0.996, 0.991, 0.982 at T_END = 5; 0.991, 0.984, 0.970 at 4; critical.csv,
column tstar_limit).  The border is the mid-point between the largest unstable and the
smallest stable Ri of the scan; the scan's step is its resolution.  The full mode's coarse
scan (step 0.2 to Ri = 0.8, then 1.2; growth_rate adds 0.9 and 1.0) is refined by
bisection: as soon as a ratio's scan points have results, the mid-point of its bracket runs
next, three times.  A second estimate, Ri_G2, extrapolates the fitted G^2 (linear in Ri in
theory) to zero.  For growth_rate a run is unstable when its signed rate is positive (no time
limit: the criterion's border is coth(pi)), and Ri_G2 fits the signed G^2 (-Omega^2 beyond)
of every fitted run up to Ri = 1.2.
"""
import argparse
import csv
import json
import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import study  # noqa: E402

RUN, CASES = study.RUN, study.CASES
RATIOS = (2, 5, 10)


def scheme_sets(scheme):
    """The library preset of the study's runs."""
    return [f"scheme={scheme}"]


SCHEMES = ("paper", "growth_rate")

MODES = {
    # quick: every figure and table at nx = 40 (coarse Ri grids)
    # (runs to t* = 5, a sample every 2 steps)
    "quick": dict(nx=40, ri=(0.0, 0.2, 0.3, 0.4, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1, 1.2),
                  ri_carriers=(0.3, 0.6), ri_alpha=(0.0, 0.3, 0.6),
                  resolution=(40, 60, 80), components=40, fig2=40, bisect=0,
                  t_end=5.0, sample_every=2, stop_saturated=0.0),
    # full: the paper's resolution; resolution study up to the paper's 300 x 300; a coarse
    # Ri grid refined near the border by bisection (3 rounds: the 0.4 bracket between 0.8
    # and 1.2 -> 0.05, a 0.2 bracket -> 0.025, a 0.1 bracket -> 0.0125).  Cost (1 h 45 min
    # on 2 cores from nothing, docs/VALIDATION.md "Cost of the full study"): runs to t* = 4 (in the
    # earlier study to t* = 5 no scan run doubled after t* = 2.2), a sample every 5 steps
    # (6e-4 in t*), and a run whose growth has saturated below 0.11 H stops (stop_saturated:
    # its fit, doubling time and eq. 22 are already taken; see the runner's README entry)
    "full": dict(nx=150, ri=(0.0, 0.2, 0.4, 0.6, 0.8, 1.2),
                 ri_carriers=(0.2, 0.6), ri_alpha=(0.0, 0.2, 0.4, 0.6),
                 resolution=(80, 150, 300), components=150, fig2=150, bisect=3,
                 t_end=4.0, sample_every=5, stop_saturated=0.05),
    # smoke: a handful of runs at nx 16-24 in well under a minute on 2 cores, every kind of
    # run (a Fig. 3a scan with one bisection point, a resolution pair, a component scene)
    "smoke": dict(nx=24, ri=(0.0, 0.6, 1.2), ratios=(2,), ri_carriers=(), ri_alpha=(),
                  resolution=(20, 24), components=16, component_checks=("laplace",),
                  fig2=None, bisect=1, t_end=2.0, sample_every=2, stop_saturated=0.0),
}
ALPHAS = (1e-4, 1e-3, 1e-2, 1e-1)
COMPONENTS = ("rest", "wave_gravity", "wave_capillary", "laplace", "drop")
# growth_rate's full scan adds Ri = 0.9 and 1.0: its border lies near theory's 1.0037, and a
# bisection of 0.8..1.2 would pass 0.9 by (the paper preset's border lies below 0.8, where
# the grid's step is already 0.2).
GROWTH_EXTRA_RI = {"quick": (), "full": (0.9, 1.0), "smoke": ()}


def ri_grid(mode, scheme):
    """The gravity-carried Ri scan of Fig. 3a and the critical Ri (before any bisection)."""
    extra = GROWTH_EXTRA_RI[mode] if scheme == "growth_rate" else ()
    return tuple(sorted(MODES[mode]["ri"] + extra))


# ---- the run table ----
def khi(name, group, sets, case="base.ini", **meta):
    return dict(kind="khi", name=name, group=group, case=case, sets=sets, meta=meta)


def base_alpha(scheme):
    """The artificial viscosity of the study's Fig. 3a runs: the preset's (growth_rate: 0,
    paper: 0.001)."""
    return 0.0 if scheme == "growth_rate" else 1e-3


def gravity_run(ratio, ri, base, tail, alpha):
    """A Fig. 3a run with Ri carried by gravity (also a point of the critical-Ri scan)."""
    return khi(f"g_r{ratio}_ri{ri:g}", "fig3a",
               base + [f"density_ratio={ratio}", "ri_carrier=gravity", f"richardson={ri}"] + tail,
               ratio=ratio, ri=ri, carrier="gravity", alpha=alpha)


def khi_base(mode, scheme, nx_override=None):
    """The settings every KHI run of the study shares, and the preset's (applied last)."""
    m = MODES[mode]
    nx = nx_override or m["nx"]
    base = [f"nx={nx}", f"t_star_end={m['t_end']:g}", "stop_amplitude=0.11", "snapshot_every=0",
            f"sample_every={m['sample_every']}"]
    if m["stop_saturated"] > 0:
        base.append(f"stop_saturated={m['stop_saturated']:g}")
    return base, scheme_sets(scheme)


def table(mode, scheme, nx_override=None):
    m = dict(MODES[mode])
    base, tail = khi_base(mode, scheme, nx_override)
    grid = ri_grid(mode, scheme)
    a0 = base_alpha(scheme)
    runs = []
    for r in m.get("ratios", RATIOS):  # Fig. 3a, gravity: also the critical-Ri scan
        for ri in grid:
            runs.append(gravity_run(r, ri, base, tail, a0))
        for carrier in ("sigma", "split"):
            for ri in m["ri_carriers"]:
                runs.append(khi(f"{carrier}_r{r}_ri{ri:g}", "fig3a",
                                base + [f"density_ratio={r}", f"ri_carrier={carrier}",
                                        f"richardson={ri}"] + tail,
                                ratio=r, ri=ri,
                                carrier="sigma" if carrier == "sigma" else "both", alpha=a0))
    for al in ALPHAS:  # Fig. 3b
        for ri in m["ri_alpha"]:
            if al == a0 and ri in grid:
                continue  # the Fig. 3a run
            runs.append(khi(f"alpha{al:g}_r10_ri{ri:g}", "fig3b",
                            base + ["density_ratio=10", "ri_carrier=gravity",
                                    f"richardson={ri}", f"alpha={al}"] + tail,
                            ratio=10, ri=ri, carrier="gravity", alpha=al))
    for n in ([nx_override] if nx_override else m["resolution"]):  # resolution study
        # only the fitted rate is needed: stop past the fit window (0.05 H)
        sets = [s for s in base if not s.startswith(("nx=", "stop_amplitude=", "t_star_end="))] + [
            f"nx={n}", "density_ratio=2", "ri_carrier=gravity", "richardson=0.3",
            "stop_amplitude=0.06", "t_star_end=2"] + scheme_sets(scheme)
        runs.append(khi(f"res_nx{n}", "resolution", sets, ratio=2, ri=0.3, carrier="gravity",
                        alpha=a0, nx=n))
    f2 = nx_override or m["fig2"]
    for r in (2, 10) if f2 else ():  # Fig. 2: the roll-up goes on past the stop rules
        runs.append(khi(f"fig2_r{r}", "fig2", [f"nx={f2}", "snapshot_every=1", "t_star_end=4"]
                        + scheme_sets(scheme) + ["stop_roughness=0"],
                        case=f"fig2_ratio{r}.ini", ratio=r))
    for c in m.get("component_checks", COMPONENTS):
        runs.append(dict(kind="component", name=f"comp_{c}", group="components", check=c,
                         nx=nx_override or m["components"], sets=[], meta={}))
    return runs


# ---- the critical-Ri bisection ----
def bisection_runs(runs, mode, scheme, nx_override, out):
    """The bisection points already run, in the order the bisection asks for them: for each
    ratio, the next point (next_bisection) as long as its result exists with this study's
    settings.  So a folder left by another design (another grid, other settings) is not
    taken for one."""
    base, tail = khi_base(mode, scheme, nx_override)
    runs = list(runs)
    found = []
    for r in MODES[mode].get("ratios", RATIOS):
        while True:
            ri = next_bisection(r, runs, out, mode, scheme)
            new = None if ri is None else gravity_run(r, ri, base, tail, base_alpha(scheme))
            if new is None or not is_cached(new, out):
                break
            runs.append(new)
            found.append(new)
    return found


def next_bisection(ratio, runs, out, mode, scheme):
    """The next Ri of the border's bisection for this density ratio, or None: the mid-point
    between the largest unstable and the smallest stable Ri above it among the gravity runs,
    once every grid point of the ratio has a result and while fewer than MODES[mode]["bisect"]
    bisection points exist."""
    grid = set(ri_grid(mode, scheme))
    pts = [r for r in runs if r["group"] == "fig3a" and r["meta"]["ratio"] == ratio
           and r["meta"]["carrier"] == "gravity"]
    have = [r for r in pts if is_cached(r, out)]
    if len(have) < len(pts) or sum(r["meta"]["ri"] not in grid for r in pts) >= MODES[mode]["bisect"]:
        return None
    c = critical([dict(khi_row(r, out), group="fig3a") for r in have], ratio, MODES[mode]["t_end"])
    lo, hi = c["largest_unstable"], c["smallest_stable"]
    if not (lo == lo and hi == hi):  # no bracket (nan)
        return None
    mid = round(0.5 * (lo + hi), 4)
    return None if any(abs(r["meta"]["ri"] - mid) < 1e-9 for r in pts) else mid


# ---- running: the study engine (scripts/study.py, dask.distributed) ----
result_path, run_key, is_cached = study.result_path, study.run_key, study.is_cached
probe, same_settings, PROBE_IGNORED = study.probe, study.same_settings, study.PROBE_IGNORED
execute = study.execute


# ---- analysis ----
def g_theory(ratio, ri):
    import khsph
    return khsph.growth_rate(ratio, ri, walls=True)


def khi_row(run, out):
    """One table row from a run's summary.json: the library's measurement (growth.rate,
    khsph_growth with the seed's model) and the study's own reading of it."""
    s = json.load(open(result_path(run, out)[1]))
    rate = s["growth"]["rate"]
    model = rate["model"]  # cosh: the displacement start; exp: the eigenmode; sinh: flow
    fitted = "fitted" in rate["flags"]
    ge = s["theory"]["G_e_walls"]
    height = s["parameters"]["height"]
    amp = read_amplitude(os.path.join(out, run["name"], "amplitude.csv"))
    # the start: the measured amplitude, or for the flow seed (flat, 0) its scale zeta0
    z0 = (s["parameters"]["zeta0"] * height if model == "sinh"
          else amp[0][1] if amp else float("nan"))
    doubled = first_doubling(amp, z0)
    # a fit is a growth rate only if the amplitude grew through the window (not on the
    # stable side); the signed sinh fit is one on both sides (G < 0: the stable side's
    # oscillation at Omega = -G) wherever its window has samples
    reached = fitted if model == "sinh" else "top_reached" in rate["flags"]
    g_fit = rate["rate"] if fitted and reached else None
    g_exp = s["growth"]["fits"]["exp"]["rate"] if reached else None
    # stopped by a failure (density bound, a particle through a wall) before the window: no
    # measurement, neither a rate nor "no growth"
    failed = s["status"] != "ok" and not reached
    # eq. 22's value for the linear response from this start: zeta0 cosh(G t*) for the
    # displacement start (1.245 G at zeta0 = 0.03 H), zeta0 exp(G t*) for the mode (no value
    # for the flow seed: eq. 22 divides by zeta(0) = 0)
    z = (rate["eq22_level"] / rate["zeta0"] if model != "sinh" else float("nan"))
    eq22_factor = ((z - 1) / (math.log(z) if model == "exp" else math.acosh(z)) if z > 1
                   else float("nan"))
    nan = float("nan")
    row = dict(run=run["name"], **run["meta"], status=s["status"],
               # no growth through the window counts as G = 0 (error -100 % where theory grows)
               G_fit=g_fit if g_fit is not None else (0.0 if not (reached or failed) else nan),
               fit_model=model,
               G_exp=g_exp if g_exp is not None else nan,
               G_eq22=rate["eq22"] if rate["eq22"] is not None else nan, G_e=ge,
               eq22_expected=eq22_factor * ge, eq22_factor=eq22_factor,
               error_fit=((g_fit or 0.0) / ge - 1)
               if (g_fit is not None or not (reached or failed)) and ge > 0 else nan,
               omega_fit=-g_fit if g_fit is not None and model == "sinh" and g_fit < 0 else nan,
               # the early rate (the same fit over 3/4 of the window): how much the rate
               # moves with the window's end
               G_fit_short=(rate["rate_early"] if model == "sinh" and g_fit is not None
                            and rate["rate_early"] is not None else nan),
               tstar_doubled=doubled if doubled is not None else nan,
               # the flow seed: unstable when its signed rate is positive
               unstable=int(g_fit > 0 if model == "sinh" and g_fit is not None
                            else doubled is not None),
               reached_fit_window=int(reached),
               tstar_rough=(rate["roughness_tstar"] if rate["roughness_tstar"] is not None
                            else nan),
               failed_before_window=int(failed),
               tstar_end=s["tstar"], max_density_deviation=rate["max_density_deviation"],
               wall_reflections=rate["wall_reflections"],
               wall_seconds=s["wall_seconds"], particles=s["particles"],
               message=s["message"].split(";")[0] if s["status"] != "ok" else "",
               amplitude=amp)  # (t*, zeta) samples, for the stable-side table; not a CSV column
    return row


def first_doubling(amp, z0):
    """t* at which the amplitude first reaches 2 z0 during its first rise: before it has fallen
    10 % below its running peak (None if it never does).  A later doubling, after the growth has
    stopped and the amplitude fallen back, is not the linear mode's (with the flow seed the
    stable side rises to z0 |sin| and falls; the broken-down sheet can then swell again)."""
    peak = 0.0
    for t, a in amp:
        if a >= 2 * z0:
            return t
        peak = max(peak, a)
        if a < 0.9 * peak:
            return None
    return None


def read_amplitude(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            rows.append((float(r["tstar"]), float(r["amplitude"])))
    return rows


write_csv = study.write_csv


def critical(rows, ratio, t_end):
    pts = sorted((r for r in rows if r["ratio"] == ratio and r["carrier"] == "gravity"
                  and r["group"] == "fig3a" and not r["failed_before_window"]),
                 key=lambda r: r["ri"])
    unstable = [r["ri"] for r in pts if r["unstable"]]
    stable = [r["ri"] for r in pts if not r["unstable"]]
    lo = max(unstable) if unstable else float("nan")
    hi = min((s for s in stable if s > lo), default=float("nan"))
    model = pts[0]["fit_model"] if pts else "cosh"
    if model == "sinh":
        # the signed rate: G^2 = G0^2 (1 - Ri tanh(pi)) on both sides, -Omega^2 beyond
        g2 = [(r["ri"], math.copysign(r["G_fit"] ** 2, r["G_fit"])) for r in pts
              if r["G_fit"] == r["G_fit"] and r["reached_fit_window"] and r["ri"] <= 1.2]
    else:
        g2 = [(r["ri"], r["G_fit"] ** 2) for r in pts
              if r["unstable"] and r["G_fit"] == r["G_fit"] and r["ri"] <= 0.8]
    ri_g2 = float("nan")
    if len(g2) >= 2:
        n = len(g2)
        mx = sum(p[0] for p in g2) / n
        my = sum(p[1] for p in g2) / n
        sxx = sum((p[0] - mx) ** 2 for p in g2)
        if sxx > 0:
            b = sum((p[0] - mx) * (p[1] - my) for p in g2) / sxx
            a = my - b * mx
            ri_g2 = -a / b if b < 0 else float("nan")
    # doubling in linear theory: cosh(G t) = 2 for the displacement start, e^{G t} = 2 for the
    # mode; the flow seed's sign criterion has no time limit (coth(pi))
    g_need = {"cosh": math.acosh(2.0), "sinh": 0.0, "exp": math.log(2.0)}[model] / t_end
    g0 = g_theory(ratio, 0.0)
    ri_theory = (1 - (g_need / g0) ** 2) / math.tanh(math.pi)
    return dict(density_ratio=ratio, tstar_limit=t_end, largest_unstable=lo, smallest_stable=hi,
                Ri_crit=0.5 * (lo + hi), scan_step=hi - lo, Ri_G2=ri_g2,
                Ri_crit_theory_criterion=ri_theory, Ri_crit_theory=1 / math.tanh(math.pi))


def stable_side(row):
    """Beyond the critical Ri the displacement start oscillates as |zeta0 cos(Omega t*)|, with
    Omega = G0 sqrt(Ri tanh(pi) - 1) (walls at H/2; docs/theory.md, "Stable side"): the first
    minimum of the amplitude falls at T/4 = pi / (2 Omega).  The first minimum: from the first
    sample below zeta(0)/2, the smallest sample before the amplitude has risen 0.1 zeta(0)
    above it (a fixed count of samples would be a resolution-dependent span of t*)."""
    name, ratio, ri, amp = row["run"], row["ratio"], row["ri"], row["amplitude"]
    g0 = g_theory(ratio, 0.0)
    om = g0 * math.sqrt(ri * math.tanh(math.pi) - 1.0)
    tq = math.pi / (2.0 * om)
    first = next((k for k, (_, a) in enumerate(amp) if a < 0.5 * amp[0][1]), None)
    if first is None:
        return dict(run=name, ratio=ratio, ri=ri, theory_quarter_period=tq,
                    first_minimum=float("nan"), ratio_to_theory=float("nan"),
                    note="amplitude never fell below half its start")
    lo = first
    for k in range(first, len(amp)):
        if amp[k][1] < amp[lo][1]:
            lo = k
        elif amp[k][1] >= amp[lo][1] + 0.1 * amp[0][1]:
            break
    t, a = amp[lo]
    return dict(run=name, ratio=ratio, ri=ri, theory_quarter_period=tq, first_minimum=t,
                ratio_to_theory=t / tq, note=f"amplitude {a:.4g} H at the minimum")


def stable_side_flow(row):
    """Beyond the critical Ri the flow seed's response is
    zeta0 (G0/Omega) sin(Omega t*) sin(kx - w t),
    Omega = G0 sqrt(Ri tanh(pi) - 1): the signed sinh fit's negative rate is -Omega."""
    ratio, ri = row["ratio"], row["ri"]
    om = g_theory(ratio, 0.0) * math.sqrt(ri * math.tanh(math.pi) - 1.0)
    fit = row["omega_fit"]
    return dict(run=row["run"], ratio=ratio, ri=ri, omega_theory=om, omega_fit=fit,
                ratio_to_theory=fit / om if fit == fit else float("nan"),
                note="signed sinh fit" if fit == fit else
                f"no oscillation fitted (signed rate {row['G_fit']:.4g})")


def plots(rows, fig2runs, out, docs, label):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    import khsph
    colours = {2: "C0", 5: "C1", 10: "C2"}
    ri_t = np.linspace(0, 1.0037, 200)
    have = {r["group"] for r in rows}
    # Fig. 3a
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.3))
    factors = [x["eq22_factor"] for x in rows if x["group"] == "fig3a"
               and x["eq22_factor"] == x["eq22_factor"]]
    fac = float(np.median(factors)) if factors else 1.245
    for r in RATIOS:
        gt = [g_theory(r, x) for x in ri_t]
        axes[0].plot(ri_t, gt, "-", color=colours[r], lw=1)
        axes[1].plot(ri_t, fac * np.array(gt), "-", color=colours[r], lw=1)
        for carrier, mk in (("gravity", "o"), ("sigma", "s"), ("both", "^")):
            pts = sorted((x for x in rows if x["group"] == "fig3a" and x["ratio"] == r
                          and x["carrier"] == carrier), key=lambda x: x["ri"])
            if not pts:
                continue
            axes[0].plot([p["ri"] for p in pts], [p["G_fit"] for p in pts], mk,
                         color=colours[r], mfc="none" if carrier != "gravity" else colours[r],
                         label=f"ratio {r}, {carrier}")
            axes[1].plot([p["ri"] for p in pts], [p["G_eq22"] for p in pts], mk,
                         color=colours[r], mfc="none" if carrier != "gravity" else colours[r])
    axes[0].set_title(f"fitted rate vs linear theory (0: no growth) [{label}]", fontsize=10)
    axes[1].set_title(f"paper's eq. 22 at 0.1 H vs its linear value {fac:.3f} G_e", fontsize=10)
    for a in axes:
        a.set_xlabel("Ri")
        a.set_ylabel("G")
        a.set_ylim(bottom=0)
    axes[0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    if "fig3a" in have:
        fig.savefig(os.path.join(docs, "fig3a.png"), dpi=90)
    plt.close(fig)
    # Fig. 3b
    fig, ax = plt.subplots(figsize=(5.5, 4.3))
    ax.plot(ri_t, [g_theory(10, x) for x in ri_t], "k-", lw=1, label="linear theory")
    # the study's own Fig. 3a alpha too (growth_rate's 0 is not one of ALPHAS)
    alphas = sorted(set(ALPHAS) | {x["alpha"] for x in rows if x["group"] == "fig3a"})
    for k, al in enumerate(alphas):
        pts = sorted((x for x in rows if x["ratio"] == 10 and x["carrier"] == "gravity"
                      and x["alpha"] == al and x["group"] in ("fig3a", "fig3b")
                      and x["ri"] <= 0.8), key=lambda x: x["ri"])
        ax.plot([p["ri"] for p in pts], [p["G_fit"] for p in pts], "o-", color=f"C{k}",
                label=f"alpha = {al:g}")
    ax.set_xlabel("Ri")
    ax.set_ylabel("G (cosh fit)")
    ax.set_title(f"density ratio 10: artificial viscosity [{label}]")
    ax.legend(fontsize=8)
    fig.tight_layout()
    if have & {"fig3a", "fig3b"}:
        fig.savefig(os.path.join(docs, "fig3b.png"), dpi=90)
    plt.close(fig)
    # resolution
    res = sorted((x for x in rows if x["group"] == "resolution"), key=lambda x: x["nx"])
    if res:
        fig, ax = plt.subplots(figsize=(5, 4))
        ax.loglog([1 / p["nx"] for p in res], [abs(p["error_fit"]) for p in res], "o-")
        ax.set_xlabel("dx / L")
        ax.set_ylabel("|G_fit / G_e - 1|")
        ax.set_title(f"ratio 2, Ri = 0.3 (gravity) [{label}]")
        fig.tight_layout()
        fig.savefig(os.path.join(docs, "resolution.png"), dpi=90)
        plt.close(fig)
    # Fig. 2
    if fig2runs:
        fig, axes = plt.subplots(2 * len(fig2runs), 4, figsize=(10, 5.2 * len(fig2runs)))
        for row_i, run in enumerate(fig2runs):
            d = os.path.join(out, run["name"], "snapshots")
            files = sorted(os.listdir(d)) if os.path.isdir(d) else []
            snaps = [khsph.Snapshot.read(os.path.join(d, f)) for f in files]
            for col, ts in enumerate((1, 2, 3, 4)):
                a, b = axes[2 * row_i, col], axes[2 * row_i + 1, col]
                sn = next((s for s in snaps if abs(s.t_star - ts) < 0.05), None)
                for ax in (a, b):
                    ax.set_xlim(0, 1)
                    ax.set_ylim(0, 1)
                    ax.set_aspect("equal")
                    ax.set_xticks([])
                    ax.set_yticks([])
                if sn is None:
                    a.set_title(f"ratio {run['meta']['ratio']}, t* = {ts}: not reached")
                    continue
                x, y, vx, vy, ph = (sn.field(n) for n in ("x", "y", "vx", "vy", "phase"))
                heavy = ph == 2
                size = max(0.3, 1.5e4 / x.size)
                a.scatter(x[~heavy], y[~heavy], s=size, c="#4a90d9", linewidths=0)
                a.scatter(x[heavy], y[heavy], s=size, c="#d9534f", linewidths=0)
                a.set_title(f"ratio {run['meta']['ratio']}, t* = {ts}", fontsize=9)
                k = slice(None, None, max(1, x.size // 800))
                b.quiver(x[k], y[k], vx[k], vy[k], np.where(heavy[k], 1.0, 0.0),
                         cmap="coolwarm", scale=10, width=0.003)
        fig.tight_layout()
        fig.savefig(os.path.join(docs, "fig2.png"), dpi=60)
        plt.close(fig)


def analyse(runs, out, docs, label, t_end):
    rows = [dict(khi_row(r, out), group=r["group"]) for r in runs
            if r["kind"] == "khi" and r["group"] != "fig2"
            and os.path.exists(result_path(r, out)[1])]
    os.makedirs(docs, exist_ok=True)
    keys = ["run", "ratio", "ri", "carrier", "alpha", "status", "fit_model", "G_fit", "G_e",
            "error_fit", "G_exp", "G_eq22", "eq22_expected", "eq22_factor", "unstable", "reached_fit_window", "failed_before_window", "tstar_doubled", "tstar_end",
            "max_density_deviation", "wall_reflections", "wall_seconds", "particles", "message"]
    if any(r["fit_model"] == "sinh" for r in rows):  # the signed fit and its end
        keys[keys.index("error_fit") + 1:keys.index("error_fit") + 1] = ["omega_fit", "tstar_rough",
                                                                          "G_fit_short"]
    f3a = [r for r in rows if r["group"] == "fig3a"]
    f3b = [r for r in rows if r["group"] in ("fig3a", "fig3b") and r["ratio"] == 10
           and r["carrier"] == "gravity"]
    res = [r for r in rows if r["group"] == "resolution"]
    if f3a:
        write_csv(os.path.join(docs, "fig3a.csv"), f3a, keys)
    if f3b:
        write_csv(os.path.join(docs, "fig3b.csv"), f3b, keys)
    if res:
        res.sort(key=lambda r: r["nx"])
        for a, b in zip(res, res[1:]):
            ea, eb = abs(a["error_fit"]), abs(b["error_fit"])
            b["observed_order"] = (math.log(ea / eb) / math.log(b["nx"] / a["nx"])
                                   if ea > 0 and eb > 0 else float("nan"))
        write_csv(os.path.join(docs, "resolution.csv"), res, ["nx"] + keys + ["observed_order"])
    crit = [critical(rows, r, t_end) for r in RATIOS if any(x["ratio"] == r for x in f3a)]
    # the standing-wave measure needs the displacement start (cosh fit; the eigenmode seed is
    # the neutral travelling wave there, whose amplitude stays constant)
    # (the flow seed's stable side is its signed fit: a sin(Omega t*), stable_side_flow)
    stab = [stable_side(x) if x["fit_model"] == "cosh" else stable_side_flow(x) for x in f3a
            if x["carrier"] == "gravity" and x["fit_model"] in ("cosh", "sinh")
            and x["ri"] * math.tanh(math.pi) > 1.0]
    if stab:
        write_csv(os.path.join(docs, "stable.csv"), stab)
    if crit:
        write_csv(os.path.join(docs, "critical.csv"), crit)
    comp = []
    for r in runs:
        if r["kind"] == "component" and os.path.exists(result_path(r, out)[1]):
            c = json.load(open(result_path(r, out)[1]))
            comp.append({k: c.get(k) for k in ("name", "nx", "measured", "theory", "ratio",
                                                "error", "unit", "wall_seconds", "note")})
    if comp:
        write_csv(os.path.join(docs, "components.csv"), comp)
    # the headline numbers
    summ = dict(label=label)
    for r in RATIOS:
        pts = [x for x in f3a if x["ratio"] == r and x["carrier"] == "gravity"]
        le06 = [abs(x["error_fit"]) for x in pts if x["ri"] <= 0.6 and x["G_fit"] == x["G_fit"]]
        summ[f"ratio{r}_max_error_ri_le_0.6"] = max(le06) if le06 else None
        at08 = [abs(x["error_fit"]) for x in pts if abs(x["ri"] - 0.8) < 1e-9]
        summ[f"ratio{r}_error_ri_0.8"] = at08[0] if at08 else None
        for ri in MODES["quick"]["ri_carriers"] + MODES["full"]["ri_carriers"]:
            gs = {x["carrier"]: x["G_fit"] for x in f3a if x["ratio"] == r
                  and abs(x["ri"] - ri) < 1e-9}
            if "gravity" in gs and "sigma" in gs:
                q = gs["sigma"] / gs["gravity"] if gs["gravity"] > 0 else float("nan")
                summ[f"ratio{r}_ri{ri:g}_sigma_over_gravity"] = q if q == q else None
    summ["critical"] = crit
    summ["stable_side_first_minimum_over_theory"] = {
        f"ratio{x['ratio']}_ri{x['ri']:g}": x["ratio_to_theory"] for x in stab}
    summ["components"] = {c["name"]: c["ratio"] for c in comp}
    with open(os.path.join(docs, "summary.json"), "w") as f:
        json.dump(summ, f, indent=1)
    try:
        plots(rows, [r for r in runs if r["group"] == "fig2"
                     and os.path.isdir(os.path.join(out, r["name"], "snapshots"))],
              out, docs, label)
    except ImportError as e:
        print(f"reproduce: no figures ({e}); tables written", file=sys.stderr)
    return summ


# ---- the cost of a study ----
def measured_rate():
    """Particle-steps per second of one core, as docs/performance.csv measured it (150 x 150,
    1 thread, all physics), or None."""
    path = os.path.join(ROOT, "docs", "performance.csv")
    try:
        rows = list(csv.DictReader(open(path)))
    except OSError:
        return None
    for r in rows:
        if float(r["nx"]) == 150 and float(r["threads"]) == 1 and r["physics"] == "all":
            return float(r["particle_steps_per_s"])
    return None


def run_cost(run):
    """(particles, steps to t_star_end) of a KHI run from its resolved settings: particles
    nx (H/dx), steps t_end / dt with dt = cfl min(h / (c + U), capillary limit), c as the
    library sets it; about nx^3 particle-steps for a fixed t*.  Stop rules end most runs
    sooner, so it is an upper bound."""
    p, runner = probe(study.case_path(run), run["sets"])
    L, H, nx, U = p["length"], p["height"], p["nx"], p["velocity"]
    dx = L / nx
    h = p["h_over_dx"] * dx
    c = p["sound_speed"] or p["sound_speed_factor"] * U
    if p["hydrostatic_compression"] > 0 and p["gravity"] > 0 and not p["sound_speed"]:
        c = max(c, math.sqrt(p["gravity"] * H / p["hydrostatic_compression"]))
    lim = h / (c + U)
    if p["sigma"] > 0:
        rho = p["rho1"] * min(1.0, p["density_ratio"])
        lim = min(lim, math.sqrt(rho * h ** 3 / (2 * math.pi * p["sigma"])))
    dt = p["dt"] or p["cfl"] * lim
    t_end = runner["t_star_end"] * H / (2 * U)
    particles = int(nx) * int(round(H / dx))
    return particles, int(math.ceil(t_end / dt))


def plan(runs, rate, out=sys.stdout):
    """Print each run with its estimated cost and the study's total in core-hours."""
    print(f"{'run':<22} {'nx':>5} {'particles':>10} {'steps':>9} {'core-hours':>11}", file=out)
    total, longest = 0.0, ("", 0.0)
    for r in runs:
        if r["kind"] != "khi":
            print(f"{r['name']:<22} {r['nx']:>5} {'(component scene: not estimated)':>33}",
                  file=out)
            continue
        n, steps = run_cost(r)
        ch = n * steps / rate / 3600
        total += ch
        longest = max(longest, (r["name"], ch), key=lambda x: x[1])
        nx = n and int(round(math.sqrt(n)))
        print(f"{r['name']:<22} {nx:>5} {n:>10} {steps:>9} {ch:>11.3f}", file=out)
    print(f"total: {len(runs)} runs, {total:.2f} core-hours at {rate / 1e6:.2f} M "
          f"particle-steps/s per core, run to t_star_end (an upper bound: stop rules end most "
          f"runs sooner); the longest run, {longest[0]}, {longest[1]:.2f} core-hours", file=out)
    return total


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true", help="nx = 40, coarse grids (default)")
    g.add_argument("--full", action="store_true", help="nx = 150 and the resolution study")
    g.add_argument("--smoke", action="store_true",
                   help="a handful of runs at nx 16-24 (under a minute on 2 cores)")
    ap.add_argument("--scheme", default="paper", choices=SCHEMES)
    ap.add_argument("--nx", type=int, help="override every resolution (e.g. a 'medium' study)")
    ap.add_argument("--resolution", help="comma-separated nx of the resolution study "
                                         "(default: the mode's, e.g. 80,150,300)")
    ap.add_argument("--only", help="comma-separated groups: fig2,fig3a,fig3b,resolution,"
                                   "components: run only these; the analysis uses every "
                                   "result present")
    ap.add_argument("--runs", help="comma-separated run names (see --list): run only these; "
                                   "the analysis uses every result present")
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads per run (default 1)")
    ap.add_argument("--out", help="run folder (default out/reproduce/MODE-SCHEME[-nxN])")
    ap.add_argument("--docs", help="tables and figures (default docs/validation/MODE-SCHEME"
                                   "[-nxN])")
    ap.add_argument("--list", action="store_true", help="print the run table and stop")
    ap.add_argument("--plan", action="store_true",
                    help="print the runs and their estimated core-hours and stop")
    ap.add_argument("--rate", type=float, help="particle-steps/s of one core for --plan "
                                               "(default: docs/performance.csv's 150 x 150)")
    ap.add_argument("--no-run", action="store_true", help="analyse existing results only")
    study.add_cluster_args(ap)
    a = ap.parse_args()
    study.ensure_environment()
    mode = "full" if a.full else "smoke" if a.smoke else "quick"
    if a.resolution:
        MODES[mode]["resolution"] = tuple(int(n) for n in a.resolution.split(","))
    tag = f"{mode}-{a.scheme}" + (f"-nx{a.nx}" if a.nx else "")
    out = a.out or os.path.join(ROOT, "out", "reproduce", tag)
    docs = a.docs or os.path.join(ROOT, "docs", "validation", tag)
    runs = table(mode, a.scheme, a.nx)
    runs += bisection_runs(runs, mode, a.scheme, a.nx, out)

    def pick(rs, arg, key, what):
        """The runs whose `key` is listed in the comma-separated `arg` (all when None)."""
        if not arg:
            return rs
        want = set(arg.split(","))
        bad = want - {r[key] for r in rs}
        if bad:
            ap.error(f"unknown {what} {', '.join(sorted(bad))} (see --list)")
        return [r for r in rs if r[key] in want]

    # --only and --runs choose what runs; the analysis always reads every result present,
    # so a partial run never replaces the tables and summary with a subset of them
    chosen = pick(runs, a.only, "group", "group(s)")
    todo = list(pick(chosen, a.runs, "name", "run(s)"))  # a copy: bisection points join both
    if a.list:
        for r in chosen:
            print(r["group"], r["name"], " ".join(r["sets"]))
        return 0
    if a.plan:
        rate = a.rate or measured_rate()
        if not rate:
            ap.error("--plan needs --rate (no docs/performance.csv)")
        plan(todo, rate)
        return 0
    t0 = time.time()
    failed = 0
    if not a.no_run:
        # bisect the border when the whole scan runs (not for --runs or --only without fig3a)
        bisect = MODES[mode]["bisect"] > 0 and not a.runs and (
            not a.only or "fig3a" in a.only.split(","))
        base, tail = khi_base(mode, a.scheme, a.nx)
        inflight = {}  # density ratio -> its bisection run, submitted and not finished

        def more(done):
            """The next bisection point of each ratio without one in flight."""
            for q in [q for q, v in inflight.items() if v is done]:
                del inflight[q]
            new = []
            for q in MODES[mode].get("ratios", RATIOS) if bisect else ():
                ri = None if q in inflight else next_bisection(q, runs, out, mode, a.scheme)
                if ri is not None:
                    run = gravity_run(q, ri, base, tail, base_alpha(a.scheme))
                    runs.append(run)
                    todo.append(run)
                    inflight[q] = run
                    new.append(run)
                    print(f"bisection: ratio {q}, Ri = {ri:g}", flush=True)
            return new

        def priority(r):
            """The longest first (the resolution study), then the scan's points near the
            border (the bisection starts from them), so the workers stay busy."""
            m = r.get("meta", {})
            near = r["group"] == "fig3a" and m.get("carrier") == "gravity" and m["ri"] >= 0.6
            return (m.get("nx") or 0) * 10 + near + 100000 * (r in inflight.values())

        with study.open_client(a, a.threads) as client:
            failed = study.run_study(client, todo, out, a.threads, more=more, priority=priority,
                                     log=lambda m: print(m, flush=True))
    summ = analyse(runs, out, docs, tag, MODES[mode]["t_end"])
    print(json.dumps(summ, indent=1))
    print(f"reproduce: {len(todo)} of {len(runs)} runs asked for, {time.time() - t0:.0f} s; "
          f"tables and figures in {docs}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
