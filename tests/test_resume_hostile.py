"""A resume does not trust its folder (issue 24): a run stopped before its first
checkpoint starts again, a changed mesh file, a checkpoint of the wrong shape, history
rows out of order and VTU files missing or cut short are each found and named; the
interrupt message says how to continue."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
from test_fe_support import read_history

from fefric.cli import main
from fefric.io.folder import CHECKPOINT_FILE, CONTACT_FACE_FOLDER, step_file
from fefric.io.output import last_step, read_pvd
from fefric.io.toml_writer import dumps

ROOT = Path(__file__).resolve().parents[1]
SCENE = {
    "mesh": {"box": [1.0, 0.25], "cells": [6, 2]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "load": [
        {"steps": 2, "displacement": [0.0, -0.01]},
        {"steps": 6, "displacement": [0.05, -0.01]},
    ],
    "output": {"every": 2},
}
STEPS = 8


def _scene_file(folder, table=SCENE):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "scene.toml"
    path.write_text(dumps(table), encoding="utf-8")
    return path


def _run(capsys, *args):
    status = main(["run", *args, "--quiet"])
    return status, capsys.readouterr().err


@pytest.fixture(scope="module")
def full(tmp_path_factory):
    """The uninterrupted run."""
    out = tmp_path_factory.mktemp("full")
    scene = _scene_file(out / "input")
    assert main(["run", str(scene), "--out", str(out / "run"), "--quiet"]) == 0
    return out / "run"


def _same_history(a, b):
    ha, hb = read_history(a), read_history(b)
    assert ha.dtype.names == hb.dtype.names and len(ha) == len(hb) == STEPS
    for name in ha.dtype.names:
        if name != "wall_s":
            np.testing.assert_allclose(ha[name], hb[name], rtol=1e-12, atol=1e-14, err_msg=name)


def _cut_to(folder, rows):
    """The folder as a run interrupted after ``rows`` steps and before its first
    checkpoint leaves it: its scene, the header and first rows of history.csv, no VTU."""
    lines = (folder / "history.csv").read_text().splitlines(keepends=True)
    (folder / "history.csv").write_text("".join(lines[: 1 + rows]))
    for pattern in ("checkpoint*", "step_*.vtu", "results.pvd"):
        for path in folder.glob(pattern):
            path.unlink()
    shutil.rmtree(folder / CONTACT_FACE_FOLDER)


@pytest.mark.parametrize("rows", [0, 1], ids=["before the first step", "before a checkpoint"])
def test_a_run_stopped_before_its_first_checkpoint_resumes_from_its_start(
    full, tmp_path, capsys, rows
):
    """It refused: "has no checkpoint.json" (nothing kept, or "results up to step 1
    kept" and then the refusal)."""
    cut = tmp_path / "cut"
    shutil.copytree(full, cut)
    _cut_to(cut, rows)
    status, err = _run(capsys, "--resume", str(cut))
    assert status == 0, err
    _same_history(full, cut)
    assert [name for _, name in read_pvd(cut)] == [step_file(s) for s in range(2, 9, 2)]


def test_the_interrupt_says_how_to_continue(tmp_path, capsys, monkeypatch):
    import fefric.io.progress as progress

    def interrupt_at_3(self, step, *args, **kwargs):
        if step == 3:
            raise KeyboardInterrupt

    monkeypatch.setattr(progress.Progress, "update", interrupt_at_3)
    out = tmp_path / "run"
    status, err = _run(capsys, str(_scene_file(tmp_path / "input")), "--out", str(out))
    assert status == 130
    assert err.endswith(
        f"results up to step 3 kept in {out} (--resume continues from the checkpoint of "
        f"step 2); continue with: fefric run --resume {out}\n"
    )


def _copy(full, tmp_path):
    cut = tmp_path / "cut"
    shutil.copytree(full, cut)
    return cut


BAD_INDEX = {
    "a list": lambda index: [],
    "a string": lambda index: "checkpoint",
    "meta a list": lambda index: {**index, "meta": []},
    "arrays a number": lambda index: {**index, "arrays": 5},
    "arrays outside": lambda index: {**index, "arrays": "../scene.toml"},
    "step true": lambda index: {**index, "meta": {**index["meta"], "step": True}},
    "time NaN": lambda index: {**index, "meta": {**index["meta"], "time": float("nan")}},
}


@pytest.mark.parametrize("change", list(BAD_INDEX.values()), ids=list(BAD_INDEX))
def test_a_checkpoint_of_the_wrong_shape_is_named(full, tmp_path, capsys, change):
    """Tracebacks (a list, meta a list), an odd message (arrays = 5), or accepted
    ("step": true taken as step 1, rewriting the rows after it; a NaN time)."""
    cut = _copy(full, tmp_path)
    history = (cut / "history.csv").read_bytes()
    index = json.loads((cut / CHECKPOINT_FILE).read_text())
    index["meta"]["step"] = 6  # a resume with steps left to compute
    (cut / CHECKPOINT_FILE).write_text(json.dumps(change(index)))
    status, err = _run(capsys, "--resume", str(cut))
    assert status == 2
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"--resume = '{cut}': its checkpoint.json is damaged (" in err
    assert (cut / "history.csv").read_bytes() == history  # nothing touched


ROWS = {
    "a row twice": lambda rows: rows[:3] + rows[2:3] + rows[3:],
    "a row missing": lambda rows: rows[:2] + rows[3:],
    "two rows swapped": lambda rows: rows[:2] + [rows[3], rows[2]] + rows[4:],
}


@pytest.mark.parametrize("change", list(ROWS.values()), ids=list(ROWS))
def test_history_rows_out_of_order_before_the_checkpoint_are_named(full, tmp_path, capsys, change):
    """They were kept: a resume wrote after them."""
    cut = _copy(full, tmp_path)
    header, *rows = (cut / "history.csv").read_text().splitlines(keepends=True)
    (cut / "history.csv").write_text(header + "".join(change(rows)))
    index = json.loads((cut / CHECKPOINT_FILE).read_text())
    assert index["meta"]["step"] == STEPS
    status, err = _run(capsys, "--resume", str(cut))
    assert status == 2 and err.count("\n") == 1
    assert "its history.csv is damaged (its rows up to the checkpoint's step 8 are not" in err


@pytest.mark.parametrize("how", ["deleted", "cut short", "a folder"])
def test_a_vtu_lost_before_the_checkpoint_is_dropped_from_its_series(
    full, tmp_path, capsys, monkeypatch, how
):
    """A resume from the checkpoint of step 6 of a folder whose step 4 VTU is gone: the
    entry stayed listed in results.pvd. Now it is dropped, with a warning naming it."""
    cut = _interrupted_after(7, tmp_path / "cut", monkeypatch)
    capsys.readouterr()
    lost = cut / step_file(4)
    if how == "deleted":
        lost.unlink()
    elif how == "cut short":
        lost.write_bytes(lost.read_bytes()[:300])
    else:
        lost.unlink()
        lost.mkdir()
    status = main(["run", "--resume", str(cut)])  # not --quiet: its warnings
    err = capsys.readouterr().err
    assert status == 0, err
    assert f"1 VTU files listed in the series are gone or cut short ({step_file(4)})" in err
    assert [name for _, name in read_pvd(cut)] == [step_file(s) for s in (2, 6, 8)]
    assert len(read_pvd(cut / CONTACT_FACE_FOLDER)) == 4  # the face's series is whole
    _same_history(full, cut)


def _interrupted_after(step, folder, monkeypatch):
    """The folder of a run interrupted after ``step``: the checkpoint of the output step
    before it, the rows up to it."""
    import fefric.io.progress as progress

    def interrupt(self, done, *args, **kwargs):
        if done == step:
            raise KeyboardInterrupt

    with monkeypatch.context() as patch:
        patch.setattr(progress.Progress, "update", interrupt)
        scene = _scene_file(folder.parent / "input")
        assert main(["run", str(scene), "--out", str(folder), "--quiet"]) == 130
    return folder


def _moved_mesh(path):
    """The mesh file with the same nodes and elements, its nodes moved (y by 1e-3)."""
    import meshio

    mesh = meshio.read(path)
    mesh.points[:, 1] += 1e-3 * mesh.points[:, 1]
    meshio.write(path, mesh, file_format="gmsh22", binary=False)


def _file_scene(tmp_path):
    mesh = tmp_path / "input" / "cylinder.msh"
    mesh.parent.mkdir(parents=True)
    shutil.copy2(ROOT / "meshes" / "half_cylinder_2d.msh", mesh)
    table = {
        "mesh": {"file": "cylinder.msh", "contact": "contact", "loaded": "loaded"},
        "load": [{"steps": 4, "displacement": [0.0, -0.002]}],
        "output": {"every": 2},
    }
    return _scene_file(tmp_path / "input", table), mesh


def test_a_resume_on_a_changed_mesh_file_is_refused(tmp_path, capsys, monkeypatch):
    """The same number of nodes, the nodes moved: resumed on the new mesh without a word.
    The saved scene pins its mesh file by its SHA-256."""
    import fefric.io.progress as progress

    scene, mesh = _file_scene(tmp_path)
    out = tmp_path / "run"
    with monkeypatch.context() as patch:
        patch.setattr(progress.Progress, "update", lambda self, step, *a, **k: _raise_at(step, 3))
        assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 130
    capsys.readouterr()
    _moved_mesh(mesh)
    for args in (["--resume", str(out)], ["--resume", str(out), str(scene)]):
        status, err = _run(capsys, *args)
        assert status == 2 and err.count("\n") == 1, err
        assert f"the mesh file {mesh} has changed since" in err
        assert last_step(out) == 2  # nothing touched


def _raise_at(step, at):
    if step == at:
        raise KeyboardInterrupt


def test_a_sweeps_variant_on_a_changed_mesh_file_is_not_finished(tmp_path):
    """--resume skipped it (the scene file the same, its mesh not)."""
    from fefric.sweeps.folders import is_finished, start_variant, write_record
    from fefric.sweeps.spec import read_sweep, variants

    scene, mesh = _file_scene(tmp_path)
    sweep = tmp_path / "input" / "sweep.toml"
    sweep.write_text('scene = "scene.toml"\n[parameters]\nmaterial.nu = [0.2, 0.3]\n')
    first = variants(read_sweep(sweep))[0]
    start_variant(tmp_path / "study", first)
    write_record(tmp_path / "study" / first.id, {"row": {"status": "ok"}})
    assert is_finished(tmp_path / "study", first)
    _moved_mesh(mesh)
    again = variants(read_sweep(sweep))[0]
    assert not is_finished(tmp_path / "study", again)
