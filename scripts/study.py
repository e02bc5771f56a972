"""Studies of many runs on dask.distributed: the engine that reproduce.py, stability_map.py
and speed_accuracy.py submit their runs through.

- Where the runs go: with no flag a LocalCluster on this machine (one worker process per
  core, one thread each; --workers N); --scheduler ADDR a running scheduler (`dask scheduler`
  and `dask worker ADDR` on any machines that share the output folder); --slurm a
  dask-jobqueue SLURMCluster (--slurm-partition, --slurm-account, --slurm-walltime,
  --slurm-jobs).  No scheduler of our own: dask places, runs and retries the tasks.
- A run is a dict: name, kind ("khi": khsph-run on a case file with --set keys;
  "component": scripts/components.py), its settings.  Its result lives in OUT/NAME/ and counts
  (is_cached) only if it was made with the settings the run resolves to now, so a study
  resumes where it stopped and a changed preset or default is run again.
- Each attempt writes into a fresh folder OUT/.attempts/NAME-UUID/ and, when complete, is
  renamed into OUT/NAME/ in one step: a result is never half-written, never written twice, and
  an attempt that dies (its worker killed) leaves no result behind.  The run's process dies with
  its worker (PR_SET_PDEATHSIG), and dask reruns the task on another worker; a run that fails by
  its physics (khsph-run exit 1) is a result, not an error, and is not rerun.  A study starts
  by removing the attempts a dead study left, unless another study is running on the same
  runs folder (OUT/.attempts.lock): two studies may share one.
- One progress line: done / total, running, the estimated time left.
"""
import contextlib
import ctypes
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import uuid

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RUN = os.path.join(ROOT, "build", "tools", "khsph-run")
CASES = os.path.join(ROOT, "examples", "cases")
VENV_PYTHON = os.path.join(ROOT, ".venv", "bin", "python")
NEEDED = ("numpy", "matplotlib", "dask", "distributed")


def ensure_environment():
    """Run the calling script under the project's virtual environment with what studies need
    (numpy, matplotlib, dask, distributed) and a built khsph-run: installed here, as
    scripts/test.sh installs what the tests need, when missing (scripts/setup.sh)."""
    missing = []
    for mod in NEEDED:
        try:
            __import__(mod)
        except ImportError:
            missing.append(mod)
    if not missing and os.path.exists(RUN):
        return
    if os.environ.get("KHSPH_STUDY_SETUP") == "1":
        sys.exit(f"study: still missing {', '.join(missing) or RUN} after the set-up")
    print(f"study: setting up ({', '.join(missing) or 'build'} missing): scripts/setup.sh",
          file=sys.stderr)
    setup = (f'. "{ROOT}/scripts/setup.sh" && khsph_install_system && '
             f'khsph_install_python {" ".join(NEEDED)} && khsph_configure')
    subprocess.run(["bash", "-c", setup], check=True)
    os.environ["KHSPH_STUDY_SETUP"] = "1"
    os.execv(VENV_PYTHON, [VENV_PYTHON] + sys.argv)


def add_cluster_args(ap, workers=None):
    """The options that choose where a study's runs go."""
    g = ap.add_argument_group("where the runs go (dask.distributed)")
    g.add_argument("--workers", type=int, default=workers,
                   help="worker processes of the local cluster (default: one per core)")
    g.add_argument("--scheduler", metavar="ADDR",
                   help="a running dask scheduler, e.g. tcp://host:8786 (its workers must see "
                        "this checkout and the output folder at the same paths)")
    g.add_argument("--slurm", action="store_true",
                   help="a SLURM cluster through dask-jobqueue (pip install dask-jobqueue)")
    g.add_argument("--slurm-partition", help="SLURM partition (queue)")
    g.add_argument("--slurm-account", help="SLURM account")
    g.add_argument("--slurm-walltime", default="04:00:00", help="per job (default 04:00:00)")
    g.add_argument("--slurm-jobs", type=int, default=4, help="jobs to start (default 4)")
    g.add_argument("--slurm-cores", type=int, default=16,
                   help="cores per job: one worker process per core (default 16)")
    g.add_argument("--slurm-memory", default="32GB", help="memory per job (default 32GB)")
    return g


