#!/usr/bin/env bash
# Builds libkhsph and runs the paper's density-ratio-2 KHI case (Ri = 0.01,
# carried by gravity) at 80 x 80 particles to t* = 1 on 2 threads through
# khsph-run (about a minute), then prints the amplitude history and the
# growth rates against linear theory from the run's summary.json.
# Installs what it needs first (see scripts/setup.sh).  Output: out/demo/.
set -euo pipefail
. "$(dirname "$0")/setup.sh"
khsph_install_system
khsph_install_python
khsph_configure
out=$KHSPH_ROOT/out/demo
rm -rf "$out"
"$KHSPH_BUILD/tools/khsph-run" "$KHSPH_ROOT/examples/cases/demo.ini" --out "$out" --progress
echo
echo "amplitude history ($out/amplitude.csv):"
awk -F, 'NR == 1 { printf "%8s %10s %12s %12s\n", "t*", "zeta/H", "halfheight/H", "rho dev"; next }
         $3 >= next_t { printf "%8.3f %10.5f %12.5f %12.2e\n", $3, $4, $5, $9; next_t = $3 + 0.1 }' \
    "$out/amplitude.csv"
echo
python3 - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
g, th = s["growth"], s["theory"]
print(f"status: {s['status']}  steps: {s['steps']}  wall: {s['wall_seconds']:.1f} s  "
      f"particle-steps/s: {s['particle_steps_per_second']:.3g}")
print(f"density ratio {s['parameters']['density_ratio']:g}, Ri {s['richardson']:g}: "
      f"linear theory G_e = {th['G_e']:.4f} (walls at H/2: {th['G_e_walls']:.4f})")
c = g["fit_cosh"]
if c:
    print(f"fitted G (a e^Gt* + b e^-Gt*, t* {c['tstar_from']:.3f}..{c['tstar_to']:.3f}) = {c['G']:.4f}, "
          f"{100 * (c['G'] / th['G_e_walls'] - 1):+.1f} % against theory")
if g["eq22"]:
    print(f"paper's eq. 22 at zeta = {g['eq22']['level']:g} H: G_n = {g['eq22']['G_n']:.4f} "
          f"(a secant, about 1.245 G_e = {1.245 * th['G_e_walls']:.3f} expected for this start)")
PY
