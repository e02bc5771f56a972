#!/usr/bin/env bash
# The reference's parameter table (docs/reference.md) must be exactly what
# the library reports (examples/list_params): documentation that matches the code.
set -euo pipefail
list_params=$1 doc=$2
want=$("$list_params")
got=$(sed -n '/<!-- params:begin -->/,/<!-- params:end -->/p' "$doc" | sed '1d;$d')
if [ "$want" != "$got" ]; then
    echo "$doc's parameter table differs from the library; regenerate it with"
    echo "  build/examples/list_params"
    diff <(echo "$want") <(echo "$got") || true
    exit 1
fi
echo "the reference's parameter table matches the library (1 passed, 0 failed)"
