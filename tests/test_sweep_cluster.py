"""Sweeps on Dask: the same histories as ``fefric run`` one by one, failures recorded,
a killed worker's variant rerun, ``--resume`` after an interrupt, the Python API."""

import contextlib
import csv
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from fefric.cli import main  # noqa: E402
from fefric.io.scene import scene_from_dict  # noqa: E402
from fefric.run import run_scene  # noqa: E402
from fefric.sweeps.folders import publish  # noqa: E402
from fefric.sweeps.task import VariantJob, run_variant  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SCENE = """
[mesh]
box = [1.0, 1.0, 0.5]
cells = [3, 3, 2]
[friction]
limit = "elliptic"
c1 = 0.4
c2 = 0.2
theta = 0.5
potential = "elliptic"
p = 0.5
[[load]]
steps = 2
displacement = [0.0, 0.0, -0.01]
[[load]]
steps = 18
displacement = [0.06, 0.02, -0.01]
"""
#: six variants; v002 cannot converge (one Newton iteration per attempt)
SWEEP = """
scene = "block.toml"
mode = "zip"
[parameters]
friction.theta = [0.0, 0.3, 0.6, 0.9, 1.2, 1.5]
friction.p = [0.2, 0.4, 0.6, 0.8, 0.3, 0.5]
solver.max_iterations = [25, 25, 1, 25, 25, 25]
"""
IDS = [f"v{i:03d}" for i in range(6)]


def _files(tmp_path, sweep=SWEEP):
    (tmp_path / "block.toml").write_text(SCENE)
    path = tmp_path / "sweep.toml"
    path.write_text(textwrap.dedent(sweep))
    return path


def _sweep(args, **kw):
    cmd = [sys.executable, "-m", "fefric", "sweep", *args]
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def _sweep_on_a_terminal(sweep, out):
    """The sweep on 2 workers in a process group of its own, as a terminal's job: Ctrl-C
    there is ``os.killpg(proc.pid, signal.SIGINT)`` (tests/conftest.py: SIGINT as a
    terminal has it)."""
    args = [str(sweep), "--out", str(out), "--workers", "2"]
    return _sweep(args, start_new_session=True)


def _rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def _finished_rows(out):
    try:
        return sum(r["status"] in ("ok", "failed") for r in _rows(out / "summary.csv"))
    except (OSError, KeyError):
        return 0


def _history(folder):
    rows = _rows(Path(folder) / "history.csv")
    keys = [k for k in rows[0] if k != "wall_s"]
    return np.array([[float(r[k]) for k in keys] for r in rows])


def _reference(tmp_path, out, vid, capsys):
    """``fefric run`` of the variant's own scene.toml: (exit status, folder, stderr)."""
    ref = tmp_path / "ref" / vid
    status = main(["run", str(out / vid / "scene.toml"), "--out", str(ref), "--quiet"])
    return status, ref, capsys.readouterr().err


def _assert_same_history(folder, ref):
    np.testing.assert_allclose(_history(folder), _history(ref), rtol=1e-12, atol=1e-15)


def test_sweep_on_two_processes_equals_runs_one_by_one(tmp_path, capsys):
    sweep = _files(tmp_path)
    out = tmp_path / "out"
    proc = _sweep([str(sweep), "--out", str(out), "--workers", "2"])
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 3, err  # one variant failed, the others finished
    assert "Traceback" not in err and "WARNING" not in err
    summary = {r["variant"]: r for r in _rows(out / "summary.csv")}
    assert list(summary) == IDS
    assert [summary[v]["status"] for v in IDS] == ["ok", "ok", "failed", "ok", "ok", "ok"]
    assert len({summary[v]["worker"] for v in IDS}) == 2  # both worker processes ran some
    assert f"1 of 6 variants failed (the others finished); summary in {out / 'summary.csv'}" in err
    for vid in IDS:
        status, ref, ref_err = _reference(tmp_path, out, vid, capsys)
        row = summary[vid]
        if vid == "v002":  # the same failure, with the same converged steps kept
            assert status == 3
            reason = ref_err.strip().removeprefix("fefric: error: ")
            # the same line but for the folder
            assert row["message"].rsplit(" kept in ", 1)[0] == reason.rsplit(" kept in ", 1)[0]
            assert row["message"].endswith(f" kept in {out / vid}")
            assert f"  v002: {row['message']}" in err
            assert not (out / vid / "history.csv").exists() or len(
                _rows(out / vid / "history.csv")
            ) == len(_rows(ref / "history.csv"))
            continue
        assert status == 0
        _assert_same_history(out / vid, ref)
        last = _rows(ref / "history.csv")[-1]
        assert float(row["Fn"]) == float(last["Fn"]) and int(row["steps"]) == 20
        assert float(row["Ft1_Fn"]) == pytest.approx(float(last["Ft1"]) / float(last["Fn"]), 1e-15)
        ft = math.hypot(float(last["Ft1"]), float(last["Ft2"]))
        assert float(row["Ft_Fn"]) == pytest.approx(ft / float(last["Fn"]), rel=1e-15)
        iterations = [int(r["newton_iterations"]) for r in _rows(ref / "history.csv")]
        assert int(row["newton_total"]) == sum(iterations)
        assert int(row["newton_max"]) == max(iterations)
        assert len(list((out / vid).glob("step_*.vtu"))) == 20  # an ordinary run folder
    assert not (out / ".scratch").exists()


