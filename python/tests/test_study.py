"""Studies on dask.distributed (scripts/study.py): reproduce.py --smoke on the default
LocalCluster of 2 workers survives one worker process killed with SIGKILL in the middle of a run
(the run is rerun elsewhere; every run's result is there once, whole), and the same study on a
separate scheduler with two workers started from this environment gives the same numbers, wall
times aside."""
import csv
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
REPRODUCE = ROOT / "scripts" / "reproduce.py"
TABLES = ("fig3a.csv", "resolution.csv", "components.csv", "critical.csv", "stable.csv")
RUNS = {"g_r2_ri0", "g_r2_ri0.6", "g_r2_ri1.2", "g_r2_ri0.3", "res_nx20", "res_nx24",
        "comp_laplace"}

pytest.importorskip("distributed", reason="dask.distributed is not installed")
if not (ROOT / "build" / "tools" / "khsph-run").exists():
    pytest.skip("build/tools/khsph-run not built", allow_module_level=True)


def _parent(pid):
    """The parent process id of pid (0 if gone)."""
    try:
        return int(pathlib.Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, ValueError, IndexError):
        return 0


def _khsph_runs_under(folder):
    """(pid, its worker's pid) of every khsph-run process writing below `folder`: the run's
    parent is scripts/study_run.py, whose parent is the dask worker process."""
    found = []
    for d in pathlib.Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            cmd = (d / "cmdline").read_bytes().split(b"\0")
        except OSError:
            continue
        if cmd and cmd[0].endswith(b"khsph-run") and any(str(folder).encode() in c for c in cmd):
            found.append((int(d.name), _parent(_parent(int(d.name)))))
    return found


def _tables(docs):
    """Every table of a study without its wall-time column."""
    out = {}
    for name in TABLES:
        with open(docs / name) as f:
            out[name] = [{k: v for k, v in r.items() if k != "wall_seconds"}
                         for r in csv.DictReader(f)]
    return out


def _check_results(out):
    names = {d.name for d in out.iterdir() if not d.name.startswith(".")}
    assert names == RUNS
    for name in names:
        res = out / name / ("result.json" if name.startswith("comp_") else "summary.json")
        data = json.loads(res.read_text())  # whole, parsable
        assert data.get("status", "ok") in ("ok", "unstable") or "measured" in data
        assert json.loads((out / name / "run.json").read_text())["kind"]


