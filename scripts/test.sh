#!/usr/bin/env bash
# Builds libkhsph and runs the whole test suite: the C suites through
# `meson test` (unit, api, physics, tools) and the Python package's pytest
# suite (python/tests).  Installs what it needs first (see scripts/setup.sh;
# numpy, pytest and matplotlib go into .venv).  Extra arguments go to
# `meson test`, e.g. ./scripts/test.sh --suite unit
set -euo pipefail
. "$(dirname "$0")/setup.sh"
khsph_install_system
khsph_install_python numpy pytest matplotlib
khsph_configure
export OMP_WAIT_POLICY=PASSIVE  # test programs run side by side on few cores
rc=0
meson test -C "$KHSPH_BUILD" --print-errorlogs --num-processes 2 "$@" || rc=$?
KHSPH_LIBRARY="$KHSPH_BUILD/lib/libkhsph.so" PYTHONPATH="$KHSPH_ROOT/python" \
    python -m pytest -q -p no:cacheprovider "$KHSPH_ROOT/python/tests" || rc=$?
exit $rc
