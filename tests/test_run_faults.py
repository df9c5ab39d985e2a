"""Runs and their folders under faults: a second run into a busy folder, kill -9, a full
disk, damaged files on resume, signals at start-up; the folder where results go by
default and whose results a run may replace; the iterates of a resumed run.

Each fault leaves a consistent folder (history rows 1..n once each, every PVD entry a
readable VTU of a step in the history, a readable checkpoint of a step in it), and a
resume from it equals the uninterrupted run to 1e-12.
"""

import csv
import errno
import json
import os
import shutil
import signal
import subprocess
import sys
import time
import tomllib
import weakref
from pathlib import Path

import meshio
import numpy as np
import pytest
from test_run_resume import SCENE, _numbers, _rows

import fefric.io.output
from fefric.cli import main
from fefric.errors import InputError
from fefric.interrupts import check, recorded
from fefric.io.output import read_checkpoint, read_pvd
from fefric.io.scene import scene_from_dict
from fefric.io.toml_writer import dumps
from fefric.run import FRICTION_COLUMNS, HISTORY_COLUMNS, WEAR_COLUMNS, run_scene

ROOT = Path(__file__).resolve().parents[1]
SMALL = {
    "mesh": {"box": [1.0, 0.5], "cells": [8, 4]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "load": [
        {"steps": 3, "displacement": [0.0, -0.001]},
        {"steps": 9, "displacement": [0.02, -0.001]},
    ],
    "output": {"every": 2},
}


def _fefric(*args, **kw):
    cmd = [sys.executable, "-m", "fefric", *args]
    return subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, **kw)


def _write_scene(folder, d, name="scene.toml"):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(dumps(d), encoding="utf-8")
    return path


def consistent(folder, columns=None):
    """Check the invariants of a results folder; returns (last history step, checkpoint
    step or None)."""
    text = (folder / "history.csv").read_text(encoding="utf-8")
    rows = list(csv.reader(text.splitlines(keepends=True)))
    if columns is not None:
        assert rows[0] == list(columns)
    complete = text.endswith("\n")
    steps = [int(r[0]) for r in rows[1:]][: None if complete else -1]
    assert steps == list(range(1, len(steps) + 1))  # each step once, in order
    n = len(steps)
    for time_value, name in read_pvd(folder):
        step = int(name[5:10])
        assert step <= n, f"{name} listed, but history.csv ends at step {n}"
        assert np.isfinite(time_value)
        assert len(meshio.read(folder / name).points) > 0
    checkpoint = None
    if (folder / "checkpoint.json").exists():
        arrays, meta = read_checkpoint(folder)
        checkpoint = meta["step"]
        assert checkpoint <= n and arrays["displacement"].size > 0
    return n, checkpoint


#: How far a resumed run of a 2D Coulomb scene in steady sliding may drift from the
#: uninterrupted one: the condensed path combines a step's load from the loads it solved
#: before, which a resumed path has not (fefric/solve/condensed.py, _load_response);
#: the rounding of the two routes adds up over the steps, most in the slip field, a
#: difference of displacements (BENCHMARKS.md, "Input caps and resume").
DRIFT = 1e-10


def _same(full, resumed, names=(), tolerance=1e-12):
    """The history (each column to ``tolerance`` of its largest value; the final
    residuals, at rounding level, to 1e-12) and the fields of the files ``names`` equal
    ``full``'s."""
    rows = _rows(full)
    keys = [k for k in rows[0] if k != "wall_s"]
    a, b = _numbers(rows), _numbers(_rows(resumed))
    assert a.shape == b.shape
    for j, key in enumerate(keys):
        atol = 1e-12 if key == "residual" else tolerance * np.abs(a[:, j]).max()
        np.testing.assert_allclose(b[:, j], a[:, j], rtol=0, atol=atol, err_msg=key)
    for name in names:
        ma, mb = meshio.read(full / name), meshio.read(resumed / name)
        for key, value in ma.point_data.items():
            atol = tolerance * np.abs(value).max()
            np.testing.assert_allclose(mb.point_data[key], value, rtol=0, atol=atol)


