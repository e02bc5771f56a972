#!/usr/bin/env python3
"""Where each preset fails: the KHI case over density ratio and Richardson number, carried
by gravity and by surface tension, for the presets paper, growth_rate, shear_layer and
shear_layer_rate, at nx = 80 and 150, and one-parameter scans around the recommended preset.

    python3 scripts/stability_map.py [--nx 80 150] [--presets ...] [--ratios ...] [--ri ...]
                                     [--carriers ...] [--no-scans] [--set KEY=VALUE ...]
                                     [--analyse-only] [--keep-table]
                                     [--out docs/stability]
                                     [--scheduler ADDR | --slurm ...]

Every run goes to t* = 4 with no stop rule (stop_roughness = 0, stop_amplitude = 0), with the
library's defaults otherwise (walls = barrier).  Each point is classified:
  failed        the library stopped the run: its cause (density bound, wall, time-step
                collapse, non-finite value) and the t* of failure are kept;
  inaccurate    it reached t* = 4 but the library's fitted rate is more than 5 % from linear
                theory (the preset's: the vortex sheet's, or the shear layer's), or no rate
                could be fitted where theory has a growing mode;
  within 5 %    it reached t* = 4 with a rate error between 2 % and 5 %;
  accurate      it reached t* = 4 with a rate error of at most 2 %;
  stable side   theory has no growing mode (Ri above critical): it reached t* = 4; the
                largest amplitude over the run, in units of zeta0, is kept;
  slow          it reached t* = 4, but theory's mode grows by less than one e-fold by then
                (G_theory t* < 1: the shear layer just below its critical Ri, the sheet at
                density ratio 1000), too little to measure a rate.
The grid of points is the product of the options; runs are cached in out/stability/NAME/
(--runs; reused when made with the same settings), and the tables hold every point of the
grid of the defaults and the options together that has a result, so that several
invocations (a cheap grid at nx = 80, a subset at 150) add up; with --keep-table the
rows of OUT/map.csv and OUT/scans.csv whose runs are not in the cache are kept too (the committed tables
then grow by the runs made now).  Writes OUT/map.csv,
OUT/scans.csv, OUT/map.md (the tables docs/STABILITY.md shows) and OUT/map.png.  The runs
go through dask.distributed (scripts/study.py: a local cluster by default).
"""
import argparse
import csv
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import study  # noqa: E402

RUNS = os.path.join(ROOT, "out", "stability")
ACCURATE, INACCURATE = 0.02, 0.05
PRESETS = ("growth_rate", "shear_layer", "shear_layer_rate", "paper")
NXS = (80, 150)
RATIOS = (2, 5, 10, 100, 1000)
RIS = (0.0, 0.5, 0.9, 2.0)
CARRIERS = ("gravity", "sigma")
# one-parameter scans around the recommended preset (growth_rate, ratio 2, Ri 0.5 by
# gravity, nx 80): the default value of each is a point of the map already
SCANS = ([("cfl", v) for v in (0.1, 0.5, 1.0)] +
         [("sound_speed_factor", v) for v in (10, 40)] +
         [("alpha", v) for v in (0.001, 0.01, 0.1)] +
         [("h_over_dx", v) for v in (0.8, 1.3)] +
         [("kernel", "wendland2")] +
         [("background_pressure", v) for v in (0.005, 0.02)])
SCAN_BASE = dict(scheme="growth_rate", nx=80, ratio=2, ri=0.5, carrier="gravity")


def run_of(scheme, nx, ratio, ri, carrier, extra=()):
    sets = [f"scheme={scheme}", f"nx={nx}", f"density_ratio={ratio}", f"ri_carrier={carrier}",
            f"richardson={ri}", "t_star_end=4", "stop_amplitude=0", "stop_roughness=0",
            "snapshot_every=0", "sample_every=5"] + [f"{k}={v}" for k, v in extra]
    name = f"{scheme}_nx{nx}_r{ratio}_ri{ri:g}_{carrier}" + "".join(
        f"_{k}{v}" for k, v in extra)
    scan = ",".join(k for k, _ in extra)
    return dict(kind="khi", name=name, case="base.ini", sets=sets,
                meta=dict(scheme=scheme, nx=nx, ratio=ratio, ri=ri, carrier=carrier,
                          scan=scan, value=",".join(str(v) for _, v in extra)))


