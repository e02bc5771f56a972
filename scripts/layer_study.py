#!/usr/bin/env python3
"""The shear-layer KHI against its own linear theory: growth over several e-folds, its
convergence with resolution, how much the rate moves with the fit window, and the
nonlinear stage's self-convergence.

    python3 scripts/layer_study.py [--nx 80,150] [--ratios 2,5,10] [--ri 0,0.2,0.4]
        [--fine 300 [--fine-ri 0,0.2]] [--sheet] [--thickness 0.05] [--preset P] [--reynolds RE]
        [--smoothing-length S] [--set KEY=VALUE ...]
        [--out out/layer_study] [--docs docs/validation/shear-layer] [cluster options]

Each run is the library's preset shear_layer, or with --preset shear_layer_rate that layer
set up for its rate over more e-folds (docs/reference.md, "Presets"): the velocity
U tanh((y - H/2)/delta) across the sharp density interface, delta = thickness H, started with
the layer's own linear mode (seed flow), run without stop rules to t* = 4 (to t* = 8 for
Ri >= 0.5, where the layer grows slowly), a sample every 5 steps and a snapshot at every
whole t*.  --fine adds a finest resolution for density ratio 2 only (at --fine-ri), for the
observed order; --sheet adds the vortex-sheet presets paper and growth_rate at ratio 2,
Ri 0.2, at each --nx, run the same way.  --reynolds gives both fluids the physical viscosity
of the layer's Reynolds number RE (layer_reynolds: nu = U delta / RE, U the velocity, delta
the layer's thickness): a
dissipation scale that does not shrink with the grid, for the nonlinear stage's convergence;
the linear tables still compare with the inviscid theory.  --smoothing-length S holds the
kernel's smoothing length at h = S H at every resolution (h_over_dx = S nx, so finer runs
have more neighbours): the differences between resolutions then measure the particle
discretisation's error at a fixed h, apart from the kernel's smoothing.  --set KEY=VALUE
(repeatable) gives every layer run a library parameter of its own (e.g. zeta0=0.0002
fit_hi=0.02: a smaller seed and the same top, a window of more e-folds); the runs' names
carry it.  The runs go through
build/tools/khsph-run and the study engine (scripts/study.py: a local dask cluster by
default, docs/cluster.md).

Measured, per run, from its summary.json and amplitude.csv:
  linear     the library's rate (the preset's window, khsph_growth) against the
             Taylor-Goldstein rate of the layer with the walls (khsph_theory_omega_layer);
             over the window as run (from 0.2 zeta0 to 0.02 H or the roughness limit): the
             amplitude's e-folds ln(zeta(t_to) / zeta(t_from)), the mode's own e-folds
             G (t_to - t_from), and follow_max, the largest |zeta / zeta_lin - 1| against the
             seed's linear response with no fit, zeta_lin = zeta0 (G0/G) sinh(G t*) for the
             flow seed (G0: the rate at Ri = 0) and zeta0 cosh(G t*) for the paper's start;
             critical_dx, the thickness of the mode's critical layer in particle spacings
             (critical_layer_dx);
  window     the same library measurement (khsph_growth_of) over other windows of at least
             3 e-folds (WINDOWS: bottoms 0.1-0.5 zeta0, tops 0.5-1.5 times the run's
             own top: fit_hi, or the amplitude where the roughness limit or the run's end
             cut the window short of it, and then only those of 3 e-folds, top / bottom >= 20):
             the largest change of the rate;
  nonlinear  at t* = 2, 3, 4, the interface's measures: the first-mode amplitude (amp, / H)
             and the mixing-layer thickness (mix, / H; khsph_mixing_thickness: the heavy
             fraction's 4 f (1 - f) integrated over the height); in runs with the dye (--set
             dye=1, e.g. with layer_peclet), the same two of the dye (dyeamp, dyemix, / H:
             khsph_snapshot_dye_measures); and the flow's: the vertical
             kinetic energy (vke, sum m vy^2 / 2, history column vertical_kinetic_energy) and
             the energy dissipated (diss, 1 - KE / KE(0)), both over the start's kinetic
             energy KE(0); and the differences between resolutions, with their observed order.
  roughness  the t* at which the interface's grid-scale roughness (KHSPH_DIAG_ROUGHNESS) first
             passes 0.001, 0.01 and 0.1 dx (ROUGH_LEVELS), and zeta / zeta_lin - 1 there: how
             far the first mode's amplitude has moved from the linear response as the
             particle-scale roughness grows.
Tables go to --docs: linear.csv, window.csv, roughness.csv, nonlinear.csv, convergence.csv and
layer.png.
"""
import argparse
import csv
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import study  # noqa: E402

