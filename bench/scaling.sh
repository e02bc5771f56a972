#!/usr/bin/env bash
# scaling.sh -- 2-thread efficiency of one build against the machine's ceiling.
#
#   bench/scaling.sh BUILD [ROUNDS] [NX] [STEPS]
#
# Each round runs, one after the other: the case on 1 thread alone, on 2
# threads, and two 1-thread copies side by side (the co-run: what two busy
# cores give each other with no parallel overhead at all: shared caches,
# memory, clock, and the other tenants of a shared machine).  Defaults: 9
# rounds of nx = 150, 60 steps, all physics.  Prints the medians over the
# rounds of the per-round ratios: efficiency = speed(2 threads) / (2 speed(1
# thread)), ceiling = speed(co-run copy) / speed(alone), and efficiency /
# ceiling (the share of the reachable speed-up the threads reach).  Speed is
# never a test: this prints.
set -euo pipefail
if [ $# -lt 1 ]; then
    sed -n '3,14p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
fi
b=$1 rounds=${2:-9} nx=${3:-150} steps=${4:-60}
bench=$b/bench/khsph_bench
if [ ! -x "$bench" ]; then
    echo "scaling.sh: $bench not found (build it: meson compile -C $b)" >&2
    exit 2
fi
# libgomp's idle threads sleep (PASSIVE, the default here), spin (ACTIVE), or spin a
# while, then sleep (default: the runtime's own policy, OMP_WAIT_POLICY unset)
export OMP_WAIT_POLICY=${OMP_WAIT_POLICY:-PASSIVE}
if [ "$OMP_WAIT_POLICY" = default ]; then unset OMP_WAIT_POLICY; fi
speed() { "$bench" "$nx" "$1" all "$steps" | cut -d, -f7; }
out=$(mktemp)
trap 'rm -f "$out"' EXIT
for ((r = 0; r < rounds; r++)); do
    one=$(speed 1)
    two=$(speed 2)
    pair=$( (speed 1 &
        speed 1 &
        wait) | tr '\n' ' ')
    echo "$one $two $pair" >>"$out"
done
python3 - "$out" "$b" "$nx" "$steps" <<'EOF'
import statistics
import sys

path, build, nx, steps = sys.argv[1:]
eff, ceil, rel, one, two = [], [], [], [], []
for line in open(path):
    a, t, p, q = map(float, line.split())
    e, c = t / (2 * a), (p + q) / 2 / a
    eff.append(e), ceil.append(c), rel.append(e / c), one.append(a), two.append(t)
m = statistics.median
print(f"{build}: nx = {nx}, {steps} steps, all physics; {len(eff)} rounds")
print(f"1 thread {m(one) / 1e6:.3f} M, 2 threads {m(two) / 1e6:.3f} M particle-steps/s (medians)")
print(f"efficiency {m(eff):.3f}, co-run ceiling {m(ceil):.3f}, "
      f"efficiency / ceiling {m(rel):.3f} (medians of the rounds' ratios)")
EOF