def map_points(presets, nxs, ratios, ris, extra=(), carriers=CARRIERS):
    out = []
    for scheme in presets:
        for nx in nxs:
            for ratio in ratios:
                for ri in ris:
                    for carrier in (("gravity",) if ri == 0 else carriers):
                        out.append(run_of(scheme, nx, ratio, ri, carrier, extra))
    return out


def scan_points():
    b = SCAN_BASE
    return [run_of(b["scheme"], b["nx"], b["ratio"], b["ri"], b["carrier"], [(k, v)])
            for k, v in SCANS]


CAUSES = {"KHSPH_ERR_DENSITY": "density bound", "KHSPH_ERR_ESCAPE": "wall",
          "KHSPH_ERR_DT": "time-step collapse", "KHSPH_ERR_NONFINITE": "non-finite value"}


def classify(run):
    """A point's row from its summary.json and amplitude history."""
    final, res = study.result_path(run, RUNS)
    s = json.load(open(res))
    rate = s["growth"]["rate"]
    ge = rate["theory"]
    fitted = rate["rate"] is not None and "fitted" in rate["flags"]
    G = rate["rate"] if fitted else float("nan")
    err = G / ge - 1 if fitted and ge > 0 else float("nan")
    amp = [float(r["amplitude"]) for r in csv.DictReader(open(os.path.join(final,
                                                                             "amplitude.csv")))]
    zeta0 = s["parameters"]["zeta0"] * s["parameters"]["height"]
    reached = s["tstar"]
    code = s["message"].split(":")[0] if s["status"] != "ok" else ""
    if s["status"] != "ok":
        cls, cause = "failed", CAUSES.get(code, code or s["status"])
    elif not ge > 0:
        cls, cause = "stable side", ""
    elif ge * min(reached, 4.0) < 1.0:
        # a growing mode too slow to measure: under one e-fold by t* = 4
        cls, cause = "slow", ""
    elif not fitted or abs(err) > INACCURATE:
        cls, cause = "inaccurate", ""
    elif abs(err) > ACCURATE:
        cls, cause = "within 5 %", ""
    else:
        cls, cause = "accurate", ""
    return dict(run["meta"], run=run["name"], cls=cls, cause=cause,
                tstar_reached=min(reached, 4.0), G=G, G_theory=ge, error=err,
                max_amplitude_over_zeta0=max(amp) / zeta0 if amp else float("nan"),
                max_density_deviation=rate["max_density_deviation"],
                wall_reflections=rate["wall_reflections"], steps=s["steps"],
                wall_seconds=s["wall_seconds"],
                message=s["message"].split(";")[0] if s["status"] != "ok" else "")


KEYS = ["scheme", "nx", "ratio", "ri", "carrier", "scan", "value", "cls", "cause",
        "tstar_reached", "G", "G_theory", "error", "max_amplitude_over_zeta0",
        "max_density_deviation", "wall_reflections", "steps", "wall_seconds", "run", "message"]

COLOUR = {"accurate": "#2e8b57", "within 5 %": "#9acd32", "inaccurate": "#e6a700",
          "failed": "#c0392b", "stable side": "#7f8c8d", "slow": "#c8c8c8"}