RUNS = os.path.join(ROOT, "out", "layer_study")
OUT = RUNS  # the runs' folder (--out)
# other fit windows (lo, hi): lo a multiple of zeta0, hi of the run's own top (fit_hi, or where
# the window was cut short of it; with the preset's fit_hi = 0.02 = 10 zeta0: tops 5-15 zeta0),
# each at least 3 e-folds with the preset's (hi / lo >= 20; of a cut window, a shorter one is
# not fitted)
WINDOWS = ((0.1, 0.5), (0.2, 0.5), (0.1, 1.0), (0.2, 1.0), (0.5, 1.0), (0.25, 0.8),
           (0.2, 1.5), (0.5, 1.5))
# roughness levels (in dx) at which roughness.csv compares the amplitude with the linear response
ROUGH_LEVELS = (0.001, 0.01, 0.1)
TIMES = (2.0, 3.0, 4.0)
# the nonlinear table's quantities at each of TIMES: amplitude / H, mixing thickness / H,
# vertical kinetic energy / KE(0), energy dissipated 1 - KE / KE(0)
NONLINEAR = [f"{q}_{T:g}" for q in ("amp", "mix", "vke", "diss") for T in TIMES]
# and, for runs with the dye (dye = 1), the dye's amplitude and mixing thickness, / H
DYE_NONLINEAR = [f"{q}_{T:g}" for q in ("dyeamp", "dyemix") for T in TIMES]


# the library's shear-layer presets and the prefix of their runs' names
LAYER_PRESETS = {"shear_layer": "layer", "shear_layer_rate": "layer_rate"}


def layer_run(ratio, ri, nx, thickness, scheme="shear_layer", reynolds=None,
              smoothing_length=None, extra=()):
    """A run to t* = 4 with no stop rule: the shear layer, or (scheme paper or growth_rate)
    the vortex sheet of a sheet preset on the same footing; with reynolds, the layer with the
    physical viscosity nu = U delta / reynolds; with smoothing_length S, the kernel's
    h = S H (h_over_dx = S nx) instead of the preset's h = dx; extra: more KEY=VALUE
    settings of the layer run."""
    # the layer grows slowly at Ri >= 0.5 (docs/theory.md): those runs go on to t* = 8
    t_end = 4 if ri < 0.5 else 8
    sets = [f"scheme={scheme}", f"nx={nx}", f"density_ratio={ratio}", "ri_carrier=gravity",
            f"richardson={ri}", f"t_star_end={t_end}", "stop_amplitude=0", "stop_roughness=0",
            "snapshot_every=1", "sample_every=5"]
    if scheme in LAYER_PRESETS:
        sets.insert(5, f"shear_thickness={thickness}")
        name = f"{LAYER_PRESETS[scheme]}_d{thickness:g}_r{ratio}_ri{ri:g}_nx{nx}"
        if reynolds:  # the library derives nu = U delta / reynolds (layer_reynolds)
            sets.append(f"layer_reynolds={reynolds:g}")
            name += f"_re{reynolds:g}"
        if smoothing_length:
            h_over_dx = round(smoothing_length * nx, 6)
            sets.append(f"h_over_dx={h_over_dx:g}")
            name += f"_h{h_over_dx:g}"
        for kv in extra:
            sets.append(kv)
            name += "_" + kv.replace("=", "")
    else:
        name, thickness = f"sheet_{scheme}_r{ratio}_ri{ri:g}_nx{nx}", 0.0
    return dict(kind="khi", name=name, case="base.ini", sets=sets,
                meta=dict(scheme=scheme, ratio=ratio, ri=ri, nx=nx, thickness=thickness))


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def settings_of(summary, **override):
    """A library System with the run's own caller settings (its summary.json), for
    khsph_growth_of and the theory."""
    import khsph
    p, src = summary["parameters"], summary["sources"]
    kw = {k: v for k, v in p.items() if src.get(k) == "caller" and k != "threads"}
    kw.update(override)
    return khsph.System(**kw)