@pytest.fixture(scope="module")
def local_study(tmp_path_factory):
    """--smoke on the default LocalCluster (2 workers), one worker SIGKILLed mid-run."""
    tmp = tmp_path_factory.mktemp("local")
    out, docs = tmp / "out", tmp / "docs"
    p = subprocess.Popen([sys.executable, str(REPRODUCE), "--smoke", "--workers", "2",
                          "--out", str(out), "--docs", str(docs)],
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    killed = None
    deadline = time.time() + 60
    while killed is None and time.time() < deadline and p.poll() is None:
        for pid, worker in _khsph_runs_under(out / ".attempts"):
            if worker > 1 and worker != p.pid:
                os.kill(worker, signal.SIGKILL)  # the worker process, with a run in flight
                killed = (pid, worker)
                break
        time.sleep(0.01)
    log, _ = p.communicate(timeout=300)
    return dict(rc=p.returncode, log=log, killed=killed, out=out, docs=docs)


def test_a_killed_worker_costs_only_its_run(local_study):
    s = local_study
    assert s["killed"], "no run was caught in flight to kill its worker:\n" + s["log"]
    assert s["rc"] == 0, s["log"]
    run_pid, worker = s["killed"]
    assert not pathlib.Path(f"/proc/{worker}").exists()
    _check_results(s["out"])
    assert "no result" not in s["log"], s["log"]


def test_a_scheduler_gives_the_same_results(local_study, tmp_path):
    venv_bin = pathlib.Path(sys.executable).parent
    sched_file = tmp_path / "scheduler.json"
    procs = [subprocess.Popen([str(venv_bin / "dask"), "scheduler", "--no-dashboard",
                               "--host", "127.0.0.1", "--port", "0",
                               "--scheduler-file", str(sched_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        for _ in range(200):
            if sched_file.exists() and sched_file.stat().st_size:
                break
            time.sleep(0.1)
        address = json.loads(sched_file.read_text())["address"]
        for _ in range(2):
            procs.append(subprocess.Popen([str(venv_bin / "dask"), "worker", address,
                                           "--nthreads", "1", "--no-dashboard"],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        out, docs = tmp_path / "out", tmp_path / "docs"
        r = subprocess.run([sys.executable, str(REPRODUCE), "--smoke", "--scheduler", address,
                            "--out", str(out), "--docs", str(docs)],
                           capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stdout + r.stderr
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)
    _check_results(out)
    assert _tables(docs) == _tables(local_study["docs"])
    a = json.loads((docs / "summary.json").read_text())
    b = json.loads((local_study["docs"] / "summary.json").read_text())
    assert a == b


def test_attempts_of_a_running_study_stay(tmp_path):
    """A study removes the attempts an earlier, dead study left in its runs folder, but not
    those of a study running there now (which holds OUT/.attempts.lock)."""
    import fcntl
    sys.path.insert(0, str(ROOT / "scripts"))
    import study
    left = tmp_path / ".attempts" / "a_run-0123456789ab"
    left.mkdir(parents=True)
    with open(tmp_path / ".attempts.lock", "a") as other:  # a study running here
        fcntl.flock(other, fcntl.LOCK_SH)
        with study.attempts_guard(str(tmp_path)):
            assert left.is_dir()
    with study.attempts_guard(str(tmp_path)):  # the other one has ended
        assert not left.exists()


def test_layer_study_smoke(tmp_path):
    """scripts/layer_study.py end to end at nx 16 and 20 (density ratio 2, Ri 0): every table
    is written, the rate is measured over (part of) the preset's window at both resolutions,
    every window of WINDOWS is tried, and the nonlinear columns and the resolution pair are
    there."""
    runs, docs = tmp_path / "runs", tmp_path / "docs"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "layer_study.py"), "--nx", "16,20",
                        "--ratios", "2", "--ri", "0", "--workers", "2", "--out", str(runs),
                        "--docs", str(docs)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    linear = list(csv.DictReader(open(docs / "linear.csv")))
    assert [row["nx"] for row in linear] == ["16", "20"]
    for row in linear:
        assert row["status"] == "ok" and float(row["tstar_end"]) == 4
        # the window as run: at most the preset's 0.2 zeta0 .. 0.02 H = 10 zeta0, ln 50 e-folds
        assert 1.0 < float(row["efolds"]) <= math.log(50) + 1e-9
        assert 0 < float(row["mode_efolds"]) < float(row["efolds"])
        assert 0 <= float(row["follow_max"]) < 1
        assert float(row["G_theory"]) > 1.7 and float(row["G"]) > 0
    # the critical layer's thickness is one length, so in particle spacings it scales with nx
    crit = [float(row["critical_dx"]) for row in linear]
    assert crit[0] > 0 and abs(crit[1] / crit[0] - 20 / 16) < 1e-5  # the CSV keeps 6 digits
    windows = list(csv.DictReader(open(docs / "window.csv")))
    assert len(windows) == 2 * 8
    # the preset's windows all span 3 e-folds (hi / lo >= 20): none is left out as shorter
    assert not [w for w in windows if w["flags"] == "under_3_efolds"]
    # where the roughness passes 0.001, 0.01, 0.1 dx (at this coarse grid all three before
    # t* = 2): in that order in time, after the start
    rough = list(csv.DictReader(open(docs / "roughness.csv")))
    assert [row["nx"] for row in rough] == ["16", "20"]
    for row in rough:
        ts = [float(row[f"tstar_rough{lv}"]) for lv in ("0.001", "0.01", "0.1")]
        seen = [x for x in ts if x == x]
        assert len(seen) == 3 and seen == sorted(seen) and all(x > 0 for x in seen)
        assert all((float(row[f"follow_rough{lv}"]) == float(row[f"follow_rough{lv}"])) == (x == x)
                   for lv, x in zip(("0.001", "0.01", "0.1"), ts))
    nonlinear = list(csv.DictReader(open(docs / "nonlinear.csv")))
    assert all(float(row["mix_4"]) > float(row["mix_2"]) > 0 for row in nonlinear)
    conv = list(csv.DictReader(open(docs / "convergence.csv")))
    assert len(conv) == 1 and conv[0]["resolutions"] == "16 20"
    assert (docs / "layer.png").stat().st_size > 5000


def test_stability_map_smoke(tmp_path):
    """scripts/stability_map.py end to end at nx 16 (growth_rate, density ratio 2, Ri 0 and
    Ri 2 by gravity and by surface tension): every point gets a class from the library's
    measurement, t* reached is at most 4, Ri 0 has a finite rate error against the sheet's
    theory, the stable side (Ri 2 > Ri_c = 1.0037) has no theory rate, a failure names its
    cause, and the tables and the figure are written."""
    runs, docs = tmp_path / "runs", tmp_path / "docs"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "stability_map.py"), "--nx", "16",
                        "--presets", "growth_rate", "--ratios", "2", "--ri", "0", "2",
                        "--no-scans", "--workers", "2", "--runs", str(runs), "--out",
                        str(docs)], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr[-2000:]
    rows = list(csv.DictReader(open(docs / "map.csv")))
    assert sorted((row["ri"], row["carrier"]) for row in rows) == [
        ("0", "gravity"), ("2", "gravity"), ("2", "sigma")]
    classes = {"accurate", "within 5 %", "inaccurate", "failed", "stable side", "slow"}
    for row in rows:
        assert row["cls"] in classes
        assert 0 < float(row["tstar_reached"]) <= 4
        assert (row["cls"] == "failed") == (row["cause"] != "")
        if row["ri"] == "0":
            assert float(row["G_theory"]) > 2.6 and math.isfinite(float(row["error"]))
        else:
            assert float(row["G_theory"]) == 0 and row["cls"] in ("stable side", "failed")
    assert (docs / "map.png").stat().st_size > 5000
    assert list(csv.DictReader(open(docs / "scans.csv"))) == []