# --- one run per folder ----------------------------------------------------------------
def test_second_run_into_a_busy_folder_stops_at_once(tmp_path):
    """Two real processes: the second exits 2 naming the folder, in seconds, while the
    first goes on; the first's folder is whole (each row once, every entry readable)."""
    d = tomllib.loads(SCENE)
    d["load"][1]["steps"] = 160  # long enough to outlast two more start-ups on a busy machine
    scene = _write_scene(tmp_path, d)
    out = tmp_path / "out"
    first = _fefric("run", str(scene), "--out", str(out), "--quiet")
    deadline = time.monotonic() + 300
    while not ((out / "history.csv").exists() and len(_rows(out)) >= 2):
        assert time.monotonic() < deadline and first.poll() is None
        time.sleep(0.02)
    second = _fefric("run", str(scene), "--out", str(out), "--quiet")
    _, err = second.communicate(timeout=120)
    assert second.returncode == 2
    assert err == (
        f"fefric: error: --out = '{out}': is in use by another fefric run (it holds the "
        "folder's lock); wait for that run to end, or choose another folder\n"
    )
    assert first.poll() is None  # it did not wait for the first to end
    resume = _fefric("run", "--resume", str(out), "--quiet")  # a resume is refused too
    assert resume.wait(timeout=120) == 2 and first.poll() is None
    assert first.wait(timeout=300) == 0, first.stderr.read()
    n, checkpoint = consistent(out, HISTORY_COLUMNS + WEAR_COLUMNS + FRICTION_COLUMNS)
    assert n == checkpoint == 163 and len(read_pvd(out)) == 163


# --- kill -9, stale temporaries, resume from the folder alone --------------------------
def _full_run(tmp_path, text):
    scene = tmp_path / "scene.toml"
    scene.write_text(text, encoding="utf-8")
    full = tmp_path / "full"
    assert _fefric("run", str(scene), "--out", str(full), "--quiet").wait(timeout=300) == 0
    return scene, full


def _killed(scene, out, rows):
    """Run ``scene`` into ``out`` and kill -9 it once ``rows`` steps have converged."""
    proc = _fefric("run", str(scene), "--out", str(out), "--quiet")
    deadline = time.monotonic() + 300
    while not ((out / "history.csv").exists() and len(_rows(out)) >= rows):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.005)
    proc.kill()
    proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL


@pytest.mark.parametrize("rows", [9, pytest.param(22, marks=pytest.mark.slow)])
def test_kill_9_leaves_a_folder_that_resumes_from_itself(tmp_path, rows):
    """kill -9 at some step with output.every = 4: the folder is consistent (no VTU
    without its row); a resume with the folder alone (its scene.toml) removes the
    temporary files left behind and equals the uninterrupted run."""
    text = SCENE + "[output]\nevery = 4\n"
    scene, full = _full_run(tmp_path, text)
    cut = tmp_path / "cut"
    _killed(scene, cut, rows)
    n, checkpoint = consistent(cut)
    assert rows <= n < 43 and checkpoint is not None and checkpoint <= n
    # what a kill in the middle of atomic writes leaves (it may have left some already)
    for leftover in (cut / ".tmp-step_00044.vtu.1a2b3c4d", cut / "counterface" / ".tmp-x.1"):
        leftover.parent.mkdir(exist_ok=True)
        leftover.write_bytes(b"partial")
    resumed = _fefric("run", "--resume", str(cut), "--quiet")
    _, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err
    assert not list(cut.glob(".tmp-*")) and not list((cut / "counterface").glob(".tmp-*"))
    assert consistent(cut) == (43, 43)
    _same(full, cut, ["step_00040.vtu", "step_00043.vtu"])


# --- a full disk -----------------------------------------------------------------------
def _no_space_after(monkeypatch, calls):
    """os.fsync in fefric.io.output fails with ENOSPC from its ``calls``-th call on (the
    file being written is then incomplete, as on a full disk)."""
    real = os.fsync
    count = {"n": 0}

    def fsync(fd):
        count["n"] += 1
        if count["n"] >= calls:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(fd)

    monkeypatch.setattr(fefric.io.output.os, "fsync", fsync)