def critical_layer_dx(s):
    """The thickness of the linear mode's critical layer in particle spacings: c_i / U'(y_c),
    where the layer's velocity U tanh(y/delta) equals the mode's phase speed c_r (from
    khsph_theory_omega_layer, c = omega / k).  It shrinks to 0 as Ri approaches the layer's
    stability border, where the mode's vorticity gathers into that layer."""
    import khsph
    p = s["parameters"]
    U, H, L = p["velocity"], p["height"], p["length"]
    delta, k = p["shear_thickness"] * H, 2 * math.pi / L
    if delta <= 0:
        return float("nan")
    rho1 = p["rho1"]
    w = khsph.omega(rho1, rho1 * p["density_ratio"], U, -U, g=p["gravity"], sigma=p["sigma"],
                    k=k, h1=H / 2, h2=H / 2, thickness=delta)
    c = w / k
    if not c.imag > 0 or abs(c.real) >= U:
        return float("nan")
    shear = U / delta * (1 - (c.real / U) ** 2)  # U'(y_c)
    return c.imag / shear / (L / p["nx"])


def analyse(run):
    import numpy as np
    import khsph
    final, res = study.result_path(run, OUT)
    s = json.load(open(res))
    rate = s["growth"]["rate"]
    amp = read_csv(os.path.join(final, "amplitude.csv"))
    t = np.array([float(r["tstar"]) for r in amp])
    a = np.array([float(r["amplitude"]) for r in amp])
    rough = np.array([float(r["roughness"]) for r in amp])
    H = s["parameters"]["height"]
    zeta0 = s["parameters"]["zeta0"]
    G, ge = rate["rate"], rate["theory"]
    fitted = G is not None and "fitted" in rate["flags"]
    # the window as run: its samples, the amplitude's growth over it, the mode's own e-folds
    # G (t_to - t_from), and how closely the amplitude follows the linear response of the
    # seed with no fit at all, zeta0 (G0/G) sinh(G t*) (G0: the sheet's rate at Ri = 0, the
    # seed's start speed; G: the layer's theory; docs/method.md)
    win = (t >= rate["tstar_from"]) & (t <= rate["tstar_to"]) if fitted else t < 0
    g0 = khsph.growth_rate(run["meta"]["ratio"], 0.0)
    if ge > 0 and rate["model"] == "sinh":  # the flow seed (shear_layer, growth_rate)
        lin = zeta0 * (g0 / ge) * np.sinh(ge * t)
    elif ge > 0 and rate["model"] == "cosh":  # the displacement start (paper)
        lin = zeta0 * np.cosh(ge * t)
    else:
        lin = np.full(len(t), np.nan)
    follow = float(np.max(np.abs(a[win] / H / lin[win] - 1))) if win.sum() else float("nan")
    # the same comparison where the roughness first passes each of ROUGH_LEVELS dx: what the
    # grid-scale roughness does to the first mode's amplitude (roughness.csv)
    past, dx = {}, s["parameters"]["length"] / s["parameters"]["nx"]
    for level in ROUGH_LEVELS:
        over = np.nonzero(rough > level * dx)[0]
        i = over[0] if len(over) else None
        past[f"tstar_rough{level:g}"] = float(t[i]) if i is not None else float("nan")
        past[f"follow_rough{level:g}"] = (float(a[i] / H / lin[i] - 1) if i is not None
                                          else float("nan"))
    amp_efolds = float(np.log(a[win][-1] / a[win][0])) if win.sum() else float("nan")
    row = dict(run["meta"], run=run["name"], status=s["status"], tstar_end=s["tstar"],
               G=G if fitted else float("nan"), G_theory=ge,
               critical_dx=critical_layer_dx(s),
               error=(G / ge - 1) if fitted and ge > 0 else float("nan"),
               tstar_from=rate["tstar_from"], tstar_to=rate["tstar_to"],
               efolds=amp_efolds,
               mode_efolds=(ge * (rate["tstar_to"] - rate["tstar_from"]) if fitted
                            else float("nan")),
               follow_max=follow,
               **past,
               flags=" ".join(rate["flags"]), wall_seconds=s["wall_seconds"],
               wall_reflections=rate["wall_reflections"],
               message=s["message"].split(";")[0] if s["status"] != "ok" else "")
    # the same measurement over other windows
    # the run's own top: fit_hi, or where its window ended short of it (a slow mode's window
    # is cut by the roughness limit or the run's end before the amplitude reaches fit_hi)
    moves, top = [], s["parameters"]["fit_hi"]
    cut = fitted and "top_reached" not in rate["flags"] and win.sum() > 0
    if cut:
        top = min(top, float(a[win][-1] / H))
    for lo, hi in WINDOWS:
        if cut and hi * top < 20 * lo * zeta0:  # a cut window's part under 3 e-folds
            moves.append(dict(run=run["name"], **run["meta"], lo=lo, hi=hi, G=float("nan"),
                              change=float("nan"), flags="under_3_efolds"))
            continue
        with settings_of(s, fit_lo=lo * zeta0, fit_hi=hi * top) as sys_:
            g = sys_.growth_of(t, a, rough)  # both in m, as recorded
        ok = g["message"] == "" and "top_reached" in g["flags"]
        moves.append(dict(run=run["name"], **run["meta"], lo=lo, hi=hi,
                          G=g["rate"] if ok else float("nan"),
                          change=(g["rate"] / G - 1) if ok and fitted else float("nan"),
                          flags=" ".join(g["flags"])))
    ch = [abs(m["change"]) for m in moves if m["change"] == m["change"]]
    row["window_change_max"] = max(ch) if ch else float("nan")
    row["windows_fitted"] = len(ch)
    # the nonlinear stage at t* = 2, 3, 4: the interface's measures (the amplitude and the
    # mixing thickness) and the flow's (the vertical kinetic energy and the energy dissipated,
    # both as fractions of the start's kinetic energy)
    snaps = snapshots_by_time(final)
    nan = float("nan")
    ke = np.array([float(r["kinetic_energy"]) for r in amp])
    kev = np.array([float(r.get("vertical_kinetic_energy") or nan) for r in amp])
    for T in TIMES:
        k = int(np.searchsorted(t, T))
        at = k < len(t) and abs(t[k] - T) < 0.01
        row[f"amp_{T:g}"] = a[k] / H if at else nan
        row[f"mix_{T:g}"] = (snaps[T].mixing_thickness() / H  # the library's measurement
                             if T in snaps else nan)
        row[f"vke_{T:g}"] = kev[k] / ke[0] if at else nan
        row[f"diss_{T:g}"] = 1 - ke[k] / ke[0] if at else nan
        dz = dm = nan
        if T in snaps:
            try:  # runs with the dye (dye = 1); the others' snapshots have none
                dz, dm = snaps[T].dye_measures()
            except khsph.Error:
                pass
        row[f"dyeamp_{T:g}"], row[f"dyemix_{T:g}"] = dz / H, dm / H
    return row, moves


