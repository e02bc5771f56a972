#!/usr/bin/env bash
# The package as a user installs it, outside the checkout:
#  1. pip install . into a fresh virtual environment; import khsph and run a
#     short case from another folder, with the library bundled in the package;
#  2. pip wheel . gives a wheel that installs alone into another fresh
#     environment and runs the same case;
#  3. meson install (into a staging folder) installs the library, header,
#     pkg-config file, the three tools and the example cases, and a program
#     builds against the installed pkg-config file and runs.
# Usage: tests/install_test.sh SOURCE_ROOT BUILD_DIR   (pip caches its downloads)
set -euo pipefail
root=$(cd "$1" && pwd) build=$(cd "$2" && pwd)
w=$(mktemp -d)
trap 'rm -rf "$w"' EXIT
pass=0
ok() { pass=$((pass + 1)); echo "ok: $1"; }
pip_q() { "$@" -q --disable-pip-version-check; }

cat > "$w/short.py" <<'PY'
import pathlib, sys
import khsph
lib = pathlib.Path(khsph.library_path).resolve()
pkg = pathlib.Path(khsph.__file__).resolve().parent
assert lib.parent == pkg, f"library {lib} is not the package's own ({pkg})"
assert "site-packages" in str(pkg), pkg
with khsph.System(nx=16, ri_carrier="gravity", richardson=0.2) as s:
    s.setup_khi()
    s.advance(t_star=0.05)
    g, steps = s.growth(), s.step_count
    assert steps > 0 and len(s.history("tstar")) > 1 and g["theory"] > 0
print(f"khsph {khsph.__version__} from {pkg}: {steps} steps, theory {g['theory']:.4f}")
PY

python3 -m venv "$w/v1"
pip_q "$w/v1/bin/pip" install "$root"
(cd "$w" && "$w/v1/bin/python" short.py) && ok "pip install . into a fresh venv; import and a short run from $w"

pip_q "$w/v1/bin/pip" wheel --no-deps -w "$w/wheel" "$root"
python3 -m venv "$w/v2"
pip_q "$w/v2/bin/pip" install "$w"/wheel/*.whl
(cd "$w" && "$w/v2/bin/python" short.py) && ok "the wheel $(basename "$w"/wheel/*.whl) installs into another fresh venv and runs"

meson install -C "$build" --destdir "$w/stage" --no-rebuild --quiet
opt() { meson introspect "$build" --buildoptions |
        python3 -c 'import json,sys; print(next(o["value"] for o in json.load(sys.stdin) if o["name"] == sys.argv[1]))' "$1"; }
prefix=$(opt prefix) libdir=$(opt libdir) bindir=$(opt bindir) datadir=$(opt datadir)
stage=$w/stage$prefix
for f in include/khsph.h "$bindir"/khsph-run "$bindir"/khsph-amplitude "$bindir"/khsph-dump \
         "$datadir"/khsph/cases/base.ini "$libdir"/libkhsph.so.0 "$libdir"/pkgconfig/khsph.pc; do
    [ -e "$stage/$f" ] || { echo "FAIL: meson install did not install $f"; exit 1; }
done
ok "meson install: library, header, pkg-config file, the three tools, the example cases"
flags=$(PKG_CONFIG_PATH="$stage/$libdir/pkgconfig" pkg-config --define-variable=prefix="$stage" \
        --cflags --libs khsph)
# shellcheck disable=SC2086
cc -std=c11 -o "$w/list_params" "$root/examples/list_params.c" $flags
out=$(LD_LIBRARY_PATH="$stage/$libdir" "$w/list_params")
head=${out%%$'\n'*}
want=$(grep -m1 '^| name | units |' "$root/docs/reference.md") # the reference's table header
[ "$head" = "$want" ] ||
    { echo "FAIL: the program built against the installed khsph.pc printed '$head'"; exit 1; }
ok "a program builds against the installed pkg-config file ($flags) and runs"
echo "$pass passed, 0 failed"
