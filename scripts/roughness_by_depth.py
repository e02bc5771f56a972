#!/usr/bin/env python3
"""Where a fluid's grid-scale roughness lives: by depth, over time.

The library's roughness (history column `roughness`, KHSPH_DIAG_ROUGHNESS) is
the heavy volume's Fourier modes nx/8 .. nx/4 summed over every heavy
particle, so it registers the lattice's disorder anywhere in the heavy fluid,
not only at the interface.  This script runs a case and, every --every t*,
prints that same measure (the library's, through khsph.Snapshot) for the heavy
particles of each group of --rows lattice rows, grouped by the row each
particle started in (bottom wall first, the interface last), and the total.
With --fluid light the same measure is taken of the light particles of each
group of the light fluid's rows (the interface first, the top wall last), as
if they were the heavy volume; the total stays the library's.

    python3 scripts/roughness_by_depth.py --set scheme=shear_layer_rate \
        --set density_ratio=5 --set richardson=0.4 --t-end 3.2
    # 150 x 150, 70 s on 2 cores; docs/validation.md, "What ends the windows"

Output: one CSV line per time: tstar, total, then each group's roughness in dx.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import khsph  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="a library parameter (repeatable); defaults: 150 x 150, gravity "
                         "carries Ri, the shear layer 0.05 H thick, no stop rule")
    ap.add_argument("--t-end", type=float, default=3.0, help="last t* (default 3)")
    ap.add_argument("--every", type=float, default=0.2, help="t* between lines (default 0.2)")
    ap.add_argument("--rows", type=int, default=0,
                    help="lattice rows per group (default: the heavy rows in 10 groups)")
    ap.add_argument("--fluid", choices=("heavy", "light"), default="heavy",
                    help="whose rows are grouped (default heavy)")
    ap.add_argument("--threads", type=int, default=2)
    a = ap.parse_args()
    params = dict(nx=150, ri_carrier="gravity", shear_thickness=0.05, stop_amplitude=0,
                  stop_roughness=0, threads=a.threads)
    for item in a.set:
        key, sep, value = item.partition("=")
        if not sep:
            ap.error(f"--set {item!r}: expected KEY=VALUE")
        params[key] = value  # the library reads number text and choice names alike
    s = khsph.System(**params).setup_khi()
    nx, L, H = int(s.get("nx")), s.get("length"), s.get("height")
    dx = L / nx
    ids = np.asarray(s.field("id", copy=True)).astype(int)
    row = np.empty(ids.size, int)
    row[ids] = np.floor(np.asarray(s.field("y", copy=True)) / dx).astype(int)
    heavy_rows = int(row[ids[np.asarray(s.field("phase", copy=True)) == 2]].max()) + 1
    first, last = (0, heavy_rows) if a.fluid == "heavy" else (heavy_rows, int(row.max()) + 1)
    phase = 2 if a.fluid == "heavy" else 1
    per = a.rows if a.rows > 0 else max(1, (last - first) // 10)
    groups = [(g, min(g + per, last)) for g in range(first, last, per)]
    print("tstar,total," + ",".join(f"rows_{g0}_{g1 - 1}" for g0, g1 in groups))
    snap_params = {"nx": nx, "length": L, "height": H}
    t = 0.0
    while t < a.t_end - 1e-12:
        t = min(a.t_end, t + a.every)
        s.advance(t_star=t)
        fields = {k: np.asarray(s.field(k)) for k in ("x", "y", "density", "mass", "phase")}
        r = row[np.asarray(s.field("id")).astype(int)]
        mine = fields["phase"] == phase
        out = [s.diag("roughness") / dx]
        for g0, g1 in groups:
            f = dict(fields)
            f["phase"] = np.where(mine & (r >= g0) & (r < g1), 2, 1)
            out.append(khsph.Snapshot.from_arrays(t_star=t, params=snap_params, **f).roughness()
                       / dx)
        print(f"{s.t_star:.3f}," + ",".join(f"{v:.3e}" for v in out), flush=True)


if __name__ == "__main__":
    main()
