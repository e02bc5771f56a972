#!/usr/bin/env python3
"""One run of a study, as a dask worker runs it (scripts/study.py, task_command):

    study_run.py '{"run": {...}, "out": DIR, "threads": T, "root": CHECKOUT}'

writes the run's result into DIR/NAME/ atomically (study.execute) and prints
[name, state, seconds] as a JSON line; exit 3 when the run left no result."""
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import study  # noqa: E402

args = json.loads(sys.argv[1])
try:
    print(json.dumps(list(study.execute(args["run"], args["out"], args["threads"],
                                        args["root"]))))
except RuntimeError as e:
    print(e, file=sys.stderr)
    sys.exit(3)
