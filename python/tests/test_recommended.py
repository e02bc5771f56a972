"""The recommended preset from each door: the README's C example
(examples/quickstart.c), khsph-run and the README's Python example
(examples/quickstart.py) run one case, density ratio 2, Ri = 0.3 by gravity,
nx = 80, scheme = growth_rate, to t* = 2 (the preset's stop rule ends each once
the interface breaks), and must report the same measured rate bit for bit;
the rate must be within 2 % of linear theory with the walls,
G_e = G0 sqrt(1 - Ri tanh(pi)) = 2.4801 (docs/theory.md).  The README shows
the Python example verbatim with the output it prints (tests/readme_example.sh
checks the C one)."""
import json
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD = pathlib.Path(os.environ.get("KHSPH_BUILD", ROOT / "build"))
CASE = dict(scheme="growth_rate", nx=80, density_ratio=2, ri_carrier="gravity", richardson=0.3)


def _tool(rel):
    path = BUILD / rel
    if not path.exists():
        pytest.fail(f"{path} is missing: build first (./scripts/test.sh builds it)")
    return str(path)


def test_c_tool_and_python_measure_the_same_rate(tmp_path):
    env = dict(os.environ, OMP_WAIT_POLICY="PASSIVE")
    c = subprocess.run([_tool("examples/quickstart")], capture_output=True, text=True, env=env,
                       timeout=600)
    assert c.returncode == 0, c.stderr
    g_c = float(re.search(r"measured G = (\S+)", c.stdout).group(1))
    ge = float(re.search(r"linear theory G_e = (\S+),", c.stdout).group(1))
    assert abs(ge - 2.4801) < 1e-4
    assert abs(g_c / ge - 1) < 0.02, c.stdout

    case = tmp_path / "case.ini"
    case.write_text("".join(f"{k} = {v}\n" for k, v in CASE.items()) + "t_star_end = 2\n")
    r = subprocess.run([_tool("tools/khsph-run"), str(case), "--quiet", "--out",
                        str(tmp_path / "run")], capture_output=True, text=True, env=env,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["stop"] == "roughness"
    g_run = summary["growth"]["rate"]["rate"]

    example = ROOT / "examples" / "quickstart.py"
    readme = (ROOT / "README.md").read_text()
    shown = re.search(r"```python\n(.*?)```\n.*?```text\n(.*?)```", readme, re.S)
    assert shown, "README has no Python example with its output"
    assert shown.group(1) == example.read_text().split("\n", 1)[1], \
        "README's Python example differs from examples/quickstart.py"
    py = subprocess.run([sys.executable, str(example)], capture_output=True, text=True, env=env,
                        timeout=600)
    assert py.returncode == 0, py.stderr
    assert py.stdout == shown.group(2), "README shows another output of the Python example"
    g_py = float(re.search(r"measured G = (\S+)", py.stdout).group(1))
    assert "stopped by roughness" in py.stdout
    assert g_c == g_run == g_py, (g_c, g_run, g_py)
