"""The smallest pieces of the reproduction study (scripts/reproduce.py --quick),
run through the study's own code so that a change that breaks accuracy, or the
driver, fails CI."""
import importlib.util
import json
import math
import os

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import khsph  # noqa: E402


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
    The paper's eq. 22 secant must be above the fitted rate (docs/theory.md: 1.245 G for this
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
    # the result counts as done for a second study (its settings are the same)
    assert reproduce.is_cached(run, str(tmp_path))
    assert not reproduce.is_cached(dict(run, sets=run["sets"] + ["alpha=0.002"]), str(tmp_path))


def test_laplace_component():
    """Laplace's law for a 2D drop (docs/theory.md): jump sigma / R within 5 %, the
    target for this check (the C physics test measures 0.979 at nx = 50)."""
    res = components.run("laplace", 40, threads=2)
    assert res["theory"] == pytest.approx(5.0)
    assert res["error"] < 0.05, json.dumps(res)


def test_capillary_wave_component():
    """The shear-free capillary wave (docs/theory.md): w^2 = sigma k^3 / (rho1 coth(k H/2) +
    rho2 coth(k H/2)), density ratio 2, sigma = 20 N/m, started from the lattice displaced with
    the interface.  At nx = 80 the period must be within 5 %, the target for this check
    (measured +4.2 %; +2.7 % at nx 150).  The start puts every column's interface between two
    rows: each column's highest heavy particle lies below zeta(x) and its lowest light one
    above, and no particle moves by more than zeta0 or leaves the box."""
    nx = 80
    x, y, phase = components._conforming_lattice(nx, 0.03)
    x0, y0 = components._lattice(nx)
    eta = 0.5 + 0.03 * np.sin(components.K * x)
    assert np.all(y[phase == 2] < eta[phase == 2]) and np.all(y[phase == 1] > eta[phase == 1])
    assert np.all(np.abs(y - y0) <= 0.03) and np.all((y > 0) & (y < 1))
    res = components.run("wave_capillary", nx, threads=2)
    assert res["theory"] == pytest.approx(4.8952, rel=1e-4)
    assert abs(res["error"]) < 0.05, json.dumps(res)


def test_driver_names_the_library_preset():
    """The study sets no preset value itself: each of its KHI runs names the library's
    preset (scheme), whose values live in the library alone; only the Fig. 3b scan sets
    alpha (its subject), and the Fig. 2 roll-up turns the measurement's stop rule off."""
    governed = {n for n, i in khsph.parameters().items() if i["preset"]}
    for scheme in reproduce.SCHEMES:
        for r in reproduce.table("quick", scheme):
            if r["kind"] == "khi":
                assert f"scheme={scheme}" in r["sets"], r["name"]
                own = {"fig3b": {"alpha"}, "fig2": {"stop_roughness"}}.get(r["group"], set())
                keys = {kv.split("=")[0] for kv in r["sets"]}
                assert not (keys & governed) - own, (r["name"], keys & governed)


def _standing_wave(omega, dt, t_end, zeta0=0.03, floor=0.004, dip=None):
    """floor + |zeta0 cos(omega t)| sampled every dt (its minimum, floor, at T/4); dip =
    (t0, t1) replaces [t0, t1) by a second dip down to floor / 4, below half the start."""
    t, amp = 0.0, []
    while t < t_end:
        a = floor + abs(zeta0 * math.cos(omega * t))
        if dip and dip[0] <= t < dip[1]:
            a = 0.25 * floor + 0.3 * zeta0 * abs(math.cos(math.pi * (t - dip[0]) / (dip[1] - dip[0])))
        amp.append((t, a))
        t += dt
    return amp