def snapshots_by_time(folder):
    """{t* (rounded to the whole snapshot time): khsph.Snapshot} of a run's snapshots, each
    file read once."""
    import khsph
    out = {}
    d = os.path.join(folder, "snapshots")
    for name in sorted(os.listdir(d)) if os.path.isdir(d) else ():
        if name.endswith(".h5"):
            snap = khsph.Snapshot.read(os.path.join(d, name))
            out[round(snap.t_star)] = snap
    return out


def order(e_coarse, e_fine, n_coarse, n_fine):
    """Observed order of a quantity's error or difference between two resolutions."""
    if not (e_coarse and e_fine) or e_coarse != e_coarse or e_fine != e_fine:
        return float("nan")
    return math.log(abs(e_coarse) / abs(e_fine)) / math.log(n_fine / n_coarse)


write = study.write_csv


def convergence(rows, nxs, quantities):
    """Per case: the rate's error at each resolution and its observed order; the nonlinear
    quantities' differences between successive resolutions."""
    out = []
    cases = sorted({(r["scheme"], r["ratio"], r["ri"]) for r in rows})
    for scheme, ratio, ri in cases:
        by = {r["nx"]: r for r in rows if (r["scheme"], r["ratio"], r["ri"]) == (scheme, ratio, ri)}
        ns = [n for n in nxs if n in by]
        if len(ns) < 2:
            continue
        c = dict(scheme=scheme, ratio=ratio, ri=ri, resolutions=" ".join(map(str, ns)))
        for n in ns:
            c[f"error_{n}"] = by[n]["error"]
        c["order_rate"] = order(by[ns[-2]]["error"], by[ns[-1]]["error"], ns[-2], ns[-1])
        for q in quantities:
            d = [by[ns[j + 1]][q] - by[ns[j]][q] for j in range(len(ns) - 1)]
            for j, v in enumerate(d):
                c[f"d{q}_{ns[j]}_{ns[j + 1]}"] = v
            if len(d) >= 2:
                c[f"order_{q}"] = order(d[-2], d[-1], ns[-2], ns[-1])
        out.append(c)
    return out


