"""A real run killed in the middle and resumed matches the uninterrupted run."""

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import meshio
import numpy as np
import pytest

SCENE = """
[mesh]
box = [1.0, 1.0, 0.5]
cells = [5, 5, 3]
[material]
E = 1.0
nu = 0.3
[friction]
limit = "elliptic"
c1 = 0.4
c2 = 0.2
theta = 0.5
potential = "elliptic"
p = 0.5
[wear]
gamma = 0.01
q = 2.0
counterface_fraction = 0.3
[[load]]
steps = 3
displacement = [0.0, 0.0, -0.01]
[[load]]
steps = 40
displacement = [0.08, 0.03, -0.01]
"""


def _run(args, **kw):
    cmd = [sys.executable, "-m", "fefric", "run", *args]
    return subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.PIPE, **kw)


def _rows(folder):
    with open(Path(folder) / "history.csv", newline="") as f:
        return list(csv.DictReader(f))


def _numbers(rows):
    keys = [k for k in rows[0] if k != "wall_s"]
    return np.array([[float(r[k]) for k in keys] for r in rows])


def _full_and_killed(tmp_path, text, rows, sig):
    """Run the scene ``text`` to the end into ``full``, and again into ``cut``, killed by
    ``sig`` once ``rows`` steps have converged: (scene file, full, cut, kept rows, stderr)."""
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    full, cut = tmp_path / "full", tmp_path / "cut"
    assert _run([str(scene), "--out", str(full), "--quiet"]).wait(timeout=300) == 0
    proc = _run([str(scene), "--out", str(cut), "--quiet"])
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:  # wait for some converged steps, then kill
        if (cut / "history.csv").exists() and len(_rows(cut)) >= rows:
            break
        time.sleep(0.02)
    os.kill(proc.pid, sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()
    kept = len(_rows(cut))
    assert rows <= kept < 43, "the kill must land mid-run"
    return scene, full, cut, kept, err


def _resume_matches(scene, full, cut, names):
    """Resume ``cut``: its history and the fields of the files ``names`` equal ``full``'s."""
    resumed = _run([str(scene), "--resume", str(cut), "--quiet"])
    _, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err.decode()
    a, b = _numbers(_rows(full)), _numbers(_rows(cut))
    assert a.shape == b.shape
    np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-15)
    for name in names:
        ma, mb = meshio.read(full / name), meshio.read(cut / name)
        assert set(ma.point_data) == set(mb.point_data)
        for field in ma.point_data:
            np.testing.assert_allclose(
                mb.point_data[field], ma.point_data[field], rtol=1e-12, atol=1e-15
            )


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_killed_run_resumes_identically(tmp_path, sig):
    scene, full, cut, kept, err = _full_and_killed(tmp_path, SCENE, 12, sig)
    assert b"Traceback" not in err
    # what was kept is a valid, readable series up to the last converged step
    assert len(list(cut.glob("step_*.vtu"))) >= kept - 1
    _resume_matches(scene, full, cut, [sorted(full.glob("step_*.vtu"))[-1].name])


def _scene_dict(every, face_every=None):
    import tomllib

    d = tomllib.loads(SCENE)
    d["output"] = {"every": every}
    if face_every is not None:
        d["output"]["face_every"] = face_every
    return d


def test_output_every_changes_only_what_is_written(tmp_path):
    """Steps between outputs skip the condensed path's interior back-substitution and the
    checkpoint. Its history and the fields of the written steps equal those of the same
    path writing every step (to rounding), and the fields those of the full reference
    path (to the paths' agreement, 1e-10 per step, here after 43 steps of wear)."""
    from fefric.io.scene import scene_from_dict
    from fefric.run import run_scene

    runs = {
        (4, "condensed"): tmp_path / "sparse",
        (1, "condensed"): tmp_path / "every",
        (1, "full"): tmp_path / "reference",
    }
    for (every, solver), folder in runs.items():
        run_scene(scene_from_dict(_scene_dict(every)), folder, solver=solver)
    sparse, every, reference = runs.values()
    np.testing.assert_allclose(
        _numbers(_rows(sparse)), _numbers(_rows(every)), rtol=1e-12, atol=1e-15
    )
    written = sorted(p.name for p in sparse.glob("step_*.vtu"))
    assert written == [f"step_{n:05d}.vtu" for n in (*range(4, 43, 4), 43)]
    for name in written:
        fields = [meshio.read(folder / name).point_data for folder in runs.values()]
        for key, value in fields[0].items():  # displacement and stress include the interior
            scale = np.abs(value).max()
            np.testing.assert_allclose(value, fields[1][key], rtol=0, atol=1e-12 * scale)
            np.testing.assert_allclose(value, fields[2][key], rtol=0, atol=1e-9 * scale)


