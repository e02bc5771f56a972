#!/usr/bin/env bash
# scaling.sh -- 2-thread efficiency of one build against the machine's ceiling.
#
#   bench/scaling.sh BUILD [ROUNDS] [NX] [STEPS]
#
# Each round runs, one after the other: the case on 1 thread alone, two
# 1-thread copies side by side (the co-run: what two busy cores give each
# other with no parallel overhead at all: shared caches, memory, clock, and
# the other tenants of a shared machine), and the case on 2 threads under each
# of libgomp's wait policies: the runtime's default (OMP_WAIT_POLICY unset:
# idle threads spin a while, then sleep; what khsph-run, Python and the study
# engine run with unless the caller sets it), PASSIVE (they sleep at once) and
# ACTIVE (they spin).  Defaults: 9 rounds of nx = 150, 60 steps, all physics.
# Prints the medians over the rounds of the per-round ratios: efficiency =
# speed(2 threads) / (2 speed(1 thread)), ceiling = speed(co-run copy) /
# speed(alone), and efficiency / ceiling (the share of the reachable speed-up
# the threads reach).  Speed is never a test: this prints.
set -euo pipefail
if [ $# -lt 1 ]; then
    sed -n '3,17p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
fi
b=$1 rounds=${2:-9} nx=${3:-150} steps=${4:-60}
bench=$b/bench/khsph_bench
if [ ! -x "$bench" ]; then
    echo "scaling.sh: $bench not found (build it: meson compile -C $b)" >&2
    exit 2
fi
unset OMP_WAIT_POLICY
speed() { "$bench" "$nx" "$1" all "$steps" | cut -d, -f7; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for ((r = 0; r < rounds; r++)); do
    one=$(speed 1)
    pair=$( (speed 1 &
        speed 1 &
        wait) | tr '\n' ' ')
    two=$(speed 2)
    passive=$(OMP_WAIT_POLICY=PASSIVE speed 2)
    active=$(OMP_WAIT_POLICY=ACTIVE speed 2)
    echo "$one $pair $two $passive $active" >>"$out"
done
python3 - "$out" "$b" "$nx" "$steps" <<'PY'
import statistics
import sys

path, build, nx, steps = sys.argv[1:]
m = statistics.median
rows = [list(map(float, line.split())) for line in open(path)]
one = [r[0] for r in rows]
ceil = [(r[1] + r[2]) / 2 / r[0] for r in rows]
print(f"{build}: nx = {nx}, {steps} steps, all physics; {len(rows)} rounds")
print(f"1 thread {m(one) / 1e6:.3f} M particle-steps/s, co-run ceiling {m(ceil):.3f} (medians)")
for col, policy in ((3, "default"), (4, "PASSIVE"), (5, "ACTIVE")):
    two = [r[col] for r in rows]
    eff = [r[col] / (2 * r[0]) for r in rows]
    rel = [e / c for e, c in zip(eff, ceil)]
    print(f"2 threads, {policy:7s} waits: {m(two) / 1e6:.3f} M, efficiency {m(eff):.3f}, "
          f"efficiency / ceiling {m(rel):.3f} (medians of the rounds' ratios)")
PY