@pytest.fixture(scope="module")
def cluster():
    """A LocalCluster of two single-threaded worker processes, and a client of it."""
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
        ) as c,
        distributed.Client(c) as client,
    ):
        yield c, client


def test_killed_worker_variant_is_rerun(tmp_path, cluster, capsys):
    c, client = cluster
    sweep = _files(tmp_path)
    out = tmp_path / "out"
    proc = _sweep([str(sweep), "--out", str(out), "--scheduler", c.scheduler_address])
    killed = None
    deadline = time.monotonic() + 120
    while killed is None and time.monotonic() < deadline:
        for history in (out / ".scratch").glob("*/history.csv"):
            if len(_rows(history)) >= 3:  # a variant is under way: kill its worker
                variant = history.parent.name.split(".")[0]
                for worker, keys in client.processing().items():
                    if any(f"-{variant}-" in k for k in keys):
                        pid = client.run(os.getpid, workers=[worker])[worker]
                        os.kill(pid, signal.SIGKILL)
                        killed = (variant, worker)
                        break
            if killed:
                break
        time.sleep(0.02)
    assert killed is not None, "no variant was caught running"
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 3, err
    summary = {r["variant"]: r for r in _rows(out / "summary.csv")}
    variant, worker = killed
    assert summary[variant]["status"] == ("failed" if variant == "v002" else "ok")
    assert summary[variant]["worker"] not in ("", worker)  # rerun on another worker
    assert [summary[v]["status"] for v in IDS] == ["ok", "ok", "failed", "ok", "ok", "ok"]
    if variant != "v002":
        status, ref, _ = _reference(tmp_path, out, variant, capsys)
        assert status == 0
        _assert_same_history(out / variant, ref)


def test_resume_after_interrupt_runs_only_the_missing_variants(tmp_path, capsys):
    # the variants after the first three slide 33 times longer: the interrupt lands
    # mid-sweep on an idle machine too (at 60 steps all six could finish before it)
    longer = SWEEP + "load.1.steps = [18, 18, 18, 600, 600, 600]\n"
    sweep = _files(tmp_path, longer)
    out = tmp_path / "out"
    # Ctrl-C on a terminal: SIGINT to the whole process group (workers included)
    proc = _sweep_on_a_terminal(sweep, out)
    deadline = time.monotonic() + 300
    # two variants in summary.csv (the client writes a row when a result comes back, a
    # moment after the worker's sweep.json): a busy machine must not decide the count
    while _finished_rows(out) < 2 and time.monotonic() < deadline:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    done = {r["variant"] for r in _rows(out / "summary.csv") if r["status"] in ("ok", "failed")}
    assert 2 <= len(done) < 6, "the interrupt must land mid-sweep"
    assert err.splitlines()[-1] == (
        f"fefric: interrupted; {len(done)} of 6 variants finished in {out} (summary.csv); "
        f"continue with: fefric sweep {sweep} --out {out} --resume"
    )
    kept = {v: (out / v / "history.csv").stat().st_mtime_ns for v in done if v != "v002"}
    ok_before = {v for v in done if v != "v002"}
    proc = _sweep([str(sweep), "--out", str(out), "--workers", "2", "--resume"])
    _, err = proc.communicate(timeout=300)
    assert proc.returncode == 3, err
    rerun = 6 - len(ok_before)  # the failed variant is not finished: it runs again
    assert (
        f"{len(ok_before)} of 6 variants already finished in {out}; running the other {rerun}"
        in err
    )
    for v, mtime in kept.items():  # finished variants untouched
        assert (out / v / "history.csv").stat().st_mtime_ns == mtime
    summary = {r["variant"]: r for r in _rows(out / "summary.csv")}
    assert [summary[v]["status"] for v in IDS] == ["ok", "ok", "failed", "ok", "ok", "ok"]
    vid = max(set(IDS) - ok_before - {"v002"})  # one that ran after the interrupt
    status, ref, _ = _reference(tmp_path, out, vid, capsys)
    assert status == 0
    _assert_same_history(out / vid, ref)


