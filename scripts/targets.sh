#!/usr/bin/env bash
# Targeted runs of a preset at the paper's 150 x 150 for the accuracy targets of issues 5 and 8
# (a subset of reproduce.py --full --scheme SCHEME that stops once the fit window is passed; the
# full study runs each case on for eq. 22).
#   bash scripts/targets.sh RATIO:RI [RATIO:RI ...]       e.g. bash scripts/targets.sh 2:0.8 10:0.3
#   SCHEME=flow bash scripts/targets.sh RATIO:RI ...
# SCHEME: eigenmode (default; window zeta0..0.03 H, stopped at 0.035 H or t* = 3) or flow
# (window 0.002..0.02 H up to the roughness limit, stopped at 0.025 H, a roughness of 0.5 dx
# or t* = 2).  Results: out/targets/[flow-]rRATIO_riRI/summary.json
# (growth.rate against theory.G_e_walls); a finished run is not repeated.  Prints one line per case.
set -eu
cd "$(dirname "$0")/.."
scheme=${SCHEME:-eigenmode}
case $scheme in
    eigenmode) prefix="" stop=0.035 tend=3 extra="" ;;
    flow) prefix="flow-" stop=0.025 tend=2 extra="--set stop_roughness=0.5" ;;
    *) echo "targets.sh: SCHEME '$scheme' is not eigenmode or flow" >&2; exit 2 ;;
esac
for c in "$@"; do
    r=${c%%:*} ri=${c##*:} d=out/targets/${prefix}r${r}_ri${ri}
    if [ ! -f "$d/summary.json" ]; then
        OMP_WAIT_POLICY=PASSIVE build/tools/khsph-run examples/cases/base.ini --quiet --out "$d" \
            --set scheme="$scheme" --set density_ratio="$r" --set richardson="$ri" \
            --set stop_amplitude="$stop" --set t_star_end="$tend" --set snapshot_every=0 \
            --set sample_every=2 $extra || true
    fi
    python3 - "$d/summary.json" "$r" "$ri" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
import math
g, ge = s["growth"]["rate"], s["theory"]["G_e_walls"]
G = g["G"] if g else float("nan")
if ge > 0:
    vs = f"theory {ge:.4f}, error {100 * (G / ge - 1):+.1f} %"
else:  # the stable side: the flow preset's signed rate is -Omega
    r, ri = float(sys.argv[2]), float(sys.argv[3])
    om = 2 * math.pi * math.sqrt(r) / (1 + r) * math.sqrt(max(ri * math.tanh(math.pi) - 1, 0))
    vs = f"stable: Omega theory {om:.4f}, fitted {-G:.4f} ({100 * (-G / om - 1):+.1f} %)"
print(f"ratio {sys.argv[2]:>3} Ri {sys.argv[3]:>4}: G = {G:.4f}, {vs}, status {s['status']}, "
      f"t* {s['tstar']:.2f}, {s['wall_seconds']:.0f} s")
PY
done
