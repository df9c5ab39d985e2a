"""``fefric plot`` on a damaged folder: one line naming the file, exit 2, never a
traceback or VTK's errors (the hostile inputs of issue 24)."""

import shutil

import pytest

from fefric.cli import main
from fefric.io.output import step_file
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

pytest.importorskip("pyvista")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    scene = scene_from_dict(
        {
            "mesh": {"box": [1.0, 0.5], "cells": [4, 2]},
            "friction": {"limit": "coulomb", "mu": 0.3},
            "load": [{"steps": 2, "displacement": [0.01, -0.01]}],
        }
    )
    run_scene(scene, out)
    return out


@pytest.fixture
def copy(run_dir, tmp_path):
    folder = tmp_path / "run"
    shutil.copytree(run_dir, folder)
    return folder


def _plot(folder, capfd, field="contact_pressure"):
    status = main(["plot", str(folder), "--field", field, "--out", str(folder / "pics")])
    out, err = capfd.readouterr()
    return status, err


def _one_line(err, *parts):
    assert err.count("\n") == 1 and "Traceback" not in err and "vtk" not in err.lower(), err
    for part in parts:
        assert part in err, err


PVD_CASES = {
    "empty": "",
    "not XML": "step_00001.vtu 1.0\n",
    "no timestep": '<VTKFile><Collection><DataSet file="step_00001.vtu"/></Collection></VTKFile>',
    "no file": '<VTKFile><Collection><DataSet timestep="1"/></Collection></VTKFile>',
    "bad step name": (
        '<VTKFile><Collection><DataSet timestep="1" file="step_x.vtu"/></Collection></VTKFile>'
    ),
    "no steps": "<VTKFile><Collection></Collection></VTKFile>",
}


@pytest.mark.parametrize("text", list(PVD_CASES.values()), ids=list(PVD_CASES))
def test_a_damaged_results_pvd_is_named(copy, capfd, text):
    (copy / "results.pvd").write_text(text)
    status, err = _plot(copy, capfd)
    assert status == 2
    _one_line(err, f"{copy / 'results.pvd'}")


def test_a_deleted_vtu_is_named(copy, capfd):
    (copy / step_file(2)).unlink()
    status, err = _plot(copy, capfd, "von_mises")
    assert status == 2
    _one_line(err, str(copy / step_file(2)), "no such file")


@pytest.mark.parametrize("where", ["block", "face"])
def test_a_vtu_cut_short_is_named(copy, capfd, where):
    path = copy / step_file(2) if where == "block" else copy / "contact_face" / step_file(2)
    path.write_bytes(path.read_bytes()[:400])
    status, err = _plot(copy, capfd)
    assert status == 2
    _one_line(err, str(path), "cannot be read")


def test_a_folder_in_place_of_a_vtu_is_named(copy, capfd):
    (copy / step_file(2)).unlink()
    (copy / step_file(2)).mkdir()
    status, err = _plot(copy, capfd)
    assert status == 2
    _one_line(err, str(copy / step_file(2)), "must be a VTU file")


@pytest.mark.parametrize(
    "plane, key",
    [('plane = "up"', "plane"), ("[plane]\nnormal = [0.0, 1.0, 0.0]", "plane.normal")],
)
def test_a_bad_plane_in_scene_toml_is_named(copy, capfd, plane, key):
    text = (copy / "scene.toml").read_text()
    start = text.index("[plane]")
    end = text.index("\n[", start + 1)
    (copy / "scene.toml").write_text(plane + "\n" + text[:start] + text[end + 1 :])
    status, err = _plot(copy, capfd)
    assert status == 2
    _one_line(err, str(copy / "scene.toml"), f"{key} = ")
