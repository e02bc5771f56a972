#!/usr/bin/env bash
# The README's parameter table must be exactly what the library reports
# (examples/list_params): documentation that matches the code.
set -euo pipefail
list_params=$1 readme=$2
want=$("$list_params")
got=$(sed -n '/<!-- params:begin -->/,/<!-- params:end -->/p' "$readme" | sed '1d;$d')
if [ "$want" != "$got" ]; then
    echo "README parameter table differs from the library; regenerate it with"
    echo "  build/examples/list_params"
    diff <(echo "$want") <(echo "$got") || true
    exit 1
fi
echo "README parameter table matches the library (1 passed, 0 failed)"
