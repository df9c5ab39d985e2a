"""``[mesh] shape = ...`` in a scene: every bad key is one line and exit 2 before any
file is touched; a run keeps its generated mesh in the folder (the same mesh as the
scene makes again) and resumes on it; Gmsh missing is one line with the install
command."""

import builtins

import meshio
import numpy as np
import pytest

from fefric.cli import main
from fefric.errors import InputError
from fefric.fem.mesh import file_mesh
from fefric.io.folder import MESH_FILE
from fefric.io.history import read_history
from fefric.io.scene import load_scene, scene_from_dict
from fefric.io.toml_writer import dumps
from fefric.preflight import preflight
from fefric.run import run_scene
from fefric.solve.stepping import StepOptions

EARLIER = ("step_00099.vtu", "results.pvd", "history.csv", "checkpoint_00099.npz")


def _sphere(**mesh):
    return {
        "mesh": {"shape": "sphere", "size": 0.15, "size_far": 0.4, "fine_radius": 0.2, **mesh},
        "friction": {"limit": "coulomb", "mu": 0.3},
        "load": [{"steps": 3, "displacement": [0.0, 0.0, -0.01]}],
    }


BAD = [
    ({"radius": 0.0}, "mesh.radius", "must be in [1e-30"),
    ({"radius": -1.0}, "mesh.radius", "must be in [1e-30"),
    ({"radius": float("nan")}, "mesh.radius", "must be a finite number"),
    ({"height": 2.0}, "mesh.height", "must be below the diameter 2 * radius = 2"),
    ({"height": 3.5}, "mesh.height", "must be below the diameter"),
    ({"shape": "pin", "radius": 0.5, "edge_radius": 0.6}, "mesh.edge_radius", "must be below"),
    ({"shape": "pin", "edge_radius": -0.1}, "mesh.edge_radius", "must be >= 0"),
    ({"size": 0.5, "size_far": 5.0}, "mesh.size_far", "the body's smallest dimension, 1"),
    ({"size": 5.0}, "mesh.size", "the body's smallest dimension"),
    ({"size": 0.3, "size_far": 0.2}, "mesh.size", "must be at most mesh.size_far = 0.2"),
    ({"size": 1e-5, "fine_radius": 0.5}, "mesh.size", "of memory to assemble the stiffness"),
    ({"grading": 0.0}, "mesh.grading", "must be in (0, 1]"),
    ({"element": "tet2"}, "mesh.element", "face corners have zero contact area"),
    ({"element": "quad1"}, "mesh.element", "must be one of 'hex1', 'tet1', 'hex2' for a 3D"),
    ({"shape": "ball"}, "mesh.shape", "must be one of 'sphere', 'cylinder', 'pin'"),
    ({"file": "a.msh"}, "mesh.file", "not with mesh.shape"),
    ({"box": [1.0, 1.0, 1.0]}, "mesh.box", "not with mesh.shape"),
    ({"cells": [1, 1, 1]}, "mesh.cells", "not with mesh.shape"),
    ({"length": 2.0}, "mesh.length", "only with mesh.shape = 'cylinder'"),
    ({"edge_radius": 0.1}, "mesh.edge_radius", "only with mesh.shape = 'pin'"),
]


@pytest.mark.parametrize("mesh, key, allowed", BAD, ids=[b[1] + str(i) for i, b in enumerate(BAD)])
def test_bad_shape_is_one_line_and_touches_nothing(tmp_path, capsys, mesh, key, allowed):
    scene = tmp_path / "scene.toml"
    scene.write_text(dumps(_sphere(**mesh)), encoding="utf-8")
    out = tmp_path / "out"
    out.mkdir()
    for name in EARLIER:
        (out / name).write_text("old")
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"{key} = " in err and allowed in err, err
    assert all((out / name).read_text() == "old" for name in EARLIER)
    assert not (out / "scene.toml").exists() and not (out / MESH_FILE).exists()


def test_shape_keys_without_shape():
    with pytest.raises(InputError, match=r"mesh.radius = 1.0: only with mesh.shape"):
        scene_from_dict({"mesh": {"box": [1.0, 1.0], "cells": [2, 2], "radius": 1.0}})


def test_gmsh_missing_is_one_line_with_the_install_command(monkeypatch):
    real_import = builtins.__import__

    def no_gmsh(name, *args, **kwargs):
        if name == "gmsh":
            raise OSError("libGLU.so.1: cannot open shared object file")
        return real_import(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_gmsh)
    with pytest.raises(InputError) as err:
        preflight(scene_from_dict(_sphere()))
    text = str(err.value)
    assert "\n" not in text and text.startswith("mesh.shape = 'gmsh': needs Gmsh")
    assert "libGLU.so.1" in text and "pip install gmsh" in text and "apt-get install" in text


def test_run_keeps_its_mesh_and_resumes_on_it(tmp_path):
    """The folder's mesh.msh is the run's mesh (its nodes are those of the VTU files) and
    reads as a mesh file with its named boundaries; the scene saved in the folder makes
    the same mesh again, and a run interrupted at its last step resumes to the history
    of an uninterrupted one."""
    scene = scene_from_dict(_sphere())
    full, cut = tmp_path / "full", tmp_path / "cut"
    run_scene(scene, full)
    saved = file_mesh(full / MESH_FILE)
    np.testing.assert_array_equal(saved.points, meshio.read(full / "step_00003.vtu").points)
    assert saved.contact_nodes.size and saved.loaded_nodes.size
    again = load_scene(full / "scene.toml").mesh.block_mesh(None)
    assert again.source == (full / MESH_FILE).read_bytes()

    def interrupt_in_step_3(iteration):
        if len((cut / "history.csv").read_text().splitlines()) == 3:  # header, 2 rows
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_scene(scene, cut, options=StepOptions(observer=interrupt_in_step_3))
    assert len(read_history(cut)["step"]) == 2
    run_scene(scene, cut, resume=True)
    a, b = read_history(full), read_history(cut)
    for name in a:
        if name != "wall_s":
            np.testing.assert_allclose(b[name], a[name], rtol=1e-12, atol=1e-15)