def plot(rows, out):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    panels = [(sch, nx) for sch in PRESETS for nx in sorted({r["nx"] for r in rows})
              if any(r["scheme"] == sch and r["nx"] == nx for r in rows)]
    if not panels:
        return
    fig, axes = plt.subplots(1, len(panels), figsize=(3.3 * len(panels) + 1.6, 3.6),
                             sharey=True, squeeze=False)
    for ax, (sch, nx) in zip(axes[0], panels):
        for r in rows:
            if r["scheme"] != sch or r["nx"] != nx:
                continue
            # gravity left of the Ri column, surface tension right
            dx = {"gravity": -0.08, "sigma": 0.08}[r["carrier"]] if r["ri"] else 0.0
            mk = "s" if r["carrier"] == "gravity" else "o"
            ax.scatter(r["ri"] + dx, r["ratio"], s=70, c=COLOUR[r["cls"]], marker=mk,
                       edgecolors="k", linewidths=0.4)
            if r["cls"] == "failed":
                ax.annotate(f"{r['tstar_reached']:.1f}", (r["ri"] + dx, r["ratio"]),
                            textcoords="offset points", xytext=(0, 7), ha="center",
                            fontsize=6)
        ax.set_yscale("log")
        ax.set_xlim(-0.2, max(r["ri"] for r in rows) + 0.2)
        ax.set_xlabel("Ri (square: gravity, circle: sigma)")
        ax.set_title(f"{sch}, nx = {nx}", fontsize=9)
    axes[0][0].set_ylabel("density ratio")
    for cls, c in COLOUR.items():
        axes[0][-1].scatter([], [], c=c, marker="s", label=cls)
    axes[0][-1].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0),
                       title="t* = 4 reached, or\nfailed (t* of failure)", title_fontsize=6)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "map.png"), dpi=80)


def cell(r):
    """A map point in a table: the class, the rate error, or the cause and t* of failure."""
    e = "" if math.isnan(r["error"]) else f" {100 * r['error']:+.1f} %"
    if r["cls"] == "failed":
        return f"F {r['cause']} t* {r['tstar_reached']:.2f}"
    if r["cls"] == "stable side":
        return f"S (max {r['max_amplitude_over_zeta0']:.1f} zeta0)"
    if r["cls"] == "slow":
        return f"slow (G t* = {r['G_theory'] * 4:.2f})"
    return {"accurate": "A", "within 5 %": "W", "inaccurate": "I"}[r["cls"]] + e


def markdown(rows, scans):
    """The map as Markdown tables (OUT/map.md): one per preset and resolution, density ratio
    against Ri and its carrier; then the scans."""
    out = ["A: accurate (|error| <= 2 %), W: within 5 %, I: inaccurate (> 5 % or no rate), "
           "S: stable side (theory has no growing mode; largest amplitude), slow: theory's mode "
           "grows by under one e-fold by t* = 4, F: failed (cause, t* of failure).", ""]
    for sch in PRESETS:
        for nx in sorted({r["nx"] for r in rows}):
            sel = [r for r in rows if r["scheme"] == sch and r["nx"] == nx]
            if not sel:
                continue
            cols = sorted({(r["ri"], r["carrier"]) for r in sel})
            out += [f"**{sch}, nx = {nx}**", "",
                    "| ratio | " + " | ".join(f"Ri {ri:g} {c}" for ri, c in cols) + " |",
                    "|---" * (len(cols) + 1) + "|"]
            for ratio in sorted({r["ratio"] for r in sel}):
                by = {(r["ri"], r["carrier"]): r for r in sel if r["ratio"] == ratio}
                out.append(f"| {ratio:g} | " + " | ".join(
                    cell(by[c]) if c in by else "" for c in cols) + " |")
            out.append("")
    if scans:
        b = SCAN_BASE
        out += [f"**Scans** ({b['scheme']}, nx = {b['nx']}, ratio {b['ratio']}, Ri {b['ri']} by "
                f"{b['carrier']})", "", "| parameter | value | outcome |", "|---|---|---|"]
        out += [f"| `{r['scan']}` | {r['value']} | {cell(r)} |" for r in scans]
    return "\n".join(out) + "\n"


