#!/usr/bin/env bash
# compare.sh -- two builds of libkhsph side by side on the KHI benchmark.
#
#   bench/compare.sh OLD_BUILD NEW_BUILD [ROUNDS] [NX] [STEPS] [THREADS]
#
# OLD_BUILD and NEW_BUILD are meson build folders (each with bench/khsph_bench);
# defaults: 7 rounds of nx = 150, 60 steps, 1 thread, all physics.  The two
# builds run one after the other in every round (old, new, then new, old in
# the next round), so a slow spell of a shared machine hits both alike.  It
# prints, for each build, the median over the rounds of particle-steps/s, of
# the peak memory per particle and of each pass's seconds, and the median of
# the per-round ratios new/old (the figure to quote: both runs of a round saw
# the same machine), and the best round of each (the least disturbed run).
# The OpenMP wait policy is the caller's (OMP_WAIT_POLICY; unset: the
# runtime's default).  Speed is never a test: this prints.
set -euo pipefail
if [ $# -lt 2 ]; then
    sed -n '3,15p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
fi
old=$1 new=$2 rounds=${3:-7} nx=${4:-150} steps=${5:-60} threads=${6:-1}
for b in "$old" "$new"; do
    if [ ! -x "$b/bench/khsph_bench" ]; then
        echo "compare.sh: $b/bench/khsph_bench not found (build it: meson compile -C $b)" >&2
        exit 2
    fi
done
out=$(mktemp)
trap 'rm -f "$out"' EXIT
# OMP_WAIT_POLICY as the caller sets it; unset (the runtime's default: idle
# threads spin a while, then sleep) is what runs use
for ((r = 0; r < rounds; r++)); do
    if ((r % 2 == 0)); then order="old new"; else order="new old"; fi
    for which in $order; do
        if [ "$which" = old ]; then b=$old; else b=$new; fi
        printf '%s,%d,' "$which" "$r" >>"$out"
        "$b/bench/khsph_bench" "$nx" "$threads" all "$steps" >>"$out"
        echo >>"$out"
    done
done
python3 - "$out" "$old" "$new" "$nx" "$steps" "$threads" <<'EOF'
import statistics
import sys

path, old, new, nx, steps, threads = sys.argv[1:]
passes = ["cells", "density", "colour", "curvature", "forces", "xsph", "integrate", "checks"]
rows = {"old": {}, "new": {}}
for line in open(path):
    f = line.strip().split(",")
    if len(f) < 13:
        continue
    which, rnd = f[0], int(f[1])
    v = f[2:]
    rows[which][rnd] = {"speed": float(v[6]), "bytes": float(v[10]),
                        **{p: float(x) for p, x in zip(passes, v[11:19])}}
med = {w: {k: statistics.median(r[k] for r in rows[w].values()) for k in rows[w][0]}
       for w in rows}
ratio = statistics.median(rows["new"][r]["speed"] / rows["old"][r]["speed"] for r in rows["old"])
print(f"nx = {nx}, {steps} steps, {threads} thread(s), all physics; {len(rows['old'])} rounds")
print(f"old: {old}\nnew: {new}")
print(f"{'':24s}{'old':>12s}{'new':>12s}{'new/old':>10s}")
best = {w: max(r["speed"] for r in rows[w].values()) for w in rows}
print(f"{'particle-steps/s':24s}{med['old']['speed']:12.4g}{med['new']['speed']:12.4g}"
      f"{ratio:10.3f}  (median of the rounds' ratios)")
print(f"{'  best of the rounds':24s}{best['old']:12.4g}{best['new']:12.4g}"
      f"{best['new'] / best['old']:10.3f}")
print(f"{'bytes per particle':24s}{med['old']['bytes']:12.0f}{med['new']['bytes']:12.0f}"
      f"{med['new']['bytes'] / med['old']['bytes']:10.3f}")
for p in passes:
    o, n = med["old"][p], med["new"][p]
    print(f"{'s in ' + p:24s}{o:12.4f}{n:12.4f}{(n / o if o > 0 else float('nan')):10.3f}")
EOF
