# scripts/setup.sh -- sourced by demo.sh and test.sh: installs what the build
# needs on a fresh Debian machine and configures the Meson build.
#   system packages (apt-get, through sudo when not root): a C compiler,
#     pkg-config, cmocka, HDF5 and inih development files;
#   Python packages (pip, into the local virtual environment .venv): meson,
#   ninja, and what the caller asks for (test.sh: numpy, pytest, matplotlib).
# Variables: KHSPH_BUILD (build folder, default build), KHSPH_VENV (.venv).
set -euo pipefail

KHSPH_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
KHSPH_BUILD=${KHSPH_BUILD:-$KHSPH_ROOT/build}
KHSPH_VENV=${KHSPH_VENV:-$KHSPH_ROOT/.venv}

khsph_apt_packages="gcc libc6-dev pkg-config libcmocka-dev libhdf5-dev libinih-dev python3"

khsph_install_system() {
    local missing=()
    for p in $khsph_apt_packages; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" ||
            missing+=("$p")
    done
    # a Python able to make a virtual environment
    if ! python3 -c 'import venv, ensurepip' >/dev/null 2>&1; then
        missing+=(python3-venv)
    fi
    [ ${#missing[@]} -eq 0 ] && return 0
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    echo "setup: installing ${missing[*]} with apt-get" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}" >/dev/null
}

khsph_install_python() {
    if [ ! -x "$KHSPH_VENV/bin/meson" ] || [ ! -x "$KHSPH_VENV/bin/ninja" ]; then
        echo "setup: creating $KHSPH_VENV with meson and ninja" >&2
        python3 -m venv "$KHSPH_VENV"
        "$KHSPH_VENV/bin/pip" install -q --disable-pip-version-check "meson>=1.1" ninja
    fi
    # extra packages (e.g. numpy pytest matplotlib), installed when missing
    local p missing=()
    for p in "$@"; do
        "$KHSPH_VENV/bin/python" -c "import $p" >/dev/null 2>&1 || missing+=("$p")
    done
    if [ ${#missing[@]} -gt 0 ]; then
        echo "setup: installing ${missing[*]} into $KHSPH_VENV" >&2
        "$KHSPH_VENV/bin/pip" install -q --disable-pip-version-check "${missing[@]}"
    fi
    export PATH="$KHSPH_VENV/bin:$PATH"
}

khsph_configure() {
    if [ ! -f "$KHSPH_BUILD/build.ninja" ]; then
        meson setup "$KHSPH_BUILD" "$KHSPH_ROOT" "$@" >/dev/null
    fi
    meson compile -C "$KHSPH_BUILD" >/dev/null
}