@contextlib.contextmanager
def open_client(a, threads_per_run=1):
    """A dask Client for the options of add_cluster_args (a context manager: the cluster it
    started is closed after)."""
    import dask
    from dask.distributed import Client, LocalCluster
    # a task whose worker dies is rerun up to this many times before the study gives up on it
    dask.config.set({"distributed.scheduler.allowed-failures": 5})
    if a.scheduler:
        with Client(a.scheduler) as client:
            yield client
        return
    if a.slurm:
        try:
            from dask_jobqueue import SLURMCluster
        except ImportError:
            sys.exit("study: --slurm needs dask-jobqueue (.venv/bin/pip install dask-jobqueue)")
        cluster = SLURMCluster(queue=a.slurm_partition, account=a.slurm_account,
                               walltime=a.slurm_walltime, cores=a.slurm_cores,
                               processes=max(1, a.slurm_cores // threads_per_run),
                               memory=a.slurm_memory, python=sys.executable)
        cluster.scale(jobs=a.slurm_jobs)
    else:
        n = a.workers or max(1, (os.cpu_count() or 1) // threads_per_run)
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None)
    with cluster, Client(cluster) as client:
        yield client


# ---- what a run resolves to, and whether a stored result is still valid ----
_resolved = {}


def probe(case, sets):
    """What khsph-run makes of a case file and --set list now, preset and defaults included
    (khsph-run --print-settings): (parameters, runner), or None where it fails."""
    key = json.dumps([case, sets])
    if key not in _resolved:
        cmd = [RUN, case, "--print-settings"]
        for kv in sets:
            cmd += ["--set", kv]
        p = subprocess.run(cmd, capture_output=True, text=True)
        s = json.loads(p.stdout) if p.returncode == 0 else None
        _resolved[key] = None if s is None else (s["parameters"], s["runner"])
    return _resolved[key]


# Parameters that do not change a run's result (results are thread-independent).
PROBE_IGNORED = {"threads"}


def same_settings(stored, run):
    """True when a stored summary.json was made with the settings that the run's case and sets
    resolve to now: every library parameter (but threads) and runner key the same.  A preset or
    default that changed since makes the stored result stale although its sets are the same; so
    does a key the stored summary lacks."""
    now = probe(case_path(run), run["sets"])
    if now is None:
        return False
    for have, part in zip((stored.get("parameters", {}), stored.get("runner", {})), now):
        for k, v in part.items():
            if k not in PROBE_IGNORED and have.get(k) != v:
                return False
    return True


def case_path(run, root=ROOT):
    """The run's case file in the checkout at root."""
    return os.path.join(root, "examples", "cases", run.get("case") or "base.ini")


def result_path(run, out):
    """The run's folder and its result file."""
    d = os.path.join(out, run["name"])
    return d, os.path.join(d, "summary.json" if run["kind"] == "khi" else "result.json")


def run_key(run):
    """What a result was made from, as recorded in its run.json."""
    return dict(kind=run["kind"], case=run.get("case"), sets=run["sets"], check=run.get("check"),
                nx=run.get("nx"))


def is_cached(run, out):
    """The run's result exists, was made with the same case and sets (run.json), and, for a
    KHI run, with the same resolved settings (same_settings)."""
    d, res = result_path(run, out)
    keyfile = os.path.join(d, "run.json")
    if not (os.path.exists(res) and os.path.exists(keyfile)):
        return False
    try:
        if json.load(open(keyfile)) != run_key(run):
            return False
        return run["kind"] != "khi" or same_settings(json.load(open(res)), run)
    except (OSError, ValueError):
        return False


# ---- one run, on a worker ----
def _die_with_parent():
    """preexec_fn: the run's process gets SIGKILL when the worker that started it dies."""
    try:
        ctypes.CDLL(None).prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def execute(run, out, threads, root=ROOT):
    """Run one study run into OUT/NAME/ atomically; returns (name, state, seconds).  A KHI run
    that fails by its physics (exit 1, summary written) is a result; a run that leaves no
    result raises.  A worker runs it as `scripts/study_run.py` (task_command), so that a task
    is a plain command line that any worker can run."""
    final, res = result_path(run, out)
    attempts = os.path.join(out, ".attempts")
    os.makedirs(attempts, exist_ok=True)
    work = os.path.join(attempts, f"{run['name']}-{uuid.uuid4().hex[:12]}")
    os.makedirs(work)
    t0 = time.time()
    # the OpenMP wait policy is the caller's (libgomp's default spins, then sleeps): PASSIVE
    # made a 2-thread run no faster than a 1-thread one in a quiet spell (docs/PERFORMANCE.md)
    env = dict(os.environ, PYTHONPATH=os.path.join(root, "python"))
    if run["kind"] == "khi":
        cmd = [os.path.join(root, "build", "tools", "khsph-run"), case_path(run, root), "--quiet",
               "--out", work]
        for s in run["sets"] + [f"threads={threads}"]:
            cmd += ["--set", s]
        result = os.path.join(work, "summary.json")
    else:
        result = os.path.join(work, "result.json")
        cmd = [sys.executable, os.path.join(root, "scripts", "components.py"), run["check"],
               "--nx", str(run["nx"]), "--threads", str(threads), "--json", result]
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, preexec_fn=_die_with_parent)
    if not os.path.exists(result):
        shutil.rmtree(work, ignore_errors=True)
        raise RuntimeError(f"{run['name']}: no result (exit {p.returncode}): "
                           f"{p.stderr.strip()[-300:]}")
    with open(os.path.join(work, "run.json"), "w") as f:
        json.dump(run_key(run), f)
    # the finished attempt replaces an older (stale) result in one rename
    if os.path.exists(final):
        stale = os.path.join(attempts, f"stale-{run['name']}-{uuid.uuid4().hex[:12]}")
        os.rename(final, stale)
        shutil.rmtree(stale, ignore_errors=True)
    os.rename(work, final)
    return run["name"], "done" if p.returncode == 0 else f"exit {p.returncode}", time.time() - t0


