#!/usr/bin/env bash
# The README's C example is examples/quickstart.c verbatim, it runs, and it
# prints exactly the output the README shows under it.
set -euo pipefail
quickstart=$1 readme=$2 source=$3
got=$(awk '/^```c$/{f=1;next} /^```$/{if(f){exit}} f' "$readme")
want=$(sed '1d' "$source")
if [ "$got" != "$want" ]; then
    echo "README C example differs from examples/quickstart.c"
    diff <(echo "$want") <(echo "$got") || true
    exit 1
fi
shown=$(awk '/^```c$/{c=1} c && /^```text$/{f=1;next} f && /^```$/{exit} f' "$readme")
out=$("$quickstart")
echo "$out"
if [ "$out" != "$shown" ]; then
    echo "the README shows another output:"
    diff <(echo "$shown") <(echo "$out") || true
    exit 1
fi
echo "1 passed, 0 failed"
