#!/usr/bin/env bash
# The README's C example is examples/quickstart.c verbatim, and it runs.
set -euo pipefail
quickstart=$1 readme=$2 source=$3
got=$(awk '/^```c$/{f=1;next} /^```$/{if(f){exit}} f' "$readme")
want=$(sed '1d' "$source")
if [ "$got" != "$want" ]; then
    echo "README C example differs from examples/quickstart.c"
    diff <(echo "$want") <(echo "$got") || true
    exit 1
fi
out=$("$quickstart")
echo "$out"
case "$out" in
    "amplitude "*", linear theory G_e = "*) echo "1 passed, 0 failed" ;;
    *) echo "unexpected output"; exit 1 ;;
esac