def kept_rows(path, grid, have):
    """The rows of a map.csv written before whose runs are in `grid` but not in `have`,
    with the types that classify() gives."""
    if not os.path.exists(path):
        return []
    ints = ("nx", "steps")
    floats = ("ri", "tstar_reached", "G", "G_theory", "error", "max_amplitude_over_zeta0",
              "max_density_deviation", "wall_reflections", "wall_seconds")
    out = []
    for r in csv.DictReader(open(path)):
        if r["run"] not in grid or r["run"] in have:
            continue
        for k in ints:
            r[k] = int(r[k])
        for k in floats:
            r[k] = float(r[k]) if r[k] not in ("", "nan") else float("nan")
        ratio = float(r["ratio"])
        r["ratio"] = int(ratio) if ratio == int(ratio) else ratio
        out.append(r)
    return out


def main():
    global RUNS
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nx", type=int, nargs="+", default=list(NXS))
    ap.add_argument("--presets", nargs="+", default=list(PRESETS), choices=PRESETS)
    ap.add_argument("--ratios", type=float, nargs="+", default=list(RATIOS))
    ap.add_argument("--ri", type=float, nargs="+", default=list(RIS))
    ap.add_argument("--carriers", nargs="+", default=list(CARRIERS), choices=CARRIERS,
                    help="what carries Ri > 0")
    ap.add_argument("--no-scans", action="store_true", help="leave out the one-parameter scans")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a parameter for every point of the map (the grid again under another "
                         "setting; its runs are named for it); the scans are left out")
    ap.add_argument("--analyse-only", action="store_true", help="tables from the cached runs")
    ap.add_argument("--keep-table", action="store_true",
                    help="keep the rows of OUT/map.csv and OUT/scans.csv whose runs are not "
                         "in the cache")
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads per run")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "stability"),
                    help="where the tables and the figure go")
    ap.add_argument("--runs", default=RUNS, help="the runs' folder (the cache)")
    study.add_cluster_args(ap)
    a = ap.parse_args()
    RUNS = a.runs
    ratios = [int(r) if r == int(r) else r for r in a.ratios]
    extra = [tuple(kv.split("=", 1)) for kv in a.set]
    if any(len(kv) != 2 for kv in extra):
        ap.error("--set takes KEY=VALUE")
    scans_on = not (a.no_scans or extra)
    runs = map_points(a.presets, a.nx, ratios, a.ri, extra, a.carriers)
    runs += scan_points() if scans_on else []
    if not a.analyse_only:
        study.ensure_environment()
        with study.open_client(a, a.threads) as client:
            study.run_study(client, runs, RUNS, a.threads,
                            priority=lambda r: -r["meta"]["nx"] - 1000 * (
                                r["meta"]["scheme"] == "paper"))
    # the full grid: the defaults and the options together
    full = map_points(PRESETS, sorted(set(NXS) | set(a.nx)), sorted(set(RATIOS) | set(ratios)),
                      sorted(set(RIS) | set(a.ri)), extra)
    rows = [classify(r) for r in full if os.path.exists(study.result_path(r, RUNS)[1])]
    if a.keep_table:
        rows += kept_rows(os.path.join(a.out, "map.csv"), {r["name"] for r in full},
                          {r["run"] for r in rows})
    scans = [] if extra else [classify(r) for r in scan_points()
                              if os.path.exists(study.result_path(r, RUNS)[1])]
    if a.keep_table and not extra:
        scans += kept_rows(os.path.join(a.out, "scans.csv"), {r["name"] for r in scan_points()},
                           {r["run"] for r in scans})
    os.makedirs(a.out, exist_ok=True)
    study.write_csv(os.path.join(a.out, "map.csv"), rows, KEYS)
    study.write_csv(os.path.join(a.out, "scans.csv"), scans, KEYS)
    for r in rows + scans:
        e = r["error"]
        print(f"{r['run']:<48} {r['cls']:<12} {r['cause']:<14} t*={r['tstar_reached']:.2f} "
              f"err={'' if math.isnan(e) else f'{100 * e:+.2f}%'}")
    with open(os.path.join(a.out, "map.md"), "w") as f:
        f.write(markdown(rows, scans))
    plot(rows, a.out)


if __name__ == "__main__":
    main()
