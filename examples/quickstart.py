"""The README's Python example: the recommended preset on density ratio 2, Ri 0.3 by gravity, nx = 80."""
import khsph

with khsph.System(scheme="growth_rate", nx=80, density_ratio=2, ri_carrier="gravity",
                  richardson=0.3, threads=2) as s:
    s.setup_khi()
    stop = s.advance(t_star=2.0)   # the preset's stop rule ends it once the measurement is over
    g = s.growth()                 # the library's measurement of its own amplitude history
    print(f"measured G = {g['rate']:.17g} ({g['model']} fit over t* "
          f"{g['tstar_from']:.3f}..{g['tstar_to']:.3f}), stopped by {stop}")
    print(f"linear theory G_e = {g['theory']:.4f}, error {100 * (g['rate'] / g['theory'] - 1):+.2f} %")
