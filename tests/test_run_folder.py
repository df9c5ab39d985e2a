"""A run owns its folder: every scene the schema accepts runs, everything else is
rejected with exit 2 before any file is touched; a new run clears only fefric's files
and saves its scene; a resume checks the folder and the scene."""

import copy

import meshio
import numpy as np
import pytest
from threadpoolctl import ThreadpoolController, threadpool_info

import fefric.run
from fefric.cli import main
from fefric.errors import ConvergenceError
from fefric.fem import ELEMENTS, element_names
from fefric.fem.mesh import ELEMENT_ALIASES, UNSUPPORTED_ELEMENTS
from fefric.io.history import read_history
from fefric.io.output import last_history_step, last_step
from fefric.io.scene import load_scene, scene_from_dict, scene_to_dict
from fefric.io.toml_writer import dumps
from fefric.solve.factorization import pardiso_available
from fefric.solve.model import build_model
from fefric.solve.stepping import StepOptions, StepSolver
from fefric.validate import read_toml

EARLIER = ("step_00099.vtu", "results.pvd", "history.csv", "checkpoint_00099.npz")


def _scene(element="quad1", steps=3):
    dim = 3 if element in element_names(3) else 2
    box, cells = ([1.0, 1.0, 0.5], [2, 2, 1]) if dim == 3 else ([1.0, 0.5], [4, 2])
    return {
        "mesh": {"box": box, "cells": cells, "element": element},
        "friction": {"limit": "coulomb", "mu": 0.3},
        "load": [{"steps": steps, "displacement": [0.0] * (dim - 1) + [-0.001]}],
    }


def _write(folder, d, name="scene.toml"):
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / name
    path.write_text(dumps(d), encoding="utf-8")
    return path


def _earlier_run(out):
    """A folder with an earlier run's files and a file of the user's."""
    out.mkdir(parents=True)
    for name in EARLIER:
        (out / name).write_text("old")
    (out / "notes.txt").write_text("mine")


def _untouched(out):
    return all((out / name).read_text() == "old" for name in EARLIER) and (
        (out / "notes.txt").read_text() == "mine"
    )


@pytest.mark.parametrize("element", list(ELEMENTS))
def test_every_accepted_element_runs(tmp_path, element):
    scene = _write(tmp_path, _scene(element))
    out = tmp_path / "out"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 0
    history = np.genfromtxt(out / "history.csv", delimiter=",", names=True)
    assert history["step"].tolist() == [1.0, 2.0, 3.0]
    assert np.all(history["Fn"] > 0.0)  # pressed: the plane pushes back
    assert (
        meshio.read(out / "step_00003.vtu").cells[0].type
        == meshio.read(out / "step_00001.vtu").cells[0].type
    )


@pytest.mark.parametrize("element", [*UNSUPPORTED_ELEMENTS, *ELEMENT_ALIASES, "hex3"])
def test_other_element_names_rejected_before_any_file(tmp_path, capsys, element):
    dim = 3 if "hex" in element or "tet" in element else 2
    d = _scene(element_names(dim)[0])
    d["mesh"]["element"] = element
    scene = _write(tmp_path, d)
    out = tmp_path / "out"
    _earlier_run(out)
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"mesh.element = '{element}': must be one of" in err
    assert str(scene) in err and "Traceback" not in err
    if element in UNSUPPORTED_ELEMENTS:
        assert UNSUPPORTED_ELEMENTS[element] in err
    assert _untouched(out) and not (out / "scene.toml").exists()
    assert main(["run", str(scene), "--out", str(tmp_path / "new"), "--quiet"]) == 2
    assert not (tmp_path / "new").exists()


def _tri6_mesh(path):
    """Two quadratic triangles (tri6) with named boundaries, written by meshio."""
    points = np.array(
        [[0, 0], [1, 0], [1, 1], [0, 1], [0.5, 0], [1, 0.5], [0.5, 0.5], [0, 0.5], [0.5, 1]],
        dtype=float,
    )
    points = np.column_stack([points, np.zeros(len(points))])
    cells = [
        ("triangle6", np.array([[0, 1, 2, 4, 5, 6], [0, 2, 3, 6, 8, 7]])),
        ("line3", np.array([[0, 1, 4], [3, 2, 8]])),
    ]
    mesh = meshio.Mesh(
        points,
        cells,
        cell_data={
            "gmsh:physical": [np.array([3, 3]), np.array([1, 2])],
            "gmsh:geometrical": [np.array([1, 1]), np.array([1, 2])],
        },
        field_data={
            "body": np.array([3, 2]),
            "contact": np.array([1, 1]),
            "loaded": np.array([2, 1]),
        },
    )
    meshio.write(path, mesh, file_format="gmsh22", binary=False)


