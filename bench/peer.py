#!/usr/bin/env python3
"""Side by side with a peer: PySPH's khi_sy11 example (the paper's scheme,
`--scheme shadloo`) and libkhsph's matched case, in the same session.

    python3 bench/peer.py [--threads 1 2] [--repeats 3] [--pysph-python PY]

Matched case: 80 x 80 fluid particles (dx = 1/80), quintic spline with
h = dx, c0 = 10 m/s, fixed dt = 2.8125e-4 s, to t = 0.5 s (1778 steps), all
physics on in ours (density ratio 2, Ri = 0.3 split between gravity and
surface tension, viscosity, XSPH).  PySPH's example also carries 6 layers of
wall particles (7360 particles in all); throughput is reported per fluid
particle for both codes and, for PySPH, also per stored particle.  As
shipped, the PySPH example gives both phases the same mass: this is a speed
reference, not an accuracy one.  PySPH is run with --openmp and
OMP_NUM_THREADS; its own log gives the solver time ("Run took"), which
excludes its set-up and code generation, as our figure excludes set-up.
When PySPH is not importable by PY (default: this python), it is skipped
with a message.
"""
import argparse
import glob
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BENCH = os.path.join(ROOT, "build", "bench", "khsph_bench")
FLUID = 80 * 80
STEPS = 1778  # 0.5 s / 2.8125e-4 s
PEER_TOTAL = 7360


def ours(threads):
    env = dict(os.environ)  # the caller's OpenMP wait policy (unset: the runtime's)
    out = subprocess.run([BENCH, "80", str(threads), "all", str(STEPS), "sound_speed=10",
                          "dt=2.8125e-4", "kernel=quintic", "h_over_dx=1"],
                         env=env, capture_output=True, text=True, check=True).stdout
    return float(out.split(",")[5])


def peer_example(py):
    code = ("import os, pysph; print(os.path.join(os.path.dirname(pysph.__file__), "
            "'examples', 'surface_tension', 'khi_sy11.py'))")
    r = subprocess.run([py, "-c", code], capture_output=True, text=True)
    if r.returncode != 0:
        return None
    path = r.stdout.strip()
    return path if os.path.exists(path) else None


def peer(py, example, threads, outdir):
    """Solver seconds from PySPH's log (excludes set-up and compilation)."""
    env = dict(os.environ, OMP_NUM_THREADS=str(threads))
    cmd = [py, example, "--openmp", "--scheme", "shadloo", "--tf", "0.5",
           "--disable-output", "-d", outdir, "-q"]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    for log in glob.glob(os.path.join(outdir, "*.log")):
        for line in open(log):
            if "Run took:" in line:
                return float(line.split("Run took:")[1].split()[0])
    return wall


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=3, help="runs of ours per thread count")
    ap.add_argument("--peer-repeats", type=int, default=1,
                    help="runs of PySPH per thread count (each takes minutes)")
    ap.add_argument("--pysph-python", default=sys.executable)
    a = ap.parse_args()
    example = peer_example(a.pysph_python)
    if example is None:
        print(f"PySPH is not importable by {a.pysph_python}: skipping the peer "
              "(pip install pysph; version 1.0b2 needs cython<3), timing ours only.")
    print(f"{'threads':>7} {'ours s':>8} {'ours Mfluid-steps/s':>20} {'PySPH s':>9} "
          f"{'PySPH kfluid-steps/s':>21} {'PySPH kall-steps/s':>19} {'ratio':>7}")
    for th in a.threads:
        t_ours = statistics.median(ours(th) for _ in range(a.repeats))
        line = f"{th:>7} {t_ours:>8.3f} {FLUID * STEPS / t_ours / 1e6:>20.3f}"
        if example:
            with tempfile.TemporaryDirectory() as d:
                t_peer = statistics.median(peer(a.pysph_python, example, th, d)
                                           for _ in range(a.peer_repeats))
            line += (f" {t_peer:>9.2f} {FLUID * STEPS / t_peer / 1e3:>21.1f} "
                     f"{PEER_TOTAL * STEPS / t_peer / 1e3:>19.1f} {t_peer / t_ours:>6.1f}x")
        print(line)
    print("ratio = PySPH solver time / ours on the same case and thread count "
          "(both exclude set-up)")


if __name__ == "__main__":
    main()