@pytest.mark.parametrize("dt", [1e-3, 4e-3])
def test_stable_side_first_minimum(dt):
    """The stable side's measure (docs/theory.md, "Stable side"): the first minimum of
    |zeta0 cos(Omega t*)| is at T/4 = pi / (2 Omega), whatever the sampling; with Omega from
    ratio 2 at Ri = 1.2 (G0 = 2.962) the quarter period is 1.199.  Sampled every dt, the
    minimum is within dt of it (ratio_to_theory 1 within dt / T/4); a later, deeper dip
    (a second minimum while the amplitude stays below half its start, as ratio 2 at Ri = 1.1
    shows at nx = 40) must not be taken for the first."""
    g0 = reproduce.g_theory(2, 0.0)
    om = g0 * math.sqrt(1.2 * math.tanh(math.pi) - 1.0)
    tq = math.pi / (2 * om)
    assert tq == pytest.approx(1.199, abs=1e-3)
    row = dict(run="x", ratio=2, ri=1.2, amplitude=_standing_wave(om, dt, 4.0))
    res = reproduce.stable_side(row)
    assert abs(res["first_minimum"] - tq) <= dt, res
    # a second, deeper dip right after the first minimum, before the amplitude is back at half
    row = dict(run="x", ratio=2, ri=1.2,
               amplitude=_standing_wave(om, dt, 4.0, dip=(tq + 0.25, tq + 0.45)))
    res = reproduce.stable_side(row)
    assert abs(res["first_minimum"] - tq) <= dt, res


def test_bisection_ignores_folders_of_another_design(tmp_path):
    """A g_r{ratio}_ri{Ri} folder off the grid is a bisection point only if the bisection asks
    for that Ri (from this study's own cached results): an empty study with an old Ri = 1.0
    folder (the full grid no longer has 1.0) has no bisection points."""
    d = tmp_path / "g_r2_ri1"
    d.mkdir()
    (d / "summary.json").write_text("{}")
    (d / "run.json").write_text("{}")
    runs = reproduce.table("full", "paper")
    assert reproduce.bisection_runs(runs, "full", "paper", None, str(tmp_path)) == []


def test_growth_rate_full_scan_adds_the_border_points():
    """The growth_rate study's full scan adds Ri = 0.9 and 1.0 to the paper study's grid, for
    every density ratio, so that three bisection rounds of [1.0, 1.2] reach step 0.025; the
    paper preset's scan, whose border lies below 0.8, is unchanged, and the quick grid
    (already step 0.1 there) has no extra points."""
    def grid(mode, scheme):
        rs = [r for r in reproduce.table(mode, scheme) if r["group"] == "fig3a"
              and r["meta"]["carrier"] == "gravity"]
        return {q: sorted(r["meta"]["ri"] for r in rs if r["meta"]["ratio"] == q)
                for q in reproduce.RATIOS}
    paper = [0.0, 0.2, 0.4, 0.6, 0.8, 1.2]
    assert all(v == paper for v in grid("full", "paper").values())
    assert all(v == sorted(paper + [0.9, 1.0]) for v in grid("full", "growth_rate").values())
    assert grid("quick", "growth_rate") == grid("quick", "paper")
    assert 0.2 / 2 ** reproduce.MODES["full"]["bisect"] == 0.025


def test_first_doubling_is_the_first_rise():
    """The critical-Ri criterion counts a doubling only during the amplitude's first rise: a
    stable-side response that rises to z0 |sin|, falls, and later swells past 2 z0 (the broken
    sheet, seen with the flow seed at nx = 40) is not a growing mode; a monotone rise is."""
    z0 = 0.01
    stable = [(0.1 * i, z0 * abs(math.sin(0.1 * i))) for i in range(40)]
    stable += [(4.0 + 0.1 * i, 0.005 + 0.003 * i) for i in range(20)]  # later swell to 0.062
    assert max(a for _, a in stable) > 2 * z0
    assert reproduce.first_doubling(stable, z0) is None
    growing = [(0.1 * i, z0 * math.sinh(0.1 * i)) for i in range(30)]
    t = reproduce.first_doubling(growing, z0)
    assert t is not None and abs(t - math.asinh(2.0)) < 0.1


