#!/usr/bin/env bash
# Builds libkhsph and runs the demo case (examples/cases/demo.ini: density
# ratio 2, Ri = 0.3 by gravity, 80 x 80 particles, 2 threads) twice through
# khsph-run, once with each preset: scheme = paper (the published scheme and
# start) and scheme = growth_rate (the library's default, for growth rates).
# Prints each one's measured growth rate against linear theory and its wall
# time, side by side.  Installs what it needs first (see scripts/setup.sh).
# Output: out/demo/paper and out/demo/growth_rate.
set -euo pipefail
. "$(dirname "$0")/setup.sh"
khsph_install_system
khsph_install_python
khsph_configure
out=$KHSPH_ROOT/out/demo
rm -rf "$out"
for scheme in paper growth_rate; do
    echo "== scheme = $scheme"
    "$KHSPH_BUILD/tools/khsph-run" "$KHSPH_ROOT/examples/cases/demo.ini" --set scheme=$scheme \
        --out "$out/$scheme" --progress
done
echo
python3 - "$out" <<'PY'
import json, os, sys
print(f"{'preset':<12} {'model':<6} {'measured G':>10} {'theory G_e':>10} {'error':>8} "
      f"{'t* reached':>10} {'wall s':>7}  stopped by")
for scheme in ("paper", "growth_rate"):
    s = json.load(open(os.path.join(sys.argv[1], scheme, "summary.json")))
    g = s["growth"]["rate"]
    err = (f"{100 * (g['rate'] / g['theory'] - 1):+.1f} %" if g["rate"] is not None
           else "no rate")
    rate = f"{g['rate']:.4f}" if g["rate"] is not None else "-"
    print(f"{scheme:<12} {g['model']:<6} {rate:>10} {g['theory']:>10.4f} {err:>8} "
          f"{s['tstar']:>10.3f} {s['wall_seconds']:>7.1f}  {s['stop']}")
PY
