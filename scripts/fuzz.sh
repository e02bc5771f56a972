#!/usr/bin/env bash
# Fuzz the readers of untrusted input with libFuzzer (clang), under
# AddressSanitizer and UndefinedBehaviorSanitizer:
#   case   the case-file reader (tools/case.c: inih + key handling)
#   csv    the CSV particle reader and its conversion into frames
#   snap   the snapshot and checkpoint readers (lib/snapshot.c on HDF5)
# Usage: ./scripts/fuzz.sh [SECONDS_PER_TARGET]   (default 30)
# Seeds: fuzz/corpus/<target>/ (the snapshot seeds are made here from the CSV
# seeds with khsph-dump and a checkpoint of a small run).  Reproducers of past
# crashes live in fuzz/regressions/<target>/ and are replayed first; a new
# crash is written to out/fuzz/<target>/crash-* and fails this script.
# Installs clang and libfuzzer-14-dev with apt-get when missing.
set -euo pipefail
. "$(dirname "$0")/setup.sh"
secs=${1:-30}
khsph_install_system
khsph_install_python
khsph_configure
if ! command -v clang >/dev/null 2>&1 || [ ! -f /usr/lib/llvm-14/lib/libFuzzer.a ]; then
    sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    echo "fuzz: installing clang and libfuzzer-14-dev with apt-get" >&2
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq clang libfuzzer-14-dev >/dev/null
fi
R=$KHSPH_ROOT
B=$KHSPH_ROOT/build-fuzz
W=$KHSPH_ROOT/out/fuzz
mkdir -p "$B" "$W"
flags="-g -O1 -std=c11 -D_POSIX_C_SOURCE=200809L -DKHSPH_HAVE_HDF5 -Wno-unknown-pragmas
       -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
       -I$R/include -I$R/lib $(pkg-config --cflags hdf5 inih)"
libs="$(pkg-config --libs hdf5 inih) -lm"
for t in case csv snap; do
    src=$R/fuzz/fuzz_${t/snap/snapshot}.c
    # shellcheck disable=SC2086
    clang $flags -o "$B/fuzz_$t" "$src" "$R"/lib/*.c "$R"/tools/{tool,csv,case,frames,files}.c $libs
done
# seeds
mkdir -p "$W/seed_snap"
for f in "$R"/fuzz/corpus/csv/*.csv; do
    "$KHSPH_BUILD/tools/khsph-dump" convert "$f" --time 0.25 -o "$W/seed_snap/$(basename "$f" .csv).h5" \
        >/dev/null 2>&1 || true
done
printf 'nx = 20\nt_star_end = 0.01\nsnapshot_every = 0\n' > "$W/tiny.ini"
"$KHSPH_BUILD/tools/khsph-run" "$W/tiny.ini" --out "$W/tiny" --quiet
cp "$W/tiny/checkpoint.h5" "$W/seed_snap/checkpoint.h5"
# A corrupt file can make HDF5 ask malloc for absurd sizes; in production
# malloc returns NULL and HDF5 reports an error, so let ASan do the same.
export ASAN_OPTIONS=allocator_may_return_null=1:detect_leaks=1
status=0
for t in case csv snap; do
    seeds=$R/fuzz/corpus/$t
    [ $t = snap ] && seeds=$W/seed_snap
    mkdir -p "$W/$t/corpus"
    reg=$R/fuzz/regressions/$t
    if [ -d "$reg" ] && [ -n "$(ls "$reg")" ]; then
        echo "== fuzz_$t: replaying $(ls "$reg" | wc -l) regression inputs"
        "$B/fuzz_$t" "$reg"/* >/dev/null 2>&1 || { echo "fuzz_$t: a regression input crashes"; status=1; }
    fi
    echo "== fuzz_$t: $secs s"
    (cd "$W/$t" && "$B/fuzz_$t" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 corpus "$seeds" 2> log.txt) || status=1
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$W/$t/log.txt" || true
    if ls "$W/$t"/crash-* "$W/$t"/leak-* "$W/$t"/timeout-* >/dev/null 2>&1; then
        echo "fuzz_$t: found $(ls "$W/$t"/crash-* "$W/$t"/leak-* "$W/$t"/timeout-* 2>/dev/null | wc -l) failing inputs in $W/$t (see log.txt)"
        status=1
    fi
done
[ $status -eq 0 ] && echo "fuzz: no crash, leak or timeout found"
exit $status
