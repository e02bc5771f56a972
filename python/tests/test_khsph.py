"""pytest suite of the Python package (run by ./scripts/test.sh)."""
import ctypes
import math

import numpy as np
import pytest

import khsph
from khsph import _lib


def small(**kw):
    p = dict(scheme="paper", nx=20, density_ratio=2)
    p.update(kw)
    return khsph.System(**p).setup_khi()


def test_version_and_library():
    assert khsph.__version__.count(".") == 2
    assert _lib.version_number() // 10000 == _lib.SUPPORTED_MAJOR
    assert khsph.library_path


def test_library_override_is_the_only_one_tried(tmp_path):
    """KHSPH_LIBRARY that names no file is an ImportError naming it, not another build loaded
    in its place (the checkout's build folders would otherwise be found)."""
    import os
    import pathlib
    import subprocess
    import sys
    root = pathlib.Path(__file__).resolve().parents[2]
    missing = tmp_path / "no-such" / "libkhsph.so"
    env = dict(os.environ, PYTHONPATH=str(root / "python"), KHSPH_LIBRARY=str(missing))
    r = subprocess.run([sys.executable, "-c", "import khsph"], env=env, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode != 0
    assert "ImportError" in r.stderr and str(missing) in r.stderr
    assert "build folder" not in r.stderr  # nothing else was looked at
    env["KHSPH_LIBRARY"] = khsph.library_path  # the one loaded here works as an override
    r = subprocess.run([sys.executable, "-c", "import khsph; print(khsph.library_path)"],
                       env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == khsph.library_path


def test_fields_match_the_c_api():
    """A view is the C library's array itself, and equals the copy-out path."""
    with small() as s:  # no dye: its field is absent, and says why
        with pytest.raises(khsph.Error, match="dye = 0"):
            s.field("dye")
        assert "dye_amplitude" not in s.diagnostics()
    with small(dye=1, dye_thickness=0.05, dye_diffusivity=1e-4) as s:  # every field
        s.step(3)
        n = s.particle_count
        for name in khsph.FIELDS:
            view, copy = s.field(name), s.field(name, copy=True)
            assert len(view) == n and copy.shape == (n,)
            assert np.array_equal(np.asarray(view), copy)
            assert not view.flags.writeable
        # the view shares memory with the library (no copy)
        p = _lib.c_double_p()
        _lib.field_f64(s._h, khsph.FIELDS.index("x"), ctypes.byref(p))
        assert np.asarray(s.field("x")).ctypes.data == ctypes.addressof(p.contents)
        ids = s.field("id", copy=True)
        assert sorted(ids.tolist()) == list(range(n))
        assert s.field("phase", copy=True).dtype == np.int32
        # a snapshot holds the same values
        snap = s.snapshot()
        for name in khsph.FIELDS:
            assert np.array_equal(snap.field(name), s.field(name, copy=True))


def test_errors_map_to_exceptions():
    with pytest.raises(khsph.Error) as e:
        khsph.System(alpha=20.0)
    assert e.value.code == khsph.STATUS["KHSPH_ERR_RANGE"] == -4
    assert e.value.name == "KHSPH_ERR_RANGE"
    assert e.value.text == "value out of range or not finite"
    assert e.value.message == "alpha = 20 is out of range; allowed range [0, 10]"
    with pytest.raises(khsph.Error) as e:
        khsph.System(alpha=float("nan"))
    assert "not finite" in e.value.message
    with pytest.raises(khsph.Error) as e:
        khsph.System(kernel="cubic")
    assert e.value.code == -4 and "quintic, wendland2" in e.value.message
    with pytest.raises(khsph.Error) as e:
        khsph.System(alpah=0.1)
    assert e.value.code == -3 and "alpah" in e.value.message
    with pytest.raises(khsph.Error) as e:
        khsph.System(richardson=0.3)  # derived while ri_carrier = given
    assert e.value.name == "KHSPH_ERR_DERIVED"
    s = khsph.System(nx=20)
    with pytest.raises(khsph.Error) as e:
        s.step(1)
    assert e.value.name == "KHSPH_ERR_STAGE" and "no particles yet" in e.value.message
    s.setup_khi()
    with pytest.raises(khsph.Error) as e:
        s.set("nx", 40)
    assert e.value.name == "KHSPH_ERR_STAGE" and "nx is structural" in e.value.message
    with pytest.raises(khsph.Error) as e:
        s.field("rho")
    assert "unknown field 'rho'" in e.value.message
    with pytest.raises(khsph.Error) as e:
        s.diag("energy")
    assert "unknown diagnostic" in e.value.message
    with pytest.raises(TypeError):
        s.advance()
    s.close()
    with pytest.raises(khsph.Error) as e:
        s.step(1)
    assert "closed" in e.value.message


def test_parameter_round_trip():
    table = khsph.parameters()
    assert {"nx", "density_ratio", "velocity", "zeta0", "richardson", "gravity", "sigma",
            "alpha", "xsph_epsilon", "sound_speed_factor", "background_pressure", "kernel",
            "h_over_dx", "cfl", "threads"} <= set(table)
    assert table["kernel"]["choices"] == ["quintic", "wendland2"]
    assert table["background_pressure_rule"]["choices"] == ["scaled", "positive", "dynamic"]
    assert table["walls"]["choices"] == ["ghost", "reflect", "barrier"]
    assert table["walls"]["default"] == 2
    # a new system's values: the default preset (growth_rate) governs alpha
    assert table["alpha"]["default"] == 0.0 and table["alpha"]["max"] == 10
    assert table["alpha"]["preset"] and not table["nx"]["preset"]
    assert table["scheme"]["choices"] == ["paper", "growth_rate", "shear_layer",
                                          "shear_layer_rate"]
    s = khsph.System(ri_carrier="split", richardson=0.6, ri_gravity_fraction=0.5,
                     kernel="wendland2", alpha=0.0123, nx=48, threads=2)
    p = s.params
    assert p["kernel"] == "wendland2" and p["ri_carrier"] == "split"
    assert p["alpha"] == 0.0123 and p["nx"] == 48 and p["threads"] == 2
    assert p["richardson"] == 0.6
    # Ri = g/g1 + sigma/sigma1 (docs/theory.md: g1 = 4.189, sigma1 = 106.1 for ratio 2)
    assert math.isclose(p["gravity"] / 4.189 + p["sigma"] / 106.1, 0.6, rel_tol=2e-3)
    for name, info in table.items():
        if not info["derivable"]:
            t = khsph.System()
            t.set(name, info["default"])
            # a choice reads back as its name
            want = info["choices"][int(info["default"])] if info["choices"] else info["default"]
            assert t.get(name) == want


def test_view_after_step_is_not_read_silently():
    s = small()
    x = s.field("x")
    part = x[5:10]
    s.step(1)
    for use in (lambda: x[0], lambda: x.sum(), lambda: np.mean(x), lambda: x + 1,
                lambda: part[0], lambda: str(x), lambda: list(x), lambda: repr(x),
                lambda: x.tolist(), lambda: x.copy()):
        with pytest.raises(khsph.StaleFieldError):
            use()
    fresh = s.field("x")
    assert np.isfinite(fresh.sum())
    s.close()
    with pytest.raises(khsph.StaleFieldError):
        fresh[0]


def test_view_outlives_close_without_freed_memory():
    """The C memory stays alive while a view refers to it (checked through
    the buffer the view owns), even after close() and the System is gone."""
    s = small()
    x = s.field("x")
    plain = np.asarray(x)  # a plain ndarray escapes the stale check (documented) ...
    s.close()
    del s, x
    import gc
    gc.collect()
    base = plain
    while isinstance(base, (np.ndarray, memoryview)):
        base = base.base if isinstance(base, np.ndarray) else base.obj
    # ... but its base chain still owns the C handle: the memory is not freed
    assert base._owner.ptr
    assert np.isfinite(plain.sum())


def test_growth_rate_matches_theory():
    """Same case and tolerance as the C physics test: density ratio 2,
    Ri = 0.01 by gravity, nx = 40, cosh fit below 0.05 H, within 20 % of
    G_e = 2.947 (docs/theory.md)."""
    with khsph.System(scheme="paper", nx=40, density_ratio=2, ri_carrier="gravity",
                      richardson=0.01, threads=2) as s:
        s.setup_khi()
        ts, amp = [], []
        while s.t_star < 0.6:
            ts.append(s.t_star)
            amp.append(s.diag("amplitude"))
            s.step(4)
        ge = s.linear_growth()
        assert math.isclose(ge, 2.947, abs_tol=1e-3)
        g, t0, t1 = khsph.fit_growth(ts, amp, amp[0], 0.05)
        assert abs(g / ge - 1) < 0.20, (g, ge)
        assert math.isclose(khsph.growth_rate(2, 0.01), ge, rel_tol=1e-12)


def test_omega_sheet_and_layer():
    """khsph.omega: the vortex sheet with walls agrees with growth_rate (G =
    Im(w) H / |U1 - U2|); a thin layer (k delta = 1e-4) with it within 1e-3;
    Michalke's tanh layer peaks at 0.1897 U/d near k d = 0.4446."""
    g1 = 4.189  # one unit of Ri by gravity for ratio 2 (docs/theory.md)
    w = khsph.omega(1000, 2000, 0.5, -0.5, g=0.3 * g1, h1=0.5, h2=0.5)
    assert math.isclose(w.imag, khsph.growth_rate(2, 0.3), rel_tol=1e-3)
    thin = khsph.omega(1000, 2000, 0.5, -0.5, g=0.3 * g1, h1=0.5, h2=0.5,
                       thickness=1e-4 / (2 * math.pi))
    assert abs(thin - w) / abs(w) < 1e-3
    m = khsph.omega(1, 1, 1, -1, k=0.4446, thickness=1.0)
    assert abs(m.imag - 0.1897) < 1e-4
    stable = khsph.omega(1, 1, 1, -1, k=1.05, thickness=1.0)
    assert stable.imag == 0.0 and math.isnan(stable.real)


def test_theory_helpers():
    assert math.isclose(khsph.growth_rate(2, 0, walls=False), 2.962, abs_tol=1e-3)
    assert khsph.growth_rate(10, 1.0038) == 0.0
    assert math.isclose(khsph.richardson(1000, 2000, 1.0, 4.189, 0.0), 1.0, rel_tol=1e-3)
    t = np.linspace(0, 1, 50)
    g, _, _ = khsph.fit_growth(t, 0.01 * np.exp(2 * t), 0.01, 0.05, model="exp")
    assert math.isclose(g, 2.0, rel_tol=1e-9)
    # the flow seed's response and its stable side, through the binding's model names
    g, _, _ = khsph.fit_growth(t, 0.01 * np.sinh(1.5 * t), 0.002, 0.05, model="sinh")
    assert math.isclose(g, 1.5, rel_tol=1e-6)
    g, _, _ = khsph.fit_growth(t, 0.01 * np.sin(1.2 * t), 0.002, 0.05, model="sinh")
    assert math.isclose(g, -1.2, rel_tol=1e-6)
    gn, ta = khsph.growth_eq22(t, 0.03 * (1 + 3 * t), 0.03, 0.1)
    assert math.isclose(gn, 3.0, rel_tol=1e-9)
    with pytest.raises(khsph.Error) as e:
        khsph.growth_eq22(t, 0.03 * (1 + 3 * t), 0.03, 10.0)
    assert e.value.name == "KHSPH_ERR_NODATA"


def test_snapshot_files(tmp_path):
    with small() as s:
        s.step(2)
        path = tmp_path / "s.h5"
        s.snapshot().write(path)
        snap = khsph.Snapshot.read(path)
        assert len(snap) == s.particle_count and snap.step == 2
        assert math.isclose(snap.time, s.time, rel_tol=0, abs_tol=0)
        assert snap.params["nx"] == 20
        assert np.array_equal(snap.field("y"), s.field("y", copy=True))
        assert math.isclose(snap.amplitude()[0], s.diag("amplitude"), rel_tol=1e-10)
    with pytest.raises(khsph.Error) as e:
        khsph.Snapshot.read(tmp_path / "missing.h5")
    assert e.value.name == "KHSPH_ERR_IO" and "cannot read" in e.value.message
    (tmp_path / "junk.h5").write_text("not hdf5")
    with pytest.raises(khsph.Error) as e:
        khsph.Snapshot.read(tmp_path / "junk.h5")
    assert e.value.name == "KHSPH_ERR_FORMAT"
    built = khsph.Snapshot.from_arrays(t_star=0.5, x=[0.1, 0.2], y=[0.3, 0.7], phase=[2, 1])
    built.write(tmp_path / "b.h5")
    again = khsph.Snapshot.read(tmp_path / "b.h5")
    assert again.fields == ["x", "y", "phase"] and again.t_star == 0.5


def test_mixing_thickness_function_snapshot_and_diag(tmp_path):
    """The mixing-layer thickness is one library measurement, reached three ways: for the
    particles of a run, its snapshot and the arrays, the same value; a flat interface on a
    band edge gives 0, bands mixed half and half give H."""
    with khsph.System(nx=20, scheme="paper", threads=1) as s:
        s.setup_khi()
        s.step(3)
        d = s.diag("mixing_thickness")
        snap = s.snapshot()
        snap.write(tmp_path / "m.h5")
        y, ph = s.field("y", copy=True), s.field("phase", copy=True)
        vol = s.field("mass", copy=True) / s.field("density", copy=True)
        assert d > 0
        assert math.isclose(khsph.Snapshot.read(tmp_path / "m.h5").mixing_thickness(), d,
                            rel_tol=1e-12)
        assert math.isclose(khsph.mixing_thickness(y, ph, 1, 1, 1 / 20, vol), d, rel_tol=1e-12)
    n = 20
    y = np.repeat((np.arange(n) + 0.5) / n, n)
    assert khsph.mixing_thickness(y, np.where(y < 0.5, 2, 1), band=1 / n) == 0.0
    assert math.isclose(khsph.mixing_thickness(y, 1 + np.arange(n * n) % 2, band=1 / n), 1.0)
    with pytest.raises(ValueError):
        khsph.mixing_thickness(y, y[:-1])
    with pytest.raises(khsph.Error) as e:
        khsph.mixing_thickness(y, np.ones_like(y), length=0)
    assert e.value.name == "KHSPH_ERR_RANGE"


def test_dye_measures_function_snapshot_and_diag(tmp_path):
    """The dye's measures are one library measurement, reached three ways (the run's
    diagnostics, its snapshot read back, the arrays), the same value; a dye equal to the
    heavy indicator gives the phase's measures; without the dye the snapshot has none."""
    with khsph.System(nx=20, scheme="paper", dye=1, dye_diffusivity=1e-3, threads=1) as s:
        s.setup_khi()
        s.step(3)
        z, m = s.diag("dye_amplitude"), s.diag("dye_mixing_thickness")
        s.snapshot().write(tmp_path / "d.h5")
        x, y, c = (s.field(k, copy=True) for k in ("x", "y", "dye"))
        vol = s.field("mass", copy=True) / s.field("density", copy=True)
        zs, ms = khsph.Snapshot.read(tmp_path / "d.h5").dye_measures()
        assert z > 0 and m > 0
        assert math.isclose(zs, z, rel_tol=1e-12) and math.isclose(ms, m, rel_tol=1e-12)
        assert math.isclose(khsph.dye_amplitude(x, c, 1, 1, vol), z, rel_tol=1e-12)
        assert math.isclose(khsph.dye_mixing_thickness(y, c, 1, 1, 1 / 20, vol), m,
                            rel_tol=1e-12)
        ph = s.field("phase", copy=True)
        indicator = np.where(ph == 2, 1.0, 0.0)
        assert math.isclose(khsph.dye_mixing_thickness(y, indicator, 1, 1, 1 / 20, vol),
                            khsph.mixing_thickness(y, ph, 1, 1, 1 / 20, vol), rel_tol=1e-12)
    with khsph.System(nx=20, scheme="paper", threads=1) as s:
        s.setup_khi()
        with pytest.raises(khsph.Error) as e:
            s.snapshot().dye_measures()
        assert e.value.name == "KHSPH_ERR_NODATA"
    with pytest.raises(ValueError):
        khsph.dye_amplitude(np.zeros(3), np.zeros(2))


def test_set_particles_scene():
    n = 20
    x, y = np.meshgrid((np.arange(n) + 0.5) / n, (np.arange(n) + 0.5) / n)
    x, y = x.ravel(), y.ravel()
    phase = np.where(y < 0.5, 2, 1)
    with khsph.System(nx=n, sound_speed=10.0) as s:
        s.set_particles(x, y, np.zeros_like(x), np.zeros_like(x), phase)
        assert s.particle_count == n * n
        assert s.diag("density_deviation") < 1e-12
        with pytest.raises(khsph.Error):
            s.set_particles(x, y, x, y, phase)  # already has particles
    with pytest.raises(ValueError):
        khsph.System(nx=n).set_particles(x, y[:-1], x, x, phase)


def test_plots_render(tmp_path):
    pytest.importorskip("matplotlib")
    from khsph.plot import plot_amplitude, plot_snapshot
    with small() as s:
        s.step(5)
        plot_snapshot(s, tmp_path / "snap.png")
        plot_snapshot(s.snapshot(), tmp_path / "snap2.png", vectors=False)
    t = np.linspace(0, 0.5, 20)
    plot_amplitude(t, 0.03 * np.cosh(2.9 * t), growth=2.947, path=tmp_path / "amp.png")
    for name in ("snap.png", "snap2.png", "amp.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_example_script(tmp_path):
    """examples/kh_python.py runs, reports against theory and saves both plots."""
    pytest.importorskip("matplotlib")
    import os
    import pathlib
    import subprocess
    import sys
    root = pathlib.Path(__file__).resolve().parents[2]
    env = dict(os.environ, PYTHONPATH=str(root / "python"))
    r = subprocess.run([sys.executable, str(root / "examples" / "kh_python.py"), "24",
                        str(tmp_path)], env=env, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert "linear theory G_e = 2.4801" in r.stdout and "sinh fit" in r.stdout
    assert (tmp_path / "snapshot.png").stat().st_size > 5000
    assert (tmp_path / "amplitude.png").stat().st_size > 5000


def test_constants_come_from_the_library():
    """The binding re-encodes no constant: each table is the library's names."""
    assert khsph.STATUS["KHSPH_OK"] == 0 and khsph.STATUS["KHSPH_STOPPED"] == 1
    for name, code in khsph.STATUS.items():
        assert _lib.errname(code).decode() == name
    assert khsph.PARAM_FLAGS == {"structural": 1, "integer": 2, "choice": 4, "derivable": 8,
                                 "preset": 16}
    assert khsph.SOURCES == ("default", "preset", "caller", "derived")
    assert khsph.FIT_MODELS == ("exp", "cosh", "sinh", "by_seed")
    assert khsph.STOPS == ("none", "amplitude", "roughness", "saturated")
    assert khsph.HISTORY_COLUMNS[:4] == ("step", "t", "tstar", "amplitude")
    assert "rate" in khsph.GROWTH_ITEMS and khsph.GROWTH_FLAGS["fitted"] == 1


def test_presets_and_sources():
    """A caller's value wins over the preset, set before or after it; every
    parameter says where its value comes from."""
    with khsph.System(alpha=0.002, scheme="paper") as s:
        assert s.get("alpha") == 0.002 and s.source("alpha") == "caller"
        assert s.get("zeta0") == 0.03 and s.source("zeta0") == "preset"
        assert s.get("seed") == "displacement"
    with khsph.System() as s:
        assert s.get("scheme") == "growth_rate" and s.source("scheme") == "default"
        s.set("scheme", "paper")
        s.set("alpha", 0.004)
        s.set("scheme", "growth_rate")
        src = s.sources
        assert s.get("alpha") == 0.004 and src["alpha"] == "caller"
        assert src["richardson"] == "derived" and src["nx"] == "default"
        governed = [n for n, i in khsph.parameters().items() if i["preset"]]
        assert {src[n] for n in governed if n != "alpha"} == {"preset"}
        assert "shear_thickness" in governed and s.get("shear_thickness") == 0
    with khsph.System(scheme="shear_layer") as s:
        assert s.get("shear_thickness") == 0.05 and s.get("seed") == "flow"
        assert s.get("fit_hi") == 0.02 and s.get("stop_roughness") == 0


def test_history_stop_rules_and_growth(tmp_path):
    """The library records the history, a stop rule ends advance() with its
    name, and growth() measures the history; a checkpoint continues the run,
    its history and its stop state bit for bit."""
    with small(stop_amplitude=0.045) as s:
        assert s.advance(t_star=1.0) == "amplitude"
        assert s.stop_reason == "amplitude"
        h = s.history()
        assert set(h) == set(khsph.HISTORY_COLUMNS)
        assert h["amplitude"][-1] > 0.045 and (h["amplitude"][:-1] <= 0.045).all()
        assert s.advance(t_star=1.0) == "amplitude"  # stays met, no step
        assert s.step_count == h["step"][-1]
        s.set("stop_amplitude", 0.0)
        assert s.step(3) is None
        s.checkpoint(tmp_path / "c.h5")
        s.step(20)
        with khsph.System.restart(tmp_path / "c.h5", threads=2) as r:
            assert r.source("scheme") == "caller" and r.get("threads") == 2
            r.step(20)
            for name, a in r.history().items():
                assert np.array_equal(a, s.history(name)), name
            assert np.array_equal(r.field("x", copy=True), s.field("x", copy=True))
        g = s.growth()
        assert g["model"] == "cosh" and g["message"] == ""
        assert "fitted" in g["flags"] and math.isfinite(g["rate"])
        same = s.growth_of(h["tstar"], h["amplitude"], model="exp")
        assert same["model"] == "exp" and same["samples"] >= 4
        none = s.growth_of([0.0, 0.1], [0.03, 0.031])
        assert math.isnan(none["rate"]) and "samples in the window" in none["message"]
    with pytest.raises(khsph.Error) as e:
        khsph.System.restart(tmp_path / "missing.h5")
    assert e.value.name == "KHSPH_ERR_IO" and "missing.h5" in e.value.message
    with pytest.raises(khsph.Error) as e:
        khsph.System().growth(model="linear")
    assert "unknown fit model" in e.value.message


def _lattice_system(band, nx=40):
    """A resting two-fluid lattice of nx x nx particles (heavy below H/2)."""
    s = khsph.System(nx=nx, density_ratio=2, richardson=0, ri_carrier="gravity",
                     sound_speed=10.0, shear_thickness=0, sample_every=0, stop_amplitude=0,
                     stop_roughness=0, roughness_band=band)
    dx = 1.0 / nx
    g = (np.arange(nx) + 0.5) * dx
    X, Y = [a.ravel() for a in np.meshgrid(g, g, indexing="xy")]
    return s, X, Y, dx


def _roughness(band, ux_of):
    s, X, Y, dx = _lattice_system(band)
    s.set_particles(X + ux_of(X, Y, dx), Y, 0 * X, 0 * X, np.where(Y < 0.5, 2, 1))
    r = s.diag("roughness")
    assert s.snapshot().roughness() == pytest.approx(r, rel=1e-12)  # a snapshot's is the same
    return r, dx


def test_roughness_band_leaves_out_the_bulk():
    """roughness_band: the heavy rows far from the interface drop out of the
    roughness.  Random x offsets of 10^-3 dx in the 4 rows by the bottom wall
    (0.4 H below the interface) give the unweighted roughness at least
    10^-5 dx; with the weight exp(-(y - y_m)^2 / (2 (0.05 H)^2)) (e^-32 there)
    it is below 10^-6 of that."""
    rng = np.random.default_rng(7)

    def bulk(X, Y, dx):
        return np.where(Y < 4 * dx, 1e-3 * dx * rng.standard_normal(X.size), 0.0)

    r0, dx = _roughness(0.0, bulk)
    rng = np.random.default_rng(7)
    r1, _ = _roughness(0.05, bulk)
    assert r0 > 1e-5 * dx
    assert r1 < 1e-6 * r0


def test_roughness_band_keeps_the_interface():
    """An x offset a sin(m k x) (m = nx/8, one of the roughness modes) of the
    3 heavy rows under the interface: the roughness with and without the
    weight is its definition, (2/L) sqrt(sum_m |sum_heavy w_i V_i e^{-i m k
    x_i}|^2) over m = nx/8 .. nx/4 with V_i = m_i / rho_i and w_i = exp(-(y_i -
    y_m)^2 / (2 b^2 H^2)), y_m = (heavy volume) / L (within 1e-9), and the
    weight keeps most of it (the rows lie within 0.0625 H of the interface,
    weights 0.46-0.97)."""
    nx, b = 40, 0.05
    m = nx // 8

    def corrugate(X, Y, dx):
        rows = (Y < 0.5) & (Y > 0.5 - 3 * dx)
        return np.where(rows, 1e-6 * dx * np.sin(2 * math.pi * m * X), 0.0)

    got = {}
    for band in (0.0, b):
        s, X, Y, dx = _lattice_system(band, nx)
        s.set_particles(X + corrugate(X, Y, dx), Y, 0 * X, 0 * X, np.where(Y < 0.5, 2, 1))
        x, y = np.asarray(s.field("x")), np.asarray(s.field("y"))
        heavy = np.asarray(s.field("phase")) == 2
        V = (np.asarray(s.field("mass")) / np.asarray(s.field("density")))[heavy]
        w = np.exp(-(y[heavy] - V.sum()) ** 2 / (2 * band * band)) if band > 0 else 1.0
        k = 2 * math.pi * np.arange(nx // 8, nx // 4 + 1)
        S = ((w * V)[:, None] * np.exp(-1j * np.outer(x[heavy], k))).sum(0)
        want = 2.0 * np.sqrt((np.abs(S) ** 2).sum())
        got[band] = s.diag("roughness")
        assert got[band] == pytest.approx(want, rel=1e-9)
    assert 0.5 < got[b] / got[0.0] < 1.0
