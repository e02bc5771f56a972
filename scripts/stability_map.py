#!/usr/bin/env python3
"""Where the scheme fails: a scan of artificial viscosity against density
ratio, and of the time-step factor, sound-speed factor, h/dx and background
pressure, on the KHI case at nx = 40 (Ri = 0.01 by gravity, to t* = 1.5).

    python3 scripts/stability_map.py [--out docs] [--scheduler ADDR | --slurm ...]

Each point is classified:
  blew up            the library stopped the run (code, step and quantity kept);
  stable but wrong   it ran to the end but the cosh-fit growth rate is more than
                     30 % from linear theory (the default configuration at this
                     resolution is 13 % low), or no rate could be fitted, or the
                     summary's quality block warns of interface noise;
  stable, accurate   otherwise.
The walls are mirror ghosts only (walls = ghost, the library's behaviour when the map was
made): a particle through a wall is a failure here, where the default walls = reflect would
reflect and count it.
The runs go through dask.distributed (scripts/study.py: a local cluster by default,
--scheduler or --slurm for more machines); a run already done with the same settings
(out/stability/NAME/) is reused.  Writes OUT/stability.csv and OUT/stability_map.png.
"""
import argparse
import csv
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
import study  # noqa: E402

RUNS = os.path.join(ROOT, "out", "stability")
BOUND = 0.30
ALPHAS = [1e-5, 1e-4, 1e-3, 1e-2, 1e-1, 1.0]
RATIOS = [2, 5, 10, 20, 50, 100]
SCANS = ([("cfl", v) for v in (0.25, 0.5, 1.0, 1.5, 2.0)] +
         [("sound_speed_factor", v) for v in (5, 10, 15, 20)] +
         [("h_over_dx", v) for v in (0.7, 1.0, 1.5, 2.0)] +
         [("background_pressure", v) for v in (-0.01, 0.0, 0.005, 0.05)])


COMMON = ["scheme=paper", "nx=40", "richardson=0.01", "t_star_end=1.5", "stop_amplitude=0.1",
          "snapshot_every=0", "sample_every=2", "walls=ghost"]


def point(name, sets, **meta):
    """One point of the map: a study run of the base case."""
    return dict(kind="khi", name=name, case="base.ini", sets=COMMON + sets, meta=meta)


def points():
    """Every point: alpha against density ratio, then the one-parameter scans."""
    out = [point(f"alpha{al:g}_r{r}", [f"alpha={al}", f"density_ratio={r}"],
                 scan="alpha x density_ratio", alpha=al, density_ratio=r, value="")
           for r in RATIOS for al in ALPHAS]
    out += [point(f"{key}{v:g}", [f"{key}={v}"], scan=key, alpha=0.001, density_ratio=2, value=v)
            for key, v in SCANS]
    return out


def classify(run):
    """A point's class from its summary.json."""
    name = run["name"]
    s = json.load(open(study.result_path(run, RUNS)[1]))
    rate = s["growth"]["rate"]  # the library's measurement (the paper's cosh fit)
    fit = "fitted" in rate["flags"]
    G = rate["rate"] if fit else float("nan")
    ge = s["theory"]["G_e_walls"]
    err = abs(G / ge - 1) if fit else float("nan")
    noisy = any("interface noise" in w for w in s["quality"]["warnings"])
    if s["status"] != "ok":
        cls = "blew up"
    elif not fit or err > BOUND or noisy:
        cls = "stable but wrong"
    else:
        cls = "stable, accurate"
    msg = s["message"].split(";")[0] if s["status"] != "ok" else ""
    return dict(run["meta"], name=name, status=s["status"], cls=cls, G=G, G_e=ge, error=err,
                max_density_deviation=rate["max_density_deviation"], steps=s["steps"],
                message=msg)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, default=1, help="OpenMP threads per run")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    study.add_cluster_args(ap)
    a = ap.parse_args()
    study.ensure_environment()
    runs = points()
    with study.open_client(a, a.threads) as client:
        study.run_study(client, runs, RUNS, a.threads)
    rows = [classify(r) for r in runs if os.path.exists(study.result_path(r, RUNS)[1])]
    os.makedirs(a.out, exist_ok=True)
    keys = ["scan", "name", "density_ratio", "alpha", "value", "cls", "status", "G", "G_e",
            "error", "max_density_deviation", "steps", "message"]
    with open(os.path.join(a.out, "stability.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    for r in rows:
        print(f"{r['name']:<26} {r['cls']:<17} G={r['G']:.3f} err={100 * r['error']:.0f}% "
              f"dev={r['max_density_deviation']:.3f} {r['message']}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return
    colour = {"stable, accurate": "#2e8b57", "stable but wrong": "#e6a700", "blew up": "#c0392b"}
    fig, ax = plt.subplots(figsize=(7.4, 4.2))
    for cls, c in colour.items():
        sel = [r for r in rows if r["scan"] == "alpha x density_ratio" and r["cls"] == cls]
        ax.scatter([r["alpha"] for r in sel], [r["density_ratio"] for r in sel], s=160, c=c,
                   marker="s", label=cls)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("artificial viscosity alpha")
    ax.set_ylabel("density ratio")
    ax.set_title("KHI, nx = 40, Ri = 0.01: stability map")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.02, 1.0))
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "stability_map.png"), dpi=90)


if __name__ == "__main__":
    main()
