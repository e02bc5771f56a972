"""state_hash.py -- a hash of the particle state after a number of steps.

    KHSPH_LIBRARY=BUILD/lib/libkhsph.so PYTHONPATH=python \
        python3 bench/state_hash.py [STEPS] [THREADS,...]

Runs five cases (the paper preset with Ri split between gravity and surface
tension; growth_rate at density ratio 10; shear_layer with Ri carried by
surface tension; the paper preset with the Wendland kernel and h = 1.6 dx;
the paper preset with reflecting walls and no XSPH),
each on every thread count given (default 1,2), for STEPS steps (default 100),
and prints one line per case and thread count: the SHA-256 of x, y, vx, vy,
density and pressure in particle-id order, and that of the amplitude history
the library sampled (every column, a sample every step).  Two builds that print the same
lines give the same results bit for bit: the check an optimisation must pass.
"""
import hashlib
import sys

import numpy as np

import khsph

CASES = {
    "paper_split": dict(scheme="paper", nx=60, density_ratio=2, ri_carrier="split",
                        richardson=0.5),
    "growth_rate_r10": dict(scheme="growth_rate", nx=60, density_ratio=10,
                            ri_carrier="gravity", richardson=0.5),
    "shear_layer_sigma": dict(scheme="shear_layer", nx=60, density_ratio=5,
                              ri_carrier="sigma", richardson=0.5),
    "paper_wendland": dict(scheme="paper", nx=50, density_ratio=5, ri_carrier="gravity",
                           richardson=0.3, kernel="wendland2", h_over_dx=1.6),
    "paper_reflect": dict(scheme="paper", nx=50, density_ratio=2, ri_carrier="split",
                          richardson=0.5, walls="reflect", xsph_epsilon=0.0),
}
FIELDS = ["x", "y", "vx", "vy", "density", "pressure"]


def state_hash(params, steps, threads):
    with khsph.System(threads=threads, sample_every=1, **params) as s:
        s.setup_khi()
        s.step(steps)
        order = np.argsort(np.asarray(s.field("id")))
        h = hashlib.sha256()
        for name in FIELDS:
            h.update(np.ascontiguousarray(np.asarray(s.field(name))[order]).tobytes())
        g = hashlib.sha256()
        for column in khsph.HISTORY_COLUMNS:
            g.update(s.history(column).tobytes())
        return f"state {h.hexdigest()[:16]} history {g.hexdigest()[:16]}"


def main(argv):
    steps = int(argv[1]) if len(argv) > 1 else 100
    threads = [int(t) for t in argv[2].split(",")] if len(argv) > 2 else [1, 2]
    for name, params in CASES.items():
        for t in threads:
            print(f"{name:18s} threads {t}: {state_hash(params, steps, t)}", flush=True)


if __name__ == "__main__":
    main(sys.argv)