def write_csv(path, rows, keys=None):
    """A study table: rows (dicts) as CSV, the columns `keys` (default: the first row's), floats
    with 6 significant digits."""
    import csv
    keys = keys or list(rows[0].keys())
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


# ---- the study ----
class Progress:
    """One progress line on stderr: done / total, running, time left."""

    def __init__(self, total):
        self.total, self.done, self.t0, self.last = total, 0, time.time(), 0.0

    def show(self, running, force=False):
        now = time.time()
        if not force and now - self.last < 1.0:
            return
        self.last = now
        el = now - self.t0
        left = el / self.done * (self.total - self.done) if self.done else float("nan")
        eta = f"{int(left // 60)}:{int(left % 60):02d}" if left == left else "?"
        print(f"\rstudy: {self.done}/{self.total} done, {running} running, {eta} left   ",
              end="", file=sys.stderr, flush=True)


def task_command(run, out, threads):
    """The command line a worker runs for one run: scripts/study_run.py under this Python,
    killed with its worker (setpriv --pdeathsig, util-linux) so that a lost worker leaves no
    run behind it; the task itself is subprocess.run, which every worker can unpickle."""
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "study_run.py"),
           json.dumps(dict(run=run, out=os.path.abspath(out), threads=threads, root=ROOT))]
    setpriv = shutil.which("setpriv")
    return ([setpriv, "--pdeathsig", "KILL"] if setpriv else []) + cmd


def task_result(future):
    """(name, state, seconds) of a finished task, or RuntimeError when the run left no
    result (after dask's retries)."""
    try:
        done = future.result()
    except subprocess.CalledProcessError as e:
        raise RuntimeError((e.stderr or "").strip()[-400:] or f"exit {e.returncode}") from None
    name, state, sec = json.loads(done.stdout.strip().splitlines()[-1])
    return name, state, sec


def run_study(client, runs, out, threads=1, more=None, priority=None, log=print):
    """Run every run that has no valid result yet, through the client, and return the number
    that left no result.  more(finished_run or None) may return runs to add as results arrive
    (an adaptive study: the next bisection point); it is asked once at the start too.
    priority(run): dask runs higher numbers first."""
    with attempts_guard(out):
        return _run_study(client, runs, out, threads, more, priority, log)


@contextlib.contextmanager
def attempts_guard(out):
    """Held while a study runs on OUT: a shared lock on OUT/.attempts.lock.  The attempts a
    study left behind (OUT/.attempts/, from a study that was killed) are removed first, but
    only when no other study holds the lock: two studies on one runs folder at once keep each
    other's attempts in flight."""
    import fcntl
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, ".attempts.lock"), "a") as lock:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
            shutil.rmtree(os.path.join(out, ".attempts"), ignore_errors=True)
        except BlockingIOError:
            pass  # another study is running here: its attempts stay
        fcntl.flock(lock, fcntl.LOCK_SH)
        yield


def _run_study(client, runs, out, threads, more, priority, log):
    from dask.distributed import as_completed
    todo = [r for r in runs if not is_cached(r, out)]
    for r in runs:
        if r not in todo:
            log(f"{r['name']}: cached")
    prog = Progress(len(todo))
    futures = {}
    pending = as_completed()

    def submit(r):
        # a task whose command fails (killed, no result) is tried twice more; a worker lost
        # under it is replaced and the task rerun (allowed-failures).  Every run's key has
        # the one prefix "khsph-run" (dask groups tasks by it): as one group the runs wait on
        # the scheduler and each goes to the next free worker; with a prefix per run each
        # was a group of its own, handed out at once, and a free worker could sit idle while
        # runs queued on a busy one
        f = client.submit(subprocess.run, task_command(r, out, threads), capture_output=True,
                          text=True, check=True, retries=2,
                          key=f"khsph-run-{uuid.uuid4().hex}", pure=False,
                          priority=priority(r) if priority else 0)
        futures[f] = r
        pending.add(f)

    def follow(done):
        """The runs that `more` adds after `done`; one already cached counts as done."""
        for new in (more(done) if more else None) or []:
            if is_cached(new, out):
                log(f"{new['name']}: cached")
                follow(new)
            else:
                prog.total += 1
                submit(new)

    for r in todo:
        submit(r)
    follow(None)
    failed = 0
    for f in pending:
        r = futures.pop(f)
        prog.done += 1
        try:
            name, state, sec = task_result(f)
            msg = f"{name}: {state} ({sec:.0f} s)"
        except Exception as e:  # noqa: BLE001 - a run without a result, reported and counted
            failed += 1
            msg = f"{r['name']}: no result: {e}"
        print("\r", end="", file=sys.stderr)
        log(f"[{prog.done}/{prog.total}] {msg}")
        follow(r)
        prog.show(len(futures))
    prog.show(0, force=True)
    print(file=sys.stderr)
    return failed