def test_api_direction_sweep_gives_coulomb_force_along_the_slip(tmp_path, cluster):
    """An isotropic block slid in directions β: the plane's friction force opposes the
    slip, F_t = −μ F_n (cos β, sin β) (a Coulomb law in steady sliding)."""
    import fefric

    _, client = cluster
    base = {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": [3, 3, 2]},
        "friction": {"limit": "coulomb", "mu": 0.3},
        "load": [
            {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
            {"steps": 12, "displacement": [0.04, 0.0, -0.01]},
        ],
    }
    grid = {"load.1.direction": {"start": 0.0, "stop": 2 * math.pi, "num": 4, "endpoint": False}}
    rows = fefric.sweep(base, grid, client=client, out=tmp_path / "s", write_vtu=False)
    assert [r["status"] for r in rows] == ["ok"] * 4
    for row, beta in zip(rows, np.arange(4) * math.pi / 2, strict=True):
        assert row["load.1.direction"] == pytest.approx(beta)
        assert row["Ft1_Fn"] == pytest.approx(-0.3 * math.cos(beta), abs=1e-3)
        assert row["Ft2_Fn"] == pytest.approx(-0.3 * math.sin(beta), abs=1e-3)
        assert row["Ft_Fn"] == pytest.approx(0.3, abs=1e-3)
        assert Path(row["folder"], "history.csv").exists()
        assert not list(Path(row["folder"]).glob("*.vtu"))
    # again into the same folder: resume skips all four, a new sweep refuses it
    again = fefric.sweep(base, grid, client=client, out=tmp_path / "s", resume=True)
    assert [r["wall_s"] for r in again] == [r["wall_s"] for r in rows]
    with pytest.raises(fefric.errors.InputError, match="holds an earlier sweep"):
        fefric.sweep(base, grid, client=client, out=tmp_path / "s")


def test_the_workers_config_file_gives_the_local_clusters_settings():
    """examples/dask/workers.yaml (for `dask worker` on other machines, README) makes
    Dask's workers as the local cluster's: the same settings, no trim threshold."""
    from fefric.sweeps.cluster import SINGLE_THREADED, WORKER_SETTINGS

    probe = textwrap.dedent(
        """
        import json, dask, distributed
        from distributed.nanny import _get_env_variables
        print(json.dumps([dask.config.get(k) for k in json.loads(input())]
                         + [_get_env_variables("distributed.nanny.pre-spawn-environ")]))
        """
    )
    env = {**os.environ, "DASK_CONFIG": str(ROOT / "examples" / "dask")}
    keys = list(WORKER_SETTINGS)
    done = subprocess.run([sys.executable, "-c", probe], input=json.dumps(keys), env=env,
                          capture_output=True, text=True, check=True)  # fmt: skip
    *values, spawn_environ = json.loads(done.stdout)
    assert dict(zip(keys, values, strict=True)) == WORKER_SETTINGS
    assert "MALLOC_TRIM_THRESHOLD_" not in spawn_environ
    assert {k: spawn_environ.get(k) for k in SINGLE_THREADED} == SINGLE_THREADED


def test_local_cluster_workers_are_single_threaded_and_ignore_ctrl_c():
    """BLAS pinned to one thread; without Dask's malloc trim threshold and profiler,
    and with a slower tick (which slow a variant down: BENCHMARKS.md), the caller's
    other worker variables kept; SIGINT ignored; errors logged, except the failed
    heartbeat of the scheduler closing."""
    import dask

    from fefric.sweeps import local_client

    def probe():
        import logging

        import dask

        from fefric.sweeps.worker_plugin import HEARTBEAT_FAILED

        log = logging.getLogger("distributed.worker")

        def logged(message):
            record = log.makeRecord(log.name, logging.ERROR, __file__, 0, message, (), None)
            return log.isEnabledFor(logging.ERROR) and bool(log.filter(record))

        names = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "MALLOC_TRIM_THRESHOLD_", "FEFRIC_T")
        return (
            {k: os.environ.get(k) for k in names},
            signal.getsignal(signal.SIGINT) == signal.SIG_IGN,
            (
                dask.config.get("distributed.worker.profile.enabled"),
                dask.config.get("distributed.admin.tick.interval"),
            ),
            (logged(HEARTBEAT_FAILED), logged("Compute Failed"), log.isEnabledFor(logging.WARNING)),
        )

    keys = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "MALLOC_TRIM_THRESHOLD_", "PYTHONHASHSEED",
            "FEFRIC_T")  # fmt: skip
    before = {k: os.environ.get(k) for k in keys}
    with dask.config.set({"distributed.nanny.pre-spawn-environ.FEFRIC_T": "kept"}):
        with local_client(2) as client:
            info = client.run(probe)
            threads = client.nthreads()
    assert {k: os.environ.get(k) for k in keys} == before  # this process's is put back
    assert len(info) == 2 and set(threads.values()) == {1}
    for env, ignores_interrupt, (profiling, tick), logs in info.values():
        assert env == {"OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                       "MALLOC_TRIM_THRESHOLD_": None, "FEFRIC_T": "kept"}  # fmt: skip
        assert ignores_interrupt and not profiling and tick == "500ms"
        assert logs == (False, True, False)  # heartbeat failure, other errors, warnings


def test_sigterm_while_the_local_cluster_starts_closes_it_whole(monkeypatch):
    """A SIGTERM that arrives while the local cluster starts (here: once its workers are
    up, before the client connects) lets the start finish and raises KeyboardInterrupt
    then, and the cluster is closed. Raised where it arrived, within LocalCluster's
    start, it left workers half started, which Dask's exit handler failed to close."""
    import fefric.sweeps.cluster as cluster_module
    from fefric.interrupts import sigterm_as_interrupt
    from fefric.sweeps import local_client

    reached, started = [], []
    real = cluster_module.local_cluster

    @contextlib.contextmanager
    def signalled(*args):
        with real(*args) as cluster:
            started.append(cluster)
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.05)  # Python runs the handler here
            reached.append("the rest of the start")
            yield cluster

    monkeypatch.setattr(cluster_module, "local_cluster", signalled)
    with pytest.raises(KeyboardInterrupt), sigterm_as_interrupt():  # as run_sweep
        with local_client(1):
            reached.append("the body")
    assert reached == ["the rest of the start"]
    assert len(started) == 1 and started[0].status.name == "closed"