def test_quadratic_mesh_file_rejected_before_any_file(tmp_path, capsys):
    _tri6_mesh(tmp_path / "tri6.msh")
    d = _scene()
    d["mesh"] = {"file": "tri6.msh", "contact": "contact", "loaded": "loaded"}
    scene = _write(tmp_path, d)
    out = tmp_path / "out"
    _earlier_run(out)
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 2
    captured = capsys.readouterr()
    assert captured.out == "" and captured.err.count("\n") == 1
    assert "mesh.file = 'tri6.msh'" in captured.err and "quadratic" in captured.err
    assert _untouched(out)


def test_new_run_clears_earlier_results_only_and_saves_its_scene(tmp_path, capsys):
    scene_file = _write(tmp_path, _scene())
    out = tmp_path / "out"
    _earlier_run(out)
    # results without their scene.toml are not this scene's: kept without --overwrite
    assert main(["run", str(scene_file), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"fefric: error: --out = '{out}': holds files of a fefric run without its "
        "scene.toml (checkpoint_00099.npz, history.csv, results.pvd); --overwrite replaces "
        "them, --resume continues that run, or choose another --out\n"
    )
    assert _untouched(out)
    assert main(["run", str(scene_file), "--out", str(out), "--quiet", "--overwrite"]) == 0
    assert not (out / "step_00099.vtu").exists() and not (out / "checkpoint_00099.npz").exists()
    assert (out / "notes.txt").read_text() == "mine"
    assert last_step(out) == 3 and "old" not in (out / "history.csv").read_text()
    assert load_scene(out / "scene.toml") == load_scene(scene_file)


def test_resume_checks_folder_and_scene(tmp_path, capsys):
    scene_file = _write(tmp_path, _scene())
    out = tmp_path / "out"
    assert main(["run", str(scene_file), "--resume", str(out), "--quiet"]) == 2
    assert "--resume = " in capsys.readouterr().err  # no checkpoint yet
    assert main(["run", str(scene_file), "--out", str(out), "--quiet"]) == 0
    before = (out / "history.csv").read_text()
    assert main(["run", str(scene_file), "--resume", str(out), "--quiet"]) == 0
    assert (out / "history.csv").read_text() == before  # nothing after the last step
    assert capsys.readouterr().err == (
        f"fefric: the run in {out} is complete (3 of 3 steps); nothing to resume\n"
    )
    other = copy.deepcopy(_scene())
    other["material"] = {"E": 2.0}
    other_file = _write(tmp_path, other, "other.toml")
    assert main(["run", str(other_file), "--resume", str(out)]) == 2
    err = capsys.readouterr().err
    assert "was run with another scene" in err and err.count("\n") == 1
    assert (out / "history.csv").read_text() == before
    args = ["run", str(scene_file), "--resume", str(out), "--out", str(tmp_path / "x")]
    assert main(args) == 2
    assert "must be the --resume folder" in capsys.readouterr().err


def test_convergence_failure_names_the_kept_steps(tmp_path, capsys, monkeypatch):
    """A step that cannot converge: run_scene's error carries the last converged step and
    the folder (data, not text); the command line says so in one line, exit 3."""
    step = StepSolver.step

    def failing_third_step(self, march, load_step, *args, **kwargs):
        if load_step.number == 3:
            raise ConvergenceError("step 3: Newton did not converge after 6 step cuts")
        return step(self, march, load_step, *args, **kwargs)

    monkeypatch.setattr(StepSolver, "step", failing_third_step)
    d = _scene(steps=4)
    d["output"] = {"every": 2}
    scene_file = _write(tmp_path, d)
    out = tmp_path / "out"
    with pytest.raises(ConvergenceError) as info:
        fefric.run.run_scene(load_scene(scene_file), out)
    assert info.value.last_step == 2 and info.value.out_dir == out
    assert main(["run", str(scene_file), "--out", str(out), "--quiet"]) == 3
    err = capsys.readouterr().err
    assert err == (
        "fefric: error: step 3: Newton did not converge after 6 step cuts; "
        f"results up to step 2 kept in {out}\n"
    )
    assert last_history_step(out) == 2 and last_step(out) == 2


@pytest.mark.parametrize("backend", ["auto", "superlu", "pardiso"])
def test_solver_backend_is_a_scene_key(backend):
    if backend == "pardiso" and not pardiso_available():
        pytest.skip("pypardiso is not installed")
    d = _scene()
    d["solver"] = {"backend": backend, "linear": "condensed"}
    scene = scene_from_dict(d)
    assert scene.solver.backend == backend
    assert scene_from_dict(scene_to_dict(scene)) == scene
    assert scene_to_dict(scene)["solver"]["backend"] == backend
    path = build_model(scene).system_for(scene.loads[0].modes).path
    expected = {"auto": "pardiso" if pardiso_available() else "superlu"}.get(backend, backend)
    assert path.factor.backend == expected


def test_solver_backend_validated(tmp_path, capsys):
    d = _scene()
    d["solver"] = {"backend": "mumps"}
    scene_file = _write(tmp_path, d)
    assert main(["run", str(scene_file), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "solver.backend = 'mumps': must be one of 'auto', 'pardiso', 'superlu'" in err
    assert not (tmp_path / "out").exists()
    assert read_toml(scene_file)["solver"] == {"backend": "mumps"}


@pytest.mark.parametrize("threads", [1, 2])
def test_blas_threads_hold_during_the_run_only(tmp_path, threads):
    """run_scene's blas_threads (the CLI's --blas-threads) is the OpenBLAS thread count
    while the steps are solved, and the caller's afterwards."""
    seen = []

    def recording(iteration):
        seen.extend(i["num_threads"] for i in threadpool_info() if i["internal_api"] == "openblas")

    controller = ThreadpoolController().select(internal_api="openblas")
    if not controller.lib_controllers:
        pytest.skip("numpy and scipy do not use OpenBLAS here")
    with controller.limit(limits=3):
        options = StepOptions(observer=recording)
        fefric.run.run_scene(
            scene_from_dict(_scene()), tmp_path, blas_threads=threads, options=options
        )
        after = {i["num_threads"] for i in threadpool_info() if i["internal_api"] == "openblas"}
    assert seen and set(seen) == {threads}
    assert after == {3}


def _history(out):
    """history.csv's columns, without the wall time."""
    return {k: v for k, v in read_history(out).items() if k != "wall_s"}


def test_a_finished_run_extended_by_load_segments_matches_the_longer_run(tmp_path, capsys):
    """``--resume`` with the saved scene and a further [[load]] segment continues the
    finished run into it: its history equals that of the longer scene run from the start
    (to 1e-12 of each column; the final residuals, at rounding level, to 1e-12), and the
    longer scene is the run's from then on."""
    short = copy.deepcopy(_scene())
    short["load"].append({"steps": 4, "displacement": [0.02, -0.001]})
    longer = copy.deepcopy(short)
    longer["load"].append({"steps": 4, "displacement": [-0.01, -0.001]})
    short_file, long_file = _write(tmp_path, short), _write(tmp_path, longer, "longer.toml")
    out, full = tmp_path / "out", tmp_path / "full"
    assert main(["run", str(short_file), "--out", str(out), "--quiet"]) == 0
    assert main(["run", str(long_file), "--out", str(full), "--quiet"]) == 0
    assert main(["run", str(long_file), "--resume", str(out), "--quiet"]) == 0
    extended, reference = _history(out), _history(full)
    assert len(reference["step"]) == 11
    assert reference["n_slip"].max() > 0 and reference["dissipated_energy"][-1] > 0  # sliding
    for key, values in reference.items():
        atol = 1e-12 if key == "residual" else 1e-12 * np.abs(values).max()
        np.testing.assert_allclose(extended[key], values, rtol=0, atol=atol, err_msg=key)
    assert load_scene(out / "scene.toml") == load_scene(long_file)
    capsys.readouterr()
    assert main(["run", "--resume", str(out), "--quiet"]) == 0
    assert "is complete (11 of 11 steps)" in capsys.readouterr().err
    # the saved scene with its segments changed, or shortened: another scene
    for loads in (short["load"][:1], [*short["load"][:1], longer["load"][2], longer["load"][1]]):
        other_file = _write(tmp_path, dict(longer, load=loads), "other.toml")
        assert main(["run", str(other_file), "--resume", str(out)]) == 2
        assert "was run with another scene" in capsys.readouterr().err


def test_a_run_with_cycles_is_not_extended_by_load_segments(tmp_path, capsys):
    """A segment after the last of a scene with [cycles] would join its cycle: refused in
    one line naming [cycles], the folder untouched. (The scene has no [wear]: cycles of
    friction alone, each computed.)"""
    cycled = copy.deepcopy(_scene())
    cycled["load"].append({"steps": 2, "displacement": [0.01, -0.001]})
    cycled["cycles"] = {"count": 2, "first": 2}
    longer = copy.deepcopy(cycled)
    longer["load"].append({"steps": 2, "displacement": [0.0, -0.001]})
    out = tmp_path / "out"
    assert main(["run", str(_write(tmp_path, cycled)), "--out", str(out), "--quiet"]) == 0
    assert len(_history(out)["step"]) == 3 + 2 * 2  # the press, then 2 cycles of 2 steps
    before = (out / "history.csv").read_text()
    assert main(["run", str(_write(tmp_path, longer, "longer.toml")), "--resume", str(out)]) == 2
    err = capsys.readouterr().err
    assert "[cycles]" in err and err.count("\n") == 1
    assert (out / "history.csv").read_text() == before