# the fsync calls of SMALL's run: scene.toml and the history header (file and folder
# each), then per output step the history row; the VTU (its file: the PVD's fsync of the
# folder is for both), the PVD, the contact face's VTU and PVD, the npz and the JSON
# (file and folder each)
FSYNCS = {
    16: "history.csv",
    17: "step_00004.vtu",
    18: "results.pvd",
    20: "contact_face/step_00004.vtu",
    21: "contact_face/results.pvd",
    23: "npz",
    25: "json",
}


@pytest.mark.parametrize("calls", list(FSYNCS), ids=list(FSYNCS.values()))
def test_full_disk_one_line_consistent_folder_resume_equal(tmp_path, capsys, monkeypatch, calls):
    """The disk fills up at some write of step 4 (its history row, VTU, PVD or
    checkpoint): one line naming the file, exit 2; the folder is consistent, and once
    there is space a resume equals the uninterrupted run."""
    scene = _write_scene(tmp_path, SMALL)
    full, cut = tmp_path / "full", tmp_path / "cut"
    assert main(["run", str(scene), "--out", str(full), "--quiet"]) == 0
    with monkeypatch.context() as patch:
        _no_space_after(patch, calls)
        assert main(["run", str(scene), "--out", str(cut), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    name = FSYNCS[calls].replace("npz", "checkpoint_00004.npz").replace("json", "checkpoint.json")
    assert err.startswith(
        f"fefric: error: {cut}/{name}: No space left on device; the folder is consistent; "
        f"results up to step 4 kept in {cut}"
    ), err
    n, checkpoint = consistent(cut)
    assert n == 4 and checkpoint == 2
    assert main(["run", "--resume", str(cut), "--quiet"]) == 0
    _same(full, cut, ["step_00012.vtu"], DRIFT)


def _file_size_limit(limit):
    def set_limit():
        import resource

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # a write past it fails (EFBIG)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    return set_limit


LONG_2D = {
    "mesh": {"box": [1.0, 0.5], "cells": [8, 4]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "load": [
        {"steps": 3, "displacement": [0.0, -0.001]},
        {"steps": 150, "displacement": [0.05, -0.001]},
    ],
    "output": {"every": 5},
}


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_FSIZE as on Linux")
def test_file_size_limit_in_a_real_process(tmp_path):
    """A real write failure of the system (the file size limit, as a quota would stop a
    file): history.csv, the one file that grows, passes the limit mid-run, as a rule in
    the middle of a row."""
    scene = _write_scene(tmp_path, LONG_2D)
    full, cut = tmp_path / "full", tmp_path / "cut"
    assert _fefric("run", str(scene), "--out", str(full), "--quiet").wait(timeout=300) == 0
    limit = int(0.4 * (full / "history.csv").stat().st_size)
    others = [p.stat().st_size for p in full.iterdir() if p.name != "history.csv"]
    assert max(others) < limit  # so it is the history that reaches the limit
    proc = subprocess.run(
        [sys.executable, "-m", "fefric", "run", str(scene), "--out", str(cut), "--quiet"],
        capture_output=True,
        text=True,
        timeout=300,
        preexec_fn=_file_size_limit(limit),
    )
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith(f"fefric: error: {cut}/history.csv: File too large; the ")
    assert proc.stderr.count("\n") == 1 and "folder is consistent; results up to" in proc.stderr
    n, checkpoint = consistent(cut)
    assert 5 <= checkpoint <= n < 153
    # the system stopped the write at the limit: mostly within a row, on a row's end when
    # the digits of the timing column put one there (1 run in about 165, its rows' length)
    assert (cut / "history.csv").stat().st_size == limit
    resumed = _fefric("run", "--resume", str(cut), "--quiet")
    assert resumed.wait(timeout=300) == 0, resumed.stderr.read()
    _same(full, cut, ["step_00150.vtu", "step_00153.vtu"], DRIFT)


# --- damaged files on --resume ---------------------------------------------------------
def _garbage(path):
    path.write_bytes(b"\x00garbage{")


def _truncate(path):
    path.write_bytes(path.read_bytes()[:100])


def _step_999(path):
    content = json.loads(path.read_text())
    content["meta"]["step"] = 999
    path.write_text(json.dumps(content))


def _header(path):
    lines = path.read_text().splitlines(keepends=True)
    path.write_text("step,tim\n" + "".join(lines[1:]))


def _rows_lost(path):
    path.write_text("".join(path.read_text().splitlines(keepends=True)[:3]))


DAMAGES = [
    ("checkpoint.json", _garbage, "its checkpoint.json is damaged (JSONDecodeError"),
    ("checkpoint.json", _step_999, "its checkpoint.json is damaged (step 999 is not a step of "
     "this scene, 1..12)"),
    ("checkpoint_00012.npz", _truncate, "its checkpoint_00012.npz is damaged (BadZipFile"),
    ("checkpoint_00012.npz", Path.unlink, "its checkpoint_00012.npz is damaged "
     "(FileNotFoundError: No such file or directory)"),
    ("results.pvd", _garbage, "its results.pvd is damaged (syntax error: line 1, column 0)"),
    ("history.csv", _header, "header ['step', 'tim'] differs from the columns"),
    ("history.csv", _rows_lost, "its history.csv is damaged (its rows end at step 2, before "
     "the checkpoint's 12)"),
]  # fmt: skip


@pytest.mark.parametrize(("name", "damage", "expected"), DAMAGES,
                         ids=[f"{d[0]}-{d[1].__name__}" for d in DAMAGES])  # fmt: skip
def test_damaged_folder_is_named_in_one_line(tmp_path, capsys, name, damage, expected):
    scene = _write_scene(tmp_path, SMALL)
    out = tmp_path / "out"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    damage(out / name)
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    for args in (["run", "--resume", str(out)], ["run", str(scene), "--resume", str(out)]):
        assert main([*args, "--quiet"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
        assert err.startswith(f"fefric: error: --resume = '{out}': its {name} is damaged (")
        assert expected in err, err
        assert err.endswith("it cannot be resumed (run the scene again with --overwrite)\n")
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before


def test_damaged_saved_scene_is_named(tmp_path, capsys):
    scene = _write_scene(tmp_path, SMALL)
    out = tmp_path / "out"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    (out / "scene.toml").write_text("[mesh\n")
    assert main(["run", "--resume", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"fefric: error: {out}/scene.toml: TOML syntax error: Expected ']' at the end of a "
        "table declaration (at line 1, column 6): '[mesh'\n"
    )


# --- where results go, and whose they may replace --------------------------------------
def test_default_folder_said_at_start_and_end(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scene = _write_scene(tmp_path / "scenes", SMALL, "press.toml")
    assert main(["run", str(scene)]) == 0
    lines = capsys.readouterr().err.splitlines()
    assert lines[0] == "fefric: writing 12 steps to results/press"
    assert lines[-1].startswith("fefric: done, steps 1-12 in ")
    assert lines[-1].endswith(
        " s; results in results/press (results.pvd for ParaView, history.csv)"
    )
    assert consistent(tmp_path / "results" / "press") == (12, 12)
    # the same scene again: replaced; another scene of the same name: kept
    assert main(["run", str(scene), "--quiet"]) == 0
    other = dict(SMALL, friction={"limit": "coulomb", "mu": 0.5})
    other_file = _write_scene(tmp_path / "other", other, "press.toml")
    history = (tmp_path / "results" / "press" / "history.csv").read_bytes()
    assert main(["run", str(other_file), "--quiet"]) == 2
    assert capsys.readouterr().err == (
        "fefric: error: --out = 'results/press': holds the results of another scene (its "
        "scene.toml differs); --overwrite replaces them, --resume continues that run, or "
        "choose another --out\n"
    )
    assert (tmp_path / "results" / "press" / "history.csv").read_bytes() == history
    assert main(["run", str(other_file), "--quiet", "--overwrite"]) == 0
    saved = tomllib.loads((tmp_path / "results" / "press" / "scene.toml").read_text())
    assert saved["friction"]["mu"] == 0.5


def test_the_scene_file_being_run_is_never_replaced(tmp_path, capsys):
    folder = tmp_path / "case"
    scene = _write_scene(folder, SMALL)
    text = "# my notes\n" + scene.read_text()
    scene.write_text(text)
    for extra in ([], ["--overwrite"]):
        assert main(["run", str(scene), "--out", str(folder), "--quiet", *extra]) == 2
        err = capsys.readouterr().err
        assert err == (
            f"fefric: error: --out = '{folder}': holds the scene file being run (scene.toml), "
            "which the run would replace with its validated copy; choose another folder, or "
            "give the scene file another name\n"
        )
    assert scene.read_text() == text and sorted(os.listdir(folder)) == ["scene.toml"]


def test_other_files_in_the_folder_do_not_block_and_are_kept(tmp_path):
    folder = tmp_path / "case"
    scene = _write_scene(folder, SMALL, "case.toml")
    (folder / "notes.txt").write_text("mine")
    assert main(["run", str(scene), "--out", str(folder), "--quiet"]) == 0
    assert (folder / "notes.txt").read_text() == "mine" and consistent(folder) == (12, 12)
    assert scene.exists()


def test_run_scene_refuses_another_scene_unless_overwrite(tmp_path):
    out = tmp_path / "out"
    run_scene(scene_from_dict(SMALL), out, write=False)
    other = scene_from_dict(dict(SMALL, material={"E": 2.0}))
    with pytest.raises(InputError) as info:
        run_scene(other, out, write=False)
    assert info.value.key == "--out" and "another scene" in info.value.allowed
    assert run_scene(other, out, write=False, overwrite=True).steps == 12


def test_a_refused_run_leaves_no_folder(tmp_path):
    """A new folder made for a run that stopped before writing anything is removed."""
    busy = tmp_path / "out"
    d = dict(SMALL, load=[{"steps": 1, "displacement": [0.0, -0.001]}])
    scene = scene_from_dict(d)

    def fail(*args, **kwargs):
        raise MemoryError

    import fefric.run

    original = fefric.run.build_model
    fefric.run.build_model = fail
    try:
        with pytest.raises(MemoryError):
            run_scene(scene, busy)
    finally:
        fefric.run.build_model = original
    assert not busy.exists()


# --- signals ---------------------------------------------------------------------------
def _send(signum):
    os.kill(os.getpid(), signum)
    time.sleep(0.05)  # Python runs its handler here, at the next bytecode


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_a_recorded_signal_takes_effect_at_the_check(signum):
    """A signal within a run's block (a step's files) interrupts it at the next check,
    not where it arrives; the previous handlers are back after the block."""
    reached = []
    with pytest.raises(KeyboardInterrupt):
        with recorded():
            _send(signum)
            reached.append("the step's files")
            check()
            reached.append("the next step")
    assert reached == ["the step's files"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    check()  # acted on once: nothing left


def test_an_ignored_ctrl_c_stays_ignored():
    """A shell's background job starts with SIGINT ignored: a run there is not stopped by
    a Ctrl-C at the terminal (and SIGTERM still stops it)."""
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        with recorded():
            _send(signal.SIGINT)
            check()
            assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
        with pytest.raises(KeyboardInterrupt), recorded():
            _send(signal.SIGTERM)
    finally:
        signal.signal(signal.SIGINT, previous)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("arrive", ["set_name", "weakref"])
def test_a_signal_where_cpython_drops_exceptions_is_not_lost(signum, arrive):
    """Inside an import, a signal can arrive in a weakref callback (a module lock's:
    CPython prints an exception there and drops it) or in a class's ``__set_name__``
    (3.11 turns it into a RuntimeError). Recorded, it raises KeyboardInterrupt at the
    block's end, after the import completed."""

    class Sends:
        def __set_name__(self, owner, name):
            _send(signum)

    class Referent:
        pass

    reached = []
    with pytest.raises(KeyboardInterrupt):
        with recorded():
            if arrive == "set_name":
                type("Owner", (), {"field": Sends()})
            else:
                referent = Referent()
                ref = weakref.ref(referent, lambda r: _send(signum))  # noqa: F841
                del referent
            reached.append(arrive)
    assert reached == [arrive]


def test_a_block_that_fails_forgets_its_signal():
    """A signal recorded in a block that then fails (a step that cannot converge) is not
    raised by a later check: a run after it is not stopped by that old signal."""
    with pytest.raises(ValueError), recorded():
        _send(signal.SIGTERM)
        raise ValueError("the step failed")
    try:
        with recorded():
            check()
    except KeyboardInterrupt:  # pytest would end the session on it
        pytest.fail("a later check raised for the failed block's signal")


def _has_loaded(pid, library):
    try:
        return library in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/maps").exists(), reason="needs /proc")
@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("later", [0.0, 0.3])
def test_signal_while_starting(tmp_path, signum, later):
    """A signal while fefric starts (its imports, once numpy's library is loaded, and
    0.3 s later, while the scene is read and scipy imported): exit 130 and one line, no
    traceback, no folder or a consistent one."""
    d = dict(SMALL, load=[SMALL["load"][0], dict(SMALL["load"][1], steps=60)])
    scene = _write_scene(tmp_path, d)  # a run that lasts well past 0.3 s
    proc = _fefric("run", str(scene), "--out", str(tmp_path / "out"), "--quiet")
    deadline = time.monotonic() + 60
    while not _has_loaded(proc.pid, "_multiarray_umath"):
        assert time.monotonic() < deadline and proc.poll() is None
        time.sleep(0.001)
    time.sleep(later)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert err.count("\n") == 1 and err.startswith("fefric: interrupted; "), err
    if (tmp_path / "out").exists():
        consistent(tmp_path / "out")


# --- the iterates of a resumed run -----------------------------------------------------
class _StopAfter:
    """A progress display that interrupts the run after step ``k``."""

    def __init__(self, k):
        self.k = k

    def update(self, step, *args, **kwargs):
        if step == self.k:
            raise KeyboardInterrupt

    def message(self, text):
        pass


@pytest.mark.parametrize("stop", [12, 22])
def test_resumed_run_takes_the_same_iterations(tmp_path, stop):
    """The checkpoint restores the solver's warm state: the resumed steps take the same
    Newton iterations as the uninterrupted run's, with the same (relative) residuals to
    1e-6, or within 1e-14 at rounding level (the loads the resumed solver has not seen
    are back-substituted, not combined from earlier ones: BENCHMARKS.md, "Input caps
    and resume")."""
    scene = scene_from_dict(tomllib.loads(SCENE))
    full = run_scene(scene, tmp_path / "full", write=False)
    with pytest.raises(KeyboardInterrupt):
        run_scene(scene, tmp_path / "cut", write=False, progress=_StopAfter(stop))
    resumed = run_scene(scene, tmp_path / "cut", resume=True, write=False)
    first = resumed.first_step
    assert first == stop and len(resumed.newton_iterations) == 43 - stop
    assert resumed.newton_iterations == full.newton_iterations[first:]
    for a, b in zip(full.residual_histories[first:], resumed.residual_histories, strict=True):
        a, b = np.asarray(a), np.asarray(b)
        np.testing.assert_allclose(b, a, rtol=1e-6, atol=1e-14)
    _same(tmp_path / "full", tmp_path / "cut")


def test_scene_as_given_in_the_folder_resumes(tmp_path):
    """The saved scene.toml of a run in a folder whose mesh file is relative: resumed
    from the folder alone."""
    shutil.copy(ROOT / "meshes" / "half_cylinder_2d.msh", tmp_path / "m.msh")
    d = {
        "mesh": {"file": "m.msh", "contact": "contact", "loaded": "loaded"},
        "load": [{"steps": 2, "displacement": [0.0, -0.01]}],
    }
    scene = _write_scene(tmp_path, d, "hertz.toml")
    out = tmp_path / "out"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    assert main(["run", "--resume", str(out), "--quiet"]) == 0