def test_results_come_back_with_the_task_when_the_worker_cannot_see_the_folder(tmp_path):
    """A worker on another machine: the mesh file travels with the task, the run folder's
    files come back in its result; the published folder equals a direct run."""
    mesh = ROOT / "meshes" / "half_cylinder_2d.msh"
    doc = {
        "mesh": {"file": str(mesh), "contact": "contact", "loaded": "loaded"},
        "friction": {"limit": "coulomb", "mu": 0.2},
        "load": [
            {"steps": 2, "displacement": [0.0, -0.02]},
            {"steps": 2, "displacement": [0.02, -0.02]},
        ],
    }
    out = tmp_path / "sweep"
    out.mkdir()
    (out / ".sweep-token").write_text("the client's token")
    job = VariantJob("v000", doc, str(out), token="another sweep's token")
    result = run_variant(job, (mesh.name, mesh.read_bytes()))
    assert result.status == "ok", result.message
    assert result.scratch is None and "history.csv" in result.files
    assert "checkpoint.json" in result.files and "results.pvd" in result.files
    publish(out, result)
    run_scene(scene_from_dict(doc), tmp_path / "direct")
    _assert_same_history(out / "v000", tmp_path / "direct")
    # the same worker seeing the folder (token matches): a scratch folder under it
    job = VariantJob("v001", doc, str(out), token="the client's token")
    result = run_variant(job, (mesh.name, mesh.read_bytes()))
    assert result.files is None and Path(result.scratch).parent == out / ".scratch"
    publish(out, result)
    _assert_same_history(out / "v001", tmp_path / "direct")
    assert not Path(result.scratch).exists()


def _can_unshare_mounts():
    try:
        return subprocess.run(["unshare", "-m", "true"], capture_output=True).returncode == 0
    except OSError:
        return False


