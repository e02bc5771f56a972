"""The smallest pieces of the reproduction study (scripts/reproduce.py --quick),
run through the study's own code so that a change that breaks accuracy, or the
driver, fails CI."""
import importlib.util
import json
import math
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _load(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(ROOT, "scripts", name + ".py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


reproduce = _load("reproduce")
components = _load("components")


@pytest.mark.skipif(not os.path.exists(reproduce.RUN), reason="build/tools/khsph-run not built")
def test_quick_growth_rate_against_theory(tmp_path):
    """Fig. 3a's density ratio 2, Ri = 0.01 by gravity, quick resolution (nx = 40), run by the
    driver through khsph-run.  Linear theory with the walls: G_e = 2.9471.  The cosh-fit rate
    (zeta(0)..0.05 H) must be within 20 %: the same bound and reason as the C physics test
    (the 3h-wide kernel smears the shear layer, k delta ~ 0.3 at nx = 40); measured -13 %.
    The paper's eq. 22 secant must be above the fitted rate (THEORY.md: 1.245 G for this
    start)."""
    runs = [r for r in reproduce.table("quick", "paper") if r["name"] == "g_r2_ri0.2"]
    assert len(runs) == 1
    run = dict(runs[0], name="ci_r2_ri0.01")
    run["sets"] = [s for s in run["sets"] if not s.startswith("richardson=")] + [
        "richardson=0.01", "t_star_end=1.5"]
    run["meta"] = dict(run["meta"], ri=0.01)
    name, state, _ = reproduce.execute(run, str(tmp_path), 2)
    assert state == "done", state
    row = reproduce.khi_row(run, str(tmp_path))
    assert math.isclose(row["G_e"], 2.9471, rel_tol=1e-3)
    assert abs(row["error_fit"]) < 0.20, row
    assert row["G_eq22"] > row["G_fit"]
    assert row["unstable"] == 1
    # a second call finds the result and does not run again
    assert reproduce.execute(run, str(tmp_path), 2)[1] == "cached"


def test_laplace_component():
    """Laplace's law for a 2D drop (THEORY.md): jump sigma / R within 5 %, the issue's
    target for this check (the C physics test measures 0.979 at nx = 50)."""
    res = components.run("laplace", 40, threads=2)
    assert res["theory"] == pytest.approx(5.0)
    assert res["error"] < 0.05, json.dumps(res)


@pytest.mark.skipif(not os.path.exists(reproduce.RUN), reason="build/tools/khsph-run not built")
@pytest.mark.parametrize("nx", [40, 150])
def test_driver_preset_is_the_runners(tmp_path, nx):
    """The driver's 'eigenmode' settings are exactly what khsph-run's scheme = eigenmode
    gives (one definition of the preset, written twice)."""
    import subprocess
    out = tmp_path / "run"
    subprocess.run([reproduce.RUN, os.path.join(reproduce.CASES, "base.ini"), "--quiet",
                    "--out", str(out), "--set", f"nx={nx}", "--set", "scheme=eigenmode",
                    "--set", "t_star_end=0"], check=True)
    s = json.load(open(out / "summary.json"))
    want = dict(kv.split("=") for kv in reproduce.scheme_sets("eigenmode", nx))
    assert want["seed"] == "eigenmode" and s["parameters"]["seed"] == 1
    assert math.isclose(s["parameters"]["zeta0"], float(want["zeta0"]), rel_tol=1e-3)
    assert math.isclose(s["runner"]["fit_hi"], float(want["fit_hi"]), rel_tol=1e-3)
    assert reproduce.scheme_sets("paper", nx) == []
