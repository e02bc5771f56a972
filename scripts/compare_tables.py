#!/usr/bin/env python3
"""Compare two folders of study tables (reproduce.py's docs folders).

    python3 scripts/compare_tables.py OLD_DIR NEW_DIR

For every CSV file in OLD_DIR: its rows against NEW_DIR's file of the same
name, column by column (the wall time excluded: it is never reproducible).
Prints, per file, each column that differs, in how many rows, and the largest
relative change among its numeric values (none for text columns).  Exit status 0 when the tables are
identical, 1 when some value differs, 2 when a file or row is missing.
"""
import csv
import math
import os
import sys


def rel(a, b):
    try:
        u, v = float(a), float(b)
    except ValueError:
        return math.nan
    if u == v or (math.isnan(u) and math.isnan(v)):
        return 0.0
    return abs(u - v) / max(abs(u), abs(v))


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    old, new = argv[1], argv[2]
    status = 0
    for name in sorted(f for f in os.listdir(old) if f.endswith(".csv")):
        other = os.path.join(new, name)
        if not os.path.exists(other):
            print(f"{name}: missing in {new}")
            status = 2
            continue
        with open(os.path.join(old, name)) as fa, open(other) as fb:
            ra, rb = list(csv.DictReader(fa)), list(csv.DictReader(fb))
        if len(ra) != len(rb):
            print(f"{name}: {len(ra)} rows against {len(rb)}")
            status = 2
            continue
        diff = {}
        for x, y in zip(ra, rb):
            for k, v in x.items():
                if "wall_seconds" in k or y.get(k) == v:
                    continue
                n, worst = diff.get(k, (0, 0.0))
                r = rel(v, y.get(k, ""))
                diff[k] = (n + 1, worst if math.isnan(r) else max(worst, r))
        if not diff:
            print(f"{name}: {len(ra)} rows, identical")
            continue
        status = max(status, 1)
        cols = ", ".join(f"{k} ({n} rows" + (f", up to {w:.1e})" if w > 0 else ")")
                         for k, (n, w) in diff.items())
        print(f"{name}: {len(ra)} rows; differ: {cols}")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
