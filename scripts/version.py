#!/usr/bin/env python3
"""Print the library's version, MAJOR.MINOR.PATCH, from the three numbers in
include/khsph.h: the one place the version is written (meson.build reads it
through this script)."""
import pathlib
import re
import sys

header = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else
                      pathlib.Path(__file__).resolve().parents[1] / "include" / "khsph.h")
text = header.read_text()
parts = [re.search(rf"#define KHSPH_VERSION_{k} (\d+)", text) for k in ("MAJOR", "MINOR", "PATCH")]
if not all(parts):
    sys.exit(f"{header}: KHSPH_VERSION_MAJOR, _MINOR and _PATCH not found")
print(".".join(m.group(1) for m in parts))
