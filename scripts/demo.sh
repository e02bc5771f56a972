#!/usr/bin/env bash
# Builds libkhsph and runs the paper's density-ratio-2 KHI case (Ri = 0.01,
# carried by gravity) at 80 x 80 particles to t* = 1 on 2 threads (about a
# minute), printing the amplitude history and the growth rate against linear
# theory.  Installs what it needs first (see scripts/setup.sh).
set -euo pipefail
. "$(dirname "$0")/setup.sh"
khsph_install_system
khsph_install_python
khsph_configure
"$KHSPH_BUILD/examples/khi_growth" 80 2 0.01 1.0