def test_killed_run_with_sparse_output_resumes_identically(tmp_path):
    """With output.every = 4 the checkpoint lags the last converged step: a resume
    recomputes the steps after it and matches the uninterrupted run."""
    text = SCENE + "[output]\nevery = 4\n"
    scene, full, cut, kept, err = _full_and_killed(tmp_path, text, 14, signal.SIGINT)
    # the message names the last converged step and the checkpoint a resume starts from
    message = err.decode()
    assert f"results up to step {kept} kept" in message, message
    if kept % 4:
        assert f"continues from the checkpoint of step {kept - kept % 4}" in message, message
    _resume_matches(scene, full, cut, ["step_00040.vtu", "step_00043.vtu"])


def test_the_contact_face_between_outputs_has_the_fields_of_every_step(tmp_path):
    """``face_every = 1`` with ``every = 4``: the block's series and checkpoints as with
    ``every = 4`` alone, and the face at every step, solved on the contact DOFs only.
    Its fields equal those of the run writing everything every step (to rounding), less
    the stress between outputs, which needs the interior."""
    from fefric.io.folder import CONTACT_FACE_FOLDER
    from fefric.io.output import read_series
    from fefric.io.scene import scene_from_dict
    from fefric.run import run_scene

    face, every = tmp_path / "face", tmp_path / "every"
    run_scene(scene_from_dict(_scene_dict(4, face_every=1)), face)
    run_scene(scene_from_dict(_scene_dict(1)), every)
    np.testing.assert_allclose(
        _numbers(_rows(face)), _numbers(_rows(every)), rtol=1e-12, atol=1e-15
    )
    outputs = (*range(4, 43, 4), 43)
    assert sorted(p.name for p in face.glob("step_*.vtu")) == [f"step_{n:05d}.vtu" for n in outputs]
    written = read_series(face / CONTACT_FACE_FOLDER)
    reference = read_series(every / CONTACT_FACE_FOLDER)
    assert [t for t, _ in written] == [t for t, _ in reference] and len(written) == 43
    for step, ((_, mesh), (_, ref)) in enumerate(zip(written, reference, strict=True), 1):
        with_stress = set(ref.point_data)
        expected = with_stress if step in outputs else with_stress - {"stress", "von_mises"}
        assert set(mesh.point_data) == expected, step
        for key, value in mesh.point_data.items():
            scale = max(np.abs(ref.point_data[key]).max(), 1e-300)
            np.testing.assert_allclose(
                value, ref.point_data[key], rtol=0, atol=1e-12 * scale, err_msg=f"{key} {step}"
            )


def test_killed_run_with_the_face_every_step_resumes_identically(tmp_path):
    """The face's files after the last checkpoint are dropped on resume and written
    again: every step's face once, equal to the uninterrupted run's."""
    from fefric.io.folder import CONTACT_FACE_FOLDER
    from fefric.io.output import read_pvd, step_file

    text = SCENE + "[output]\nevery = 4\nface_every = 1\n"
    scene, full, cut, kept, err = _full_and_killed(tmp_path, text, 14, signal.SIGINT)
    assert len(read_pvd(cut / CONTACT_FACE_FOLDER)) == kept
    faces = [f"{CONTACT_FACE_FOLDER}/{step_file(n)}" for n in range(kept - 3, 44)]
    _resume_matches(scene, full, cut, ["step_00040.vtu", "step_00043.vtu", *faces])
    assert read_pvd(cut / CONTACT_FACE_FOLDER) == read_pvd(full / CONTACT_FACE_FOLDER)
    assert len(read_pvd(cut / CONTACT_FACE_FOLDER)) == 43
