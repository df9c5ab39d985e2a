"""The iterative (AMG-preconditioned Krylov) path takes the iterates of the full path.

Same Newton algorithm, the linear solves to 1e-12 of ‖R‖: the histories agree to 1e-8.
"""

import numpy as np
import pytest
from test_perf_paths import _anisotropic_3d, _frictionless_2d, _history

from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

pytest.importorskip("pyamg")

RTOL = 1e-8
FORCES = ("Fx", "Fy", "Fz", "Fn", "Ft1", "Ft2")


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
