"""Run the paper's density-ratio-2 case at a small resolution from Python,
print the growth rate against linear theory, and save two plots.

    PYTHONPATH=python python examples/kh_python.py [nx] [output folder]
"""
import os
import sys

import numpy as np

import khsph
from khsph.plot import plot_amplitude, plot_snapshot

nx = int(sys.argv[1]) if len(sys.argv) > 1 else 40
out = sys.argv[2] if len(sys.argv) > 2 else "out/python"
os.makedirs(out, exist_ok=True)

with khsph.System(nx=nx, density_ratio=2, ri_carrier="gravity", richardson=0.01,
                  threads=2) as s:
    s.setup_khi()
    ts, amp = [], []
    while s.t_star < 0.8:
        ts.append(s.t_star)
        amp.append(s.diag("amplitude"))
        s.step(4)
    ge = s.linear_growth()
    g, t0, t1 = khsph.fit_growth(ts, amp, amp[0], 0.05, model="cosh")
    print(f"nx = {nx}: fitted G = {g:.4f} over t* {t0:.3f}..{t1:.3f}, linear theory "
          f"G_e = {ge:.4f}, error {100 * (g / ge - 1):+.1f} %")
    plot_snapshot(s, os.path.join(out, "snapshot.png"), every=2)
    plot_amplitude(ts, amp, growth=ge, path=os.path.join(out, "amplitude.png"))
    print(f"plots: {out}/snapshot.png, {out}/amplitude.png")
