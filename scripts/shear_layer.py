#!/usr/bin/env python3
"""How sharp the shear layer stays: the mean x-velocity across the interface,
measured from the interface (not from y = H/2), and its momentum thickness.

    PYTHONPATH=python python3 scripts/shear_layer.py [KEY=VALUE ...] [--times 0,0.3,0.6,1]
        [--profile T]

KEY=VALUE are library parameters (defaults: density ratio 2, Ri carried by gravity, nx = 40).
At each t* the interface height eta(x) is the heavy volume per column of width 2 dx; every
particle gets s = y - eta(its column); u(s) is the mean vx in bins of dx, and the momentum
thickness theta = sum (1/4 - u^2) ds (U = 0.5: theta = 0 for a vortex sheet, delta / 6 for a
linear layer of thickness delta).  --profile T prints u(s), the heavy fraction and rms vy per
bin at t* = T.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                "python"))
import khsph  # noqa: E402


def profile(s, nx):
    x, y, vx, vy, ph = (s.field(n, copy=True) for n in ("x", "y", "vx", "vy", "phase"))
    ncol = nx // 2
    col = np.minimum((x * ncol / s.get("length")).astype(int), ncol - 1)
    dx = s.get("length") / nx
    eta = np.bincount(col, weights=(ph == 2).astype(float), minlength=ncol) * dx * dx / (
        s.get("length") / ncol)
    sd = y - eta[col]
    rows = []
    for b in range(-int(0.3 / dx), int(0.3 / dx)):
        m = (sd >= b * dx) & (sd < (b + 1) * dx)
        if m.any():
            rows.append((b, m.sum(), vx[m].mean(), np.mean(ph[m] == 2),
                         np.sqrt(np.mean(vy[m] ** 2))))
    u = np.array([r[2] for r in rows]) / (2 * s.get("velocity"))
    theta = np.sum(0.25 - u * u) * dx
    return theta, rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("params", nargs="*")
    ap.add_argument("--times", default="0,0.3,0.6,1")
    ap.add_argument("--profile", type=float)
    a = ap.parse_args()
    kw = dict(density_ratio=2, ri_carrier="gravity", nx=40, threads=2)
    for p in a.params:
        k, v = p.split("=", 1)
        try:
            kw[k] = float(v)
        except ValueError:
            kw[k] = v
    nx = int(kw["nx"])
    times = sorted(set([float(t) for t in a.times.split(",")] +
                       ([a.profile] if a.profile is not None else [])))
    with khsph.System(**kw) as s:
        s.setup_khi()
        print(" ".join(f"{k}={v}" for k, v in kw.items()))
        for t in times:
            s.advance(t_star=t)
            theta, rows = profile(s, nx)
            print(f"t* = {t:.2f}: theta = {theta:.4f} H, amplitude = {s.diag('amplitude'):.4f} H")
            if a.profile is not None and abs(t - a.profile) < 1e-12:
                print("  s/dx  particles  mean vx   heavy fraction  rms vy")
                for b, n, u, fh, rv in rows:
                    if abs(b) <= 8:
                        print(f"  {b:+4d}  {n:9d}  {u:+.3f}    {fh:.2f}            {rv:.3f}")


if __name__ == "__main__":
    main()
