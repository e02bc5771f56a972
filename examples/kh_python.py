"""The recommended preset from Python: density ratio 2, Ri = 0.3 by gravity,
the library's measured growth rate against linear theory, and two plots.

    python examples/kh_python.py [nx] [output folder]
"""
import os
import sys

import khsph
from khsph.plot import plot_amplitude, plot_snapshot

nx = int(sys.argv[1]) if len(sys.argv) > 1 else 80
out = sys.argv[2] if len(sys.argv) > 2 else "out/python"
os.makedirs(out, exist_ok=True)

with khsph.System(scheme="growth_rate", nx=nx, density_ratio=2, ri_carrier="gravity",
                  richardson=0.3, threads=2) as s:
    s.setup_khi()
    stop = s.advance(t_star=2.0)   # the preset's stop rule ends the run once it is measured
    g = s.growth()                 # the library's measurement of its own amplitude history
    print(f"nx = {nx}: measured G = {g['rate']:.4f} ({g['model']} fit over t* "
          f"{g['tstar_from']:.3f}..{g['tstar_to']:.3f}), linear theory G_e = {g['theory']:.4f}, "
          f"error {100 * (g['rate'] / g['theory'] - 1):+.2f} % (stopped by {stop})")
    h = s.history()
    plot_snapshot(s, os.path.join(out, "snapshot.png"), every=2)
    plot_amplitude(h["tstar"], h["amplitude"], growth=g["theory"], model=g["model"],
                   zeta0=s.get("zeta0") * s.get("height"), g0=khsph.growth_rate(2, 0.0),
                   path=os.path.join(out, "amplitude.png"))
    print(f"plots: {out}/snapshot.png, {out}/amplitude.png")
