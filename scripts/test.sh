#!/usr/bin/env bash
# Builds libkhsph and runs the whole test suite (suites unit, api, physics).
# Installs what it needs first (see scripts/setup.sh).  Extra arguments go to
# `meson test`, e.g. ./scripts/test.sh --suite unit
set -euo pipefail
. "$(dirname "$0")/setup.sh"
khsph_install_system
khsph_install_python
khsph_configure
meson test -C "$KHSPH_BUILD" --print-errorlogs --num-processes 2 "$@"
