"""Helpers of the finite-element contact tests (test_fe_*.py): run a scene, read it back.

The helpers run a scene dict through :func:`fefric.run.run_scene` and return the
history (a numpy structured array) and the point data of written steps, so that the
tests check physics on exactly what a user gets from ``fefric run``. The one test
here checks the helpers themselves.
"""

import copy
from pathlib import Path

import meshio
import numpy as np

from fefric.io.output import step_file
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

ROOT = Path(__file__).resolve().parents[1]
MESHES = ROOT / "meshes"

#: the elliptic non-associated law of the default scene (θ ≠ 0: axes rotated)
ELLIPTIC = {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.5, "potential": "elliptic"}
ELLIPTIC["p"] = 0.5


def run(scene_dict, out_dir, solver=None, write=True):
    """Run a scene dict; return (scene, summary, history)."""
    scene = scene_from_dict(copy.deepcopy(scene_dict))
    out_dir = Path(out_dir)
    summary = run_scene(scene, out_dir, solver=solver, write=write)
    return scene, summary, read_history(out_dir)


def read_history(out_dir):
    """history.csv as a structured array (one row per step)."""
    return np.atleast_1d(np.genfromtxt(Path(out_dir) / "history.csv", delimiter=",", names=True))


def point_data(out_dir, step):
    """(points, point data) of a written step."""
    mesh = meshio.read(Path(out_dir) / step_file(step))
    return mesh.points, mesh.point_data


def stress_tensors(components):
    """(n, 3, 3) stresses from the six components of a VTU's ``stress`` (XX, YY, ZZ, XY,
    YZ, XZ: the order ParaView names)."""
    xx, yy, zz, xy, yz, xz = np.asarray(components).T
    return np.stack([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]]).transpose(2, 0, 1)


def iterations_line(name, summary):
    """A one-line report of the Newton iterations per step (printed by the tests)."""
    its = np.asarray(summary.newton_iterations)
    line = f"{name}: Newton iterations per step mean {its.mean():.2f}, max {its.max()}"
    print(line)
    return its


def assert_finite(out_dir, history):
    """No NaN or inf in history.csv nor in any point data of any written step."""
    for name in history.dtype.names:
        assert np.all(np.isfinite(history[name])), f"history column {name} not finite"
    for step in history["step"].astype(int):
        path = Path(out_dir) / step_file(step)
        if not path.exists():
            continue
        for key, values in meshio.read(path).point_data.items():
            assert np.all(np.isfinite(values)), f"step {step}: point data {key} not finite"


def test_helpers_round_trip(tmp_path):
    """A frictionless press: history and point data come back, one row per step."""
    d = {
        "mesh": {"box": [1.0, 0.5], "cells": [4, 2]},
        "load": [{"steps": 2, "displacement": [0.0, -0.01]}],
    }
    _, summary, h = run(d, tmp_path)
    assert h["step"].tolist() == [1.0, 2.0]
    assert len(summary.newton_iterations) == 2
    points, data = point_data(tmp_path, 2)
    assert points.shape[0] == data["displacement"].shape[0]
    assert_finite(tmp_path, h)
