#!/usr/bin/env bash
# Builds libkhsph and runs the whole test suite: the C suites through
# `meson test` (unit, api, physics, tools), the same C suites again on a
# second build with AddressSanitizer and UndefinedBehaviorSanitizer (leak
# checks on, every UB report fatal; skip with KHSPH_NO_SANITIZE=1), the API
# tests under valgrind when it is installed (errors and definite leaks fail),
# the Python package's pytest suite (python/tests), and the package as a user
# installs it (tests/install_test.sh: pip install . and pip wheel . into fresh
# virtual environments, meson install and a program built against the
# installed pkg-config file; skip with KHSPH_NO_INSTALL_TEST=1).  Installs what
# it needs first (see scripts/setup.sh; numpy, pytest, matplotlib, dask,
# distributed and, where it installs, vtk go into .venv).  Extra arguments go to `meson test`, e.g.
# ./scripts/test.sh --suite unit
set -euo pipefail
. "$(dirname "$0")/setup.sh"
khsph_install_system
khsph_install_python numpy pytest matplotlib dask distributed
# VTK's XDMF reader checks snapshots.xdmf (python/tests/test_xdmf_vtk.py); the
# test is skipped with a message where no vtk wheel installs
khsph_install_python vtk || echo "test: vtk cannot be installed here; the XDMF test is skipped"
khsph_configure
export OMP_WAIT_POLICY=PASSIVE  # test programs run side by side on few cores
rc=0
meson test -C "$KHSPH_BUILD" --print-errorlogs --num-processes 2 "$@" || rc=$?
if [ "${KHSPH_NO_SANITIZE:-0}" != 1 ]; then
    san=$KHSPH_BUILD-sanitize
    if [ ! -f "$san/build.ninja" ]; then
        meson setup "$san" "$KHSPH_ROOT" -Db_sanitize=address,undefined -Db_lundef=false \
            -Dc_args=-fno-sanitize-recover=all >/dev/null
    fi
    meson compile -C "$san" >/dev/null
    echo "== the C suites under AddressSanitizer + UndefinedBehaviorSanitizer"
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
        meson test -C "$san" --print-errorlogs --num-processes 2 "$@" || rc=$?
fi
if command -v valgrind >/dev/null 2>&1; then
    echo "== the API tests under valgrind"
    # libgomp keeps its thread pool's stacks to exit: "possibly lost", not ours
    vrc=0
    CMOCKA_MESSAGE_OUTPUT=stdout LD_LIBRARY_PATH="$KHSPH_BUILD/lib" valgrind -q \
        --error-exitcode=9 --leak-check=full --errors-for-leak-kinds=definite \
        --show-possibly-lost=no "$KHSPH_BUILD/tests/test_api" >/dev/null || vrc=$?
    if [ $vrc -eq 0 ]; then
        echo "valgrind: test_api clean (no errors, no definite leaks)"
    else
        echo "valgrind: test_api failed (exit $vrc)"
        rc=$vrc
    fi
fi
KHSPH_BUILD="$KHSPH_BUILD" KHSPH_LIBRARY="$KHSPH_BUILD/lib/libkhsph.so" PYTHONPATH="$KHSPH_ROOT/python" \
    python -m pytest -q -rs -p no:cacheprovider "$KHSPH_ROOT/python/tests" || rc=$?
if [ "${KHSPH_NO_INSTALL_TEST:-0}" != 1 ]; then
    echo "== the package as a user installs it"
    "$KHSPH_ROOT/tests/install_test.sh" "$KHSPH_ROOT" "$KHSPH_BUILD" || rc=$?
fi
exit $rc
