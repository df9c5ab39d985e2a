"""The iterative (AMG-preconditioned Krylov) path converges to the solutions of the full path.

Inexact Newton (the linear solves to η_k ‖R_k‖, Eisenstat–Walker) in the same loop with
the same stopping rule (the true residual to 1e-10): the iterates may differ, the
converged forces agree to 1e-8 and the stick/slip counts exactly.
"""

import numpy as np
import pytest
from test_solve_paths import _anisotropic_3d, _dead_load_3d, _frictionless_2d, _history

from fefric.io.scene import scene_from_dict
from fefric.run import run_scene

pytest.importorskip("pyamg")

from fefric.solve.iterative import IterativePath, polar_rotation  # noqa: E402

RTOL = 1e-8
FORCES = ("Fx", "Fy", "Fz", "Fn", "Ft1", "Ft2")


@pytest.mark.parametrize(
    "make_scene", [_frictionless_2d, _anisotropic_3d, _dead_load_3d], ids=lambda f: f.__name__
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


def test_rotated_preconditioner_keeps_krylov_short(tmp_path):
    """Sliding with friction: the slip tangent couples tangential rows to the normal gap
    with μ k_n; the polar rotation of the contact rows takes that coupling out of the
    preconditioned operator, so GMRES needs a few iterations per solve, and the
    hierarchy is not rebuilt at every solve."""
    scene = scene_from_dict(_anisotropic_3d())
    summary = run_scene(scene, tmp_path, solver="iterative", write=False)
    (solver,) = summary.path_statistics.values()
    assert solver.solves > 0
    assert solver.krylov_iterations / solver.solves <= 30
    assert solver.factorizations < solver.solves


def test_polar_rotation_is_a_rotation_times_spd():
    rng = np.random.default_rng(1)
    blocks = rng.standard_normal((50, 3, 3)) + 3.0 * np.eye(3)
    blocks = blocks[np.linalg.det(blocks) > 0]
    u, h = polar_rotation(blocks)
    np.testing.assert_allclose(u @ h, blocks, atol=1e-12)
    np.testing.assert_allclose(
        u @ u.transpose(0, 2, 1), np.broadcast_to(np.eye(3), u.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(u), 1.0)
    np.testing.assert_allclose(h, h.transpose(0, 2, 1), atol=1e-12)
    assert np.all(np.linalg.eigvalsh(h) > 0.0)


def test_polar_rotation_of_a_reflection_is_proper():
    u, _ = polar_rotation(np.diag([1.0, 2.0, -1e-9])[None])
    np.testing.assert_allclose(np.linalg.det(u), 1.0)


def test_unknown_forcing_is_named():
    with pytest.raises(
        ValueError, match="forcing = 'newton': must be 'eisenstat-walker' or 'fixed'"
    ):
        IterativePath(None, np.zeros((0, 2), dtype=int), True, forcing="newton")


def test_scene_accepts_iterative():
    d = _frictionless_2d()
    d["solver"] = {"linear": "iterative"}
    assert scene_from_dict(d).solver.linear == "iterative"
