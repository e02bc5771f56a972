#!/usr/bin/env python3
"""Fig. 3a side by side: the fitted growth rate of both presets at the paper's 150 x 150
against linear theory with the walls, from the committed full studies.

    python3 scripts/fig3a_side_by_side.py [--out docs/fig3a.png]

Reads docs/validation/full-paper/fig3a.csv and docs/validation/full-growth_rate/fig3a.csv
(python3 scripts/reproduce.py --full [--scheme growth_rate] makes them)."""
import argparse
import csv
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))


def rows(scheme):
    path = os.path.join(ROOT, "docs", "validation", f"full-{scheme}", "fig3a.csv")
    with open(path) as f:
        return [r for r in csv.DictReader(f) if r["carrier"] == "gravity"]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "fig3a.png"))
    a = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    import khsph
    colours = {2: "C0", 5: "C1", 10: "C2"}
    ri_t = np.linspace(0, 1 / np.tanh(np.pi), 300)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, scheme in zip(axes, ("paper", "growth_rate")):
        data = rows(scheme)
        for r in (2, 5, 10):
            ax.plot(ri_t, [khsph.growth_rate(r, x) for x in ri_t], "-", color=colours[r], lw=1,
                    label=f"theory, ratio {r}")
            pts = sorted((float(x["ri"]), float(x["G_fit"])) for x in data
                         if int(x["ratio"]) == r and x["G_fit"] != "nan" and float(x["ri"]) <= 1.05)
            ax.plot([p[0] for p in pts], [max(p[1], 0.0) for p in pts], "o", color=colours[r],
                    ms=4, label=f"SPH, ratio {r}")
        ax.set_title(f"scheme = {scheme}, 150 x 150", fontsize=10)
        ax.set_xlabel("Ri (carried by gravity)")
        ax.set_ylim(bottom=0)
    axes[0].set_ylabel("growth rate G = Im(w) H / |U1 - U2|")
    axes[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.out, dpi=80)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