def test_growth_rate_criterion_is_the_sign_and_signed_g2():
    """For the growth_rate preset (signed sinh fit) a run is unstable when its rate is positive, and
    Ri_G2 fits the signed G^2 (-Omega^2 beyond the border) over every fitted run of the Fig. 3a
    scan: fed linear theory's own G^2 = G0^2 (1 - Ri tanh pi) it must return coth(pi) = 1.0037,
    the sign bracket must hold the border, and a run of another group must not count."""
    g0 = reproduce.g_theory(2, 0.0)
    rows = []
    for ri in (0.0, 0.4, 0.8, 0.9, 1.0, 1.2):
        g2 = g0 ** 2 * (1 - ri * math.tanh(math.pi))
        rows.append(dict(ratio=2, carrier="gravity", group="fig3a", alpha=0.0,
                         failed_before_window=0,
                         ri=ri, fit_model="sinh", reached_fit_window=1,
                         G_fit=math.copysign(math.sqrt(abs(g2)), g2), unstable=int(g2 > 0)))
    # a run of another group (the resolution study's, other nx) is not a point of the scan
    other = dict(rows[0], group="resolution", ri=1.1, G_fit=1.0, unstable=1)
    c = reproduce.critical(rows + [other], 2, 4.0)
    assert c["largest_unstable"] == 1.0 and c["smallest_stable"] == 1.2
    assert abs(c["Ri_G2"] - 1 / math.tanh(math.pi)) < 1e-9
    assert abs(c["Ri_crit_theory_criterion"] - 1 / math.tanh(math.pi)) < 1e-12
    # the stable side enters the line: with its Omega doubled the zero moves to that of the
    # least-squares line through all six signed points, not of the unstable ones alone
    rows[-1]["G_fit"] *= 2
    x = [r["ri"] for r in rows]
    y = [math.copysign(r["G_fit"] ** 2, r["G_fit"]) for r in rows]
    mx, my = sum(x) / len(x), sum(y) / len(y)
    b = sum((u - mx) * (v - my) for u, v in zip(x, y)) / sum((u - mx) ** 2 for u in x)
    expect = -(my - b * mx) / b
    c = reproduce.critical(rows, 2, 4.0)
    assert abs(c["Ri_G2"] - expect) < 1e-9 and abs(expect - 1 / math.tanh(math.pi)) > 0.01


@pytest.mark.skipif(not os.path.exists(reproduce.RUN), reason="build/tools/khsph-run not built")
def test_cache_sees_a_changed_preset():
    """A stored result counts only if the run's case and sets resolve, now, to the settings it
    was made with (khsph-run --print-settings): a change of what the preset sets (here: the
    positive background pressure) makes the result stale with the same sets, and so does a
    key the stored result lacks (a run made before the key existed); threads do not count."""
    base, tail = reproduce.khi_base("quick", "growth_rate")
    run = reproduce.gravity_run(2, 0.6, base, tail, reproduce.base_alpha("growth_rate"))
    params, runner = reproduce.probe(os.path.join(reproduce.CASES, run["case"]), run["sets"])
    assert params["background_pressure_rule"] == 1 and params["scheme"] == 1
    same = {"parameters": dict(params, threads=7), "runner": dict(runner)}
    assert reproduce.same_settings(same, run)
    changed = {"parameters": dict(params, background_pressure=0.005), "runner": runner}
    assert not reproduce.same_settings(changed, run)
    changed = {"parameters": dict(params, fit_roughness=0.01), "runner": runner}
    assert not reproduce.same_settings(changed, run)
    changed = {"parameters": params, "runner": dict(runner, t_star_end=9)}
    assert not reproduce.same_settings(changed, run)
    base, tail = reproduce.khi_base("quick", "paper")
    paper = reproduce.gravity_run(2, 0.6, base, tail, reproduce.base_alpha("paper"))
    params, runner = reproduce.probe(os.path.join(reproduce.CASES, paper["case"]), paper["sets"])
    assert params["background_pressure_rule"] == 0
    older = {"parameters": {k: v for k, v in params.items() if k != "stop_roughness"},
             "runner": runner}
    assert not reproduce.same_settings(older, paper)
    assert reproduce.same_settings({"parameters": params, "runner": runner}, paper)
