"""The iterative (AMG-preconditioned Krylov) path takes the iterates of the full path.

Same Newton algorithm, the linear solves to 1e-12 of ‖R‖: the histories agree to 1e-8.
"""

import copy

import numpy as np
import pytest

from fefric.io.scene import DEFAULT_SCENE, scene_from_dict
from fefric.run import run_scene

pytest.importorskip("pyamg")

RTOL = 1e-8
FORCES = ("Fx", "Fy", "Fz", "Fn", "Ft1", "Ft2")


def _frictionless_2d():
    return {
        "mesh": {"box": [1.0, 0.5], "cells": [8, 4], "element": "quad1"},
        "material": {"E": 1.0, "nu": 0.3},
        "plane": {"point": [0.0, 0.0], "normal": [0.0, 1.0]},
        "load": [{"steps": 3, "displacement": [0.0, -0.01]}],
    }


def _anisotropic_3d():
    d = copy.deepcopy(DEFAULT_SCENE)
    d["mesh"]["cells"] = [4, 4, 2]
    d["load"] = [
        {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
        {"steps": 4, "displacement": [0.05, 0.02, -0.01]},
    ]
    return d


def _history(folder):
    return np.atleast_1d(np.genfromtxt(folder / "history.csv", delimiter=",", names=True))


@pytest.mark.parametrize(
    "make_scene", [_frictionless_2d, _anisotropic_3d], ids=lambda f: f.__name__
)
def test_iterative_and_full_paths_agree(make_scene, tmp_path):
    scene = scene_from_dict(make_scene())
    for kind in ("full", "iterative"):
        assert run_scene(scene, tmp_path / kind, solver=kind, write=False).solver == kind
    it, ref = _history(tmp_path / "iterative"), _history(tmp_path / "full")
    assert len(it) == len(ref) > 0
    names = [c for c in FORCES if c in ref.dtype.names]
    scale = max(np.abs(ref[c]).max() for c in names)
    assert abs(ref["Fn"][-1]) > 0.0
    for column in names:
        assert np.abs(it[column] - ref[column]).max() <= RTOL * scale, column
    np.testing.assert_array_equal(it["n_slip"], ref["n_slip"])


def test_scene_accepts_iterative():
    d = _frictionless_2d()
    d["solver"] = {"linear": "iterative"}
    assert scene_from_dict(d).solver.linear == "iterative"
