#!/usr/bin/env python3
"""Benchmark of libkhsph on the KHI case: prints figures and writes a CSV.

    python3 bench/run_bench.py [--repeats 3] [--out docs/performance.csv] [--quick]

For nx = 80, 150, 300; all physics ("all": gravity and surface tension carry
Ri = 0.3 half each, viscosity, XSPH) and "bare" (no gravity, no surface
tension); 1 and 2 threads.  Each configuration runs `repeats` times
(build/bench/khsph_bench); the medians are reported: particle-steps/s,
neighbour pairs/s, seconds per step, peak memory and bytes per particle, and
the seconds per pass of a profiled run.  Speed is never a test: this prints.

It also measures the machine's own ceiling for 2-thread efficiency: two
independent 1-thread copies of the nx = 150 "all" case run side by side
("co-run"), and each one's speed against a copy alone says how much two busy
cores slow each other (shared caches, memory, clock) with no parallel
overhead at all.  The 2-thread efficiency is reported against 100 % and
against that ceiling.
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BENCH = os.path.join(ROOT, "build", "bench", "khsph_bench")
PASSES = ["cells", "density", "colour", "curvature", "forces", "xsph", "integrate", "checks"]
COLS = ["nx", "threads", "physics", "particles", "steps", "seconds", "particle_steps_per_s",
        "pairs_per_s", "s_per_step", "peak_rss_mb", "bytes_per_particle"] + \
       [f"t_{p}" for p in PASSES]
STEPS = {40: 400, 80: 200, 150: 60, 300: 15}


def run(nx, threads, physics, steps):
    env = dict(os.environ)  # the caller's OpenMP wait policy (unset: the runtime's)
    out = subprocess.run([BENCH, str(nx), str(threads), physics, str(steps)], env=env,
                         capture_output=True, text=True, check=True).stdout.strip()
    vals = out.split(",")
    row = dict(zip(COLS, vals))
    for k in COLS:
        if k != "physics":
            row[k] = float(row[k])
    return row


def corun(nx, steps):
    """Two 1-thread copies started together; returns their speeds [particle-steps/s]."""
    env = dict(os.environ)  # the caller's OpenMP wait policy (unset: the runtime's)
    cmd = [BENCH, str(nx), "1", "all", str(steps)]
    procs = [subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, text=True) for _ in range(2)]
    speeds = []
    for p in procs:
        out, _ = p.communicate()
        if p.returncode != 0:
            sys.exit(f"co-run copy failed: {' '.join(cmd)}")
        speeds.append(float(dict(zip(COLS, out.strip().split(",")))["particle_steps_per_s"]))
    return speeds


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "performance.csv"))
    ap.add_argument("--quick", action="store_true", help="nx = 40 and 80 only, 1 repeat")
    ap.add_argument("--corun-out", default=os.path.join(ROOT, "docs", "corun.csv"))
    a = ap.parse_args()
    if not os.path.exists(BENCH):
        sys.exit(f"{BENCH} not found: build first (./scripts/test.sh or meson compile -C build)")
    sizes = [40, 80] if a.quick else [80, 150, 300]
    reps = 1 if a.quick else a.repeats
    rows = []
    print(f"{'nx':>4} {'thr':>3} {'physics':>7} {'Mpart-steps/s':>13} {'Mpairs/s':>9} "
          f"{'ms/step':>8} {'MB':>6} {'B/part':>7}   per-pass seconds (median of {reps})")
    for nx in sizes:
        for physics in ("all", "bare"):
            for threads in (1, 2):
                runs = [run(nx, threads, physics, STEPS[nx]) for _ in range(reps)]
                med = {k: (statistics.median(r[k] for r in runs) if k != "physics" else physics)
                       for k in COLS}
                rows.append(med)
                passes = " ".join(f"{p}={med['t_' + p]:.3f}" for p in PASSES if med["t_" + p] > 0)
                print(f"{nx:>4} {threads:>3} {physics:>7} {med['particle_steps_per_s'] / 1e6:>13.3f} "
                      f"{med['pairs_per_s'] / 1e6:>9.1f} {1e3 * med['s_per_step']:>8.2f} "
                      f"{med['peak_rss_mb']:>6.1f} {med['bytes_per_particle']:>7.0f}   {passes}")
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLS)
        w.writeheader()
        w.writerows(rows)
    print(f"\nwritten: {a.out}")
    cnx = 80 if a.quick else 150
    alone, pair = [], []
    for _ in range(reps):  # alternate, so drifts of a noisy machine hit both
        alone.append(run(cnx, 1, "all", STEPS[cnx])["particle_steps_per_s"])
        pair.extend(corun(cnx, STEPS[cnx]))
    ceiling = statistics.median(pair) / statistics.median(alone)
    with open(a.corun_out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["nx", "alone_particle_steps_per_s", "corun_particle_steps_per_s", "ceiling"])
        w.writerow([cnx, statistics.median(alone), statistics.median(pair), ceiling])
    print(f"co-run, nx = {cnx}: a 1-thread copy alone {statistics.median(alone) / 1e6:.3f} M, "
          f"beside a second copy {statistics.median(pair) / 1e6:.3f} M: ceiling for 2-thread "
          f"efficiency {ceiling:.1%} (medians of {reps} alone, {2 * reps} co-run; {a.corun_out})")
    for nx in sizes:
        one = next(r for r in rows if r["nx"] == nx and r["physics"] == "all" and r["threads"] == 1)
        two = next(r for r in rows if r["nx"] == nx and r["physics"] == "all" and r["threads"] == 2)
        bare = next(r for r in rows if r["nx"] == nx and r["physics"] == "bare" and r["threads"] == 1)
        eff = two['particle_steps_per_s'] / (2 * one['particle_steps_per_s'])
        rel = f" ({eff / ceiling:.1%} of the co-run ceiling)" if nx == cnx else ""
        print(f"nx = {nx}: 2-thread efficiency {eff:.1%}{rel}; "
              f"bare/all speed {bare['particle_steps_per_s'] / one['particle_steps_per_s']:.2f}x")


if __name__ == "__main__":
    main()
