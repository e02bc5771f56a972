#!/usr/bin/env python3
"""Speed against accuracy on one KHI case (density ratio 2, Ri = 0.3 carried
by gravity): growth-rate error against linear theory versus wall time, over
the two presets (paper, growth_rate), resolutions, both kernels and a few h/dx,
with the Pareto front marked.

    python3 scripts/speed_accuracy.py [--threads 2] [--out docs] [--workers 1]

Each configuration runs through build/tools/khsph-run to t* = 0.6 (stopping
at 0.06 H).  The rate is the library's measurement by the preset's rules
(summary.json's growth.rate): for the paper preset the cosh fit
zeta = a e^{G t*} + b e^{-G t*} over zeta(0)..0.05 H, for growth_rate (which also
stops once the grid-scale roughness passes 0.5 dx) the signed sinh fit over
0.2 zeta0..2 zeta0 ended by its roughness limit; the error is |G/G_e - 1| with G_e = 2.480 (walls at H/2),
the cost the run's wall time (the whole run, as a user pays it).  The library's
default walls (barrier).  Runs already done (out/speed_accuracy/NAME/
summary.json) are reused: delete that folder to re-measure after a change of
the build.  The runs go through dask.distributed (scripts/study.py); since the wall time
is what it measures, the local cluster runs one at a time by default (--workers 1; a
cluster's workers measure their own machines).  Writes OUT/speed_accuracy.csv and
OUT/speed_accuracy.png (matplotlib).
"""
import argparse
import csv
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import study  # noqa: E402

RUNS = os.path.join(ROOT, "out", "speed_accuracy")
CONFIGS = ([("paper", "quintic", 1.0, nx) for nx in (40, 60, 80, 100, 150)] +
           [("paper", "quintic", 1.3, nx) for nx in (40, 60, 80, 100)] +
           [("paper", "wendland2", 1.3, nx) for nx in (40, 60, 80, 100, 150)] +
           [("paper", "wendland2", 1.6, nx) for nx in (40, 60, 80, 100)] +
           [("growth_rate", "quintic", 1.0, nx) for nx in (40, 60, 80, 100, 150)] +
           [("growth_rate", "wendland2", 1.6, nx) for nx in (40, 60, 80, 100, 150)])


def config_run(scheme, kernel, hdx, nx):
    """One configuration as a study run of the base case."""
    sets = [f"scheme={scheme}", f"nx={nx}", f"kernel={kernel}", f"h_over_dx={hdx}",
            "density_ratio=2", "richardson=0.3", "t_star_end=0.6", "stop_amplitude=0.06",
            "snapshot_every=0", "sample_every=2"]
    return dict(kind="khi", name=f"{scheme}_{kernel}_h{hdx:g}_nx{nx}", case="base.ini", sets=sets,
                meta=dict(scheme=scheme, kernel=kernel, h_over_dx=hdx, nx=nx))


def row(run):
    """A configuration's cost and error from its summary.json."""
    s = json.load(open(study.result_path(run, RUNS)[1]))
    G = s["growth"]["rate"]["rate"]  # the library's measurement by the preset's rules
    G = float("nan") if G is None else G
    ge = s["theory"]["G_e_walls"]
    return dict(run["meta"], name=run["name"], particles=s["particles"], status=s["status"],
                wall_seconds=s["wall_seconds"], tstar_end=s["tstar"], G=G, G_e=ge,
                error=abs(G / ge - 1.0), steps=s["steps"])


def pareto(rows):
    """Cheapest configuration for each accuracy: not beaten on both axes."""
    ok = sorted((r for r in rows if r["status"] == "ok" and r["error"] == r["error"]),
                key=lambda r: r["wall_seconds"])
    front, best = [], float("inf")
    for r in ok:
        if r["error"] < best:
            front.append(r)
            best = r["error"]
    return front


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=2, help="OpenMP threads per run")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    study.add_cluster_args(ap, workers=1)
    a = ap.parse_args()
    study.ensure_environment()
    runs = [config_run(*c) for c in CONFIGS]
    with study.open_client(a, a.threads) as client:
        study.run_study(client, runs, RUNS, a.threads)
    rows = [row(r) for r in runs if os.path.exists(study.result_path(r, RUNS)[1])]
    front = pareto(rows)
    for r in rows:
        r["pareto"] = r in front
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, "speed_accuracy.csv")
    keys = ["name", "scheme", "kernel", "h_over_dx", "nx", "particles", "steps", "status",
            "tstar_end", "wall_seconds", "G", "G_e", "error", "pareto"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    print(f"{'configuration':<30} {'wall s':>8} {'G':>7} {'error':>7}  pareto")
    for r in rows:
        print(f"{r['name']:<30} {r['wall_seconds']:>8.1f} {r['G']:>7.3f} "
              f"{100 * r['error']:>6.1f}%  {'*' if r['pareto'] else ''}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no chart")
        return
    fig, ax = plt.subplots(figsize=(6.4, 4.4))
    styles = {("paper", "quintic", 1.0): "o", ("paper", "quintic", 1.3): "s",
              ("paper", "wendland2", 1.3): "^", ("paper", "wendland2", 1.6): "v",
              ("growth_rate", "quintic", 1.0): "D", ("growth_rate", "wendland2", 1.6): "P"}
    for (sc, k, h), m in styles.items():
        sel = [r for r in rows if r["scheme"] == sc and r["kernel"] == k and r["h_over_dx"] == h
               and r["error"] == r["error"]]
        ax.loglog([r["wall_seconds"] for r in sel], [100 * r["error"] for r in sel], m,
                  label=f"{sc}: {k}, h/dx = {h:g}", fillstyle="full" if sc == "growth_rate" else "none")
        for r in sel:
            ax.annotate(str(r["nx"]), (r["wall_seconds"], 100 * r["error"]), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
    ax.loglog([r["wall_seconds"] for r in front], [100 * r["error"] for r in front], "k--",
              lw=1, label="Pareto front")
    ax.set_xlabel(f"wall time [s], {a.threads} threads")
    ax.set_ylabel("|G / G_e - 1| [%]")
    ax.set_title("density ratio 2, Ri = 0.3 (gravity): growth-rate error vs cost")
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = os.path.join(a.out, "speed_accuracy.png")
    fig.savefig(png, dpi=90)
    print(f"written: {path}, {png}")


if __name__ == "__main__":
    main()