def plot(rows, docs):
    """layer.png: left, the amplitude against the seed's linear response at 150 x 150 (or the
    finest --nx), no fit; right, the rate error against resolution."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    import khsph
    layer = [r for r in rows if r["scheme"] in LAYER_PRESETS]
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    show = max((r["nx"] for r in layer), key=lambda n: (sum(x["nx"] == n for x in layer), n),
               default=None)
    for r in (x for x in layer if x["nx"] == show):
        final, res = study.result_path(dict(name=r["run"], kind="khi"), OUT)
        s = json.load(open(res))
        amp = read_csv(os.path.join(final, "amplitude.csv"))
        t = np.array([float(x["tstar"]) for x in amp])
        a = np.array([float(x["amplitude"]) for x in amp]) / s["parameters"]["height"]
        g, g0 = r["G_theory"], khsph.growth_rate(r["ratio"], 0.0)
        m = (t > 0.05) & (t < 3.0)
        lin = s["parameters"]["zeta0"] * (g0 / g) * np.sinh(g * t[m])
        ax[0].plot(t[m], 100 * (a[m] / lin - 1), lw=1,
                   label=f"ratio {r['ratio']}, Ri {r['ri']:g}")
        ax[0].axvline(r["tstar_to"], color=ax[0].lines[-1].get_color(), lw=0.5, ls=":")
    ax[0].set_ylim(-5, 5)
    ax[0].set_xlabel("t*")
    ax[0].set_ylabel("zeta / (zeta0 (G0/G) sinh(G t*)) - 1 [%]")
    ax[0].set_title(f"amplitude against linear theory, no fit, nx {show} (dotted: window end)",
                    fontsize=9)
    ax[0].legend(fontsize=6, ncol=2)
    for ratio, mk in ((2, "o"), (5, "s"), (10, "^")):
        sel = [r for r in layer if r["ratio"] == ratio and r["error"] == r["error"]]
        ax[1].semilogx([r["nx"] for r in sel], [100 * r["error"] for r in sel], mk,
                       label=f"ratio {ratio}", fillstyle="none")
    ax[1].axhline(0, color="k", lw=0.5)
    ax[1].set_xlabel("nx")
    ax[1].set_ylabel("G / G_layer - 1 [%]")
    ax[1].set_title("fitted rate against the layer's theory (Ri 0 to 0.6)", fontsize=9)
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(docs, "layer.png"), dpi=90)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nx", default="80,150")
    ap.add_argument("--ratios", default="2,5,10")
    ap.add_argument("--ri", default="0,0.2,0.4")
    ap.add_argument("--fine", type=int, help="a finest resolution for density ratio 2")
    ap.add_argument("--fine-ri", help="the Ri of the finest runs (default: all of --ri)")
    ap.add_argument("--thickness", type=float, default=0.05)
    ap.add_argument("--preset", choices=sorted(LAYER_PRESETS), default="shear_layer",
                    help="the layer runs' preset (default shear_layer; shear_layer_rate: the "
                         "layer set up for its rate over more e-folds)")
    ap.add_argument("--reynolds", type=float,
                    help="the layer's Reynolds number U delta / nu (a physical viscosity)")
    ap.add_argument("--smoothing-length", type=float,
                    help="the kernel's smoothing length h / H at every resolution "
                         "(h_over_dx = this times nx; default: the preset's h = dx)")
    ap.add_argument("--set", dest="extra", action="append", default=[], metavar="KEY=VALUE",
                    help="a library parameter for every layer run (repeatable)")
    ap.add_argument("--sheet", action="store_true",
                    help="also the sheet presets (paper, growth_rate) at density ratio 2, "
                         "Ri 0.2, at every --nx, on the same footing")
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads per run")
    ap.add_argument("--docs", default=os.path.join(ROOT, "docs", "validation", "shear-layer"))
    ap.add_argument("--out", default=RUNS, help=f"the runs' folder (default {RUNS})")
    ap.add_argument("--analyse-only", action="store_true", help="tables from the runs done")
    study.add_cluster_args(ap)
    a = ap.parse_args()
    study.ensure_environment()
    global OUT
    OUT = os.path.abspath(a.out)
    nxs = [int(x) for x in a.nx.split(",")]
    ratios = [int(x) for x in a.ratios.split(",")]
    ris = [float(x) for x in a.ri.split(",")]
    for kv in a.extra:
        if "=" not in kv or kv.split("=")[0] in ("nx", "density_ratio", "richardson", "scheme"):
            ap.error(f"--set {kv}: want KEY=VALUE, a parameter other than those the study varies")
    layer = dict(scheme=a.preset, reynolds=a.reynolds, smoothing_length=a.smoothing_length,
                 extra=a.extra)
    runs = [layer_run(r, ri, n, a.thickness, **layer) for n in nxs for r in ratios for ri in ris]
    if a.fine:  # first: the longest runs
        fine_ri = [float(x) for x in a.fine_ri.split(",")] if a.fine_ri else ris
        runs = [layer_run(2, ri, a.fine, a.thickness, **layer) for ri in fine_ri] + runs
        nxs.append(a.fine)
    if a.sheet:
        runs += [layer_run(2, 0.2, n, 0.0, scheme) for scheme in ("growth_rate", "paper")
                 for n in sorted(set(int(x) for x in a.nx.split(",")))]
    if not a.analyse_only:
        with study.open_client(a, a.threads) as client:
            study.run_study(client, runs, OUT, a.threads)
    rows, moves = [], []
    for r in runs:
        if os.path.exists(study.result_path(r, OUT)[1]):
            row, mv = analyse(r)
            rows.append(row)
            moves += mv
    if not rows:
        why = "" if a.analyse_only else " (the lines above say why each left none)"
        sys.exit(f"layer_study: no run has a result in {OUT}{why}; no tables written")
    os.makedirs(a.docs, exist_ok=True)
    write(os.path.join(a.docs, "linear.csv"), rows,
          ["run", "scheme", "ratio", "ri", "nx", "thickness", "status", "tstar_end", "G",
           "G_theory", "critical_dx",
           "error", "tstar_from", "tstar_to", "efolds", "mode_efolds", "follow_max",
           "window_change_max", "windows_fitted",
           "wall_reflections", "wall_seconds", "flags", "message"])
    write(os.path.join(a.docs, "window.csv"), moves)
    write(os.path.join(a.docs, "roughness.csv"), rows,
          ["run", "scheme", "ratio", "ri", "nx", "tstar_to"]
          + [f"{q}_rough{level:g}" for level in ROUGH_LEVELS for q in ("tstar", "follow")])
    nonlinear = NONLINEAR + (DYE_NONLINEAR if any(r["dyeamp_2"] == r["dyeamp_2"] for r in rows)
                             else [])
    write(os.path.join(a.docs, "nonlinear.csv"), rows,
          ["run", "scheme", "ratio", "ri", "nx", "status", "tstar_end"] + nonlinear)
    conv = convergence(rows, sorted(set(nxs)), nonlinear)
    if conv:
        keys = []
        for c in conv:
            keys += [k for k in c if k not in keys]
        write(os.path.join(a.docs, "convergence.csv"), conv, keys)
    print(f"{'run':<34} {'G':>8} {'theory':>8} {'error':>8} {'e-folds':>7} {'G dt':>5} "
          f"{'follow':>7} {'window':>7} {'t* end':>6}")
    for r in rows:
        print(f"{r['run']:<34} {r['G']:>8.4f} {r['G_theory']:>8.4f} {100 * r['error']:>+7.2f}% "
              f"{r['efolds']:>7.2f} {r['mode_efolds']:>5.2f} {100 * r['follow_max']:>6.2f}% "
              f"{100 * r['window_change_max']:>6.2f}% {r['tstar_end']:>6.2f}  {r['message']}")
    for c in conv:
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in c.items()))
    try:
        plot(rows, a.docs)
    except ImportError:
        print("matplotlib missing: no figure")


if __name__ == "__main__":
    main()