@pytest.mark.slow
@pytest.mark.skipif(not _can_unshare_mounts(), reason="needs `unshare -m` (root)")
def test_worker_that_cannot_see_the_folder_sends_the_results_back(tmp_path, capsys):
    """A scheduler and workers started by hand, the workers in a mount namespace where
    the sweep's folder is an empty tmpfs: as on another machine without a shared
    filesystem. The runs come back through Dask and equal ``fefric run``'s."""
    dask = str(Path(sys.executable).parent / "dask")
    hidden = tmp_path / "hidden"
    hidden.mkdir()
    scheduler_file = tmp_path / "scheduler.json"
    started = []
    try:
        cmd = [dask, "scheduler", "--scheduler-file", str(scheduler_file), "--port", "0"]
        cmd += ["--dashboard-address", "127.0.0.1:0"]
        started.append(subprocess.Popen(cmd, stderr=subprocess.DEVNULL, start_new_session=True))
        worker = f"{dask} worker --scheduler-file {scheduler_file} --nworkers 2 --nthreads 1"
        cmd = ["unshare", "-m", "sh", "-c", f"mount -t tmpfs none {hidden} && exec {worker}"]
        started.append(subprocess.Popen(cmd, stderr=subprocess.DEVNULL, start_new_session=True))
        deadline = time.monotonic() + 60
        while not scheduler_file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        sweep = _files(tmp_path)
        out = hidden / "out"
        proc = _sweep([str(sweep), "--out", str(out), "--scheduler", str(scheduler_file)])
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 3, err
        with distributed.Client(scheduler_file=str(scheduler_file)) as client:
            listings = client.run(os.listdir, str(hidden))
        assert len(listings) == 2 and all(v == [] for v in listings.values())  # never seen
    finally:
        for p in started:
            os.killpg(p.pid, signal.SIGTERM)
            p.wait(timeout=60)
    summary = {r["variant"]: r for r in _rows(out / "summary.csv")}
    assert [summary[v]["status"] for v in IDS] == ["ok", "ok", "failed", "ok", "ok", "ok"]
    for vid in ("v000", "v005"):
        status, ref, _ = _reference(tmp_path, out, vid, capsys)
        assert status == 0
        _assert_same_history(out / vid, ref)
        assert len(list((out / vid).glob("step_*.vtu"))) == 20


def test_scheduler_that_does_not_answer_exit_2_nothing_written(tmp_path):
    sweep = _files(tmp_path)
    out = tmp_path / "out"
    proc = _sweep([str(sweep), "--out", str(out), "--scheduler", "tcp://127.0.0.1:1"])
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 2
    (line,) = err.splitlines()
    assert line.startswith(
        "fefric: error: --scheduler = 'tcp://127.0.0.1:1': no Dask scheduler answers there ("
    )
    assert line.endswith("); start one with `dask scheduler`")
    assert not out.exists()


def test_ctrl_c_while_the_local_cluster_starts_stops_it_once_up(monkeypatch):
    """A SIGINT that arrives within LocalCluster's constructor (its workers starting) is
    recorded, not ignored: KeyboardInterrupt once the cluster is up, and the cluster is
    closed whole. (The workers ignore SIGINT because the server they are forked from
    does, not because this process ignored it while they started: then a Ctrl-C in that
    second was lost and the sweep ran to its end.)"""
    from fefric.sweeps import local_client

    started = []

    class Signalled(distributed.LocalCluster):
        def __init__(self, *args, **kwargs):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)  # Python runs the handler here
            super().__init__(*args, **kwargs)
            started.append(self)

    monkeypatch.setattr(distributed, "LocalCluster", Signalled)
    with pytest.raises(KeyboardInterrupt):
        with local_client(1):
            pytest.fail("the body ran after a Ctrl-C")
    assert len(started) == 1 and started[0].status.name == "closed"


def _children(pid):
    """The pids of the processes whose parent is ``pid``."""
    try:
        return [int(c) for c in Path(f"/proc/{pid}/task/{pid}/children").read_text().split()]
    except OSError:
        return []


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
def test_ctrl_c_on_a_terminal_while_the_workers_start_stops_the_sweep(tmp_path):
    """Ctrl-C on a terminal (SIGINT to the whole process group) once the first worker
    process exists (a grandchild: forked by the workers' fork server), while the cluster
    waits for its workers: the sweep stops with the one line of an interrupt, exit 130,
    nothing written; the workers and the server, which ignore SIGINT, are closed."""
    sweep = _files(tmp_path)
    out = tmp_path / "out"
    proc = _sweep_on_a_terminal(sweep, out)
    deadline = time.monotonic() + 120
    workers = []
    while not workers and proc.poll() is None and time.monotonic() < deadline:
        workers = [w for child in _children(proc.pid) for w in _children(child)]
        time.sleep(0.005)
    assert proc.poll() is None, "the sweep ended before its workers started"
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err == "fefric: interrupted before the sweep started; nothing written\n"
    assert not (out / "summary.csv").exists()
    deadline = time.monotonic() + 30
    while time.monotonic() < deadline:  # no process of its group left behind
        try:
            os.killpg(proc.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    else:
        pytest.fail("processes of the sweep's group outlived it")
