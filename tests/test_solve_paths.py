"""The condensed, sparse and full paths of Newton's method agree.

They share one loop (``fefric.solve.newton.newton``) and differ only in how a correction
is solved: the condensed path on the contact DOFs with a kept dense factorization, the
sparse path with a kept sparse one, the full path factoring the sparse Jacobian at every
iteration. So they take the same iterates to their linear solvers' tolerance: the
sparse and full paths the same residual histories, the condensed path the same from the
first correction on (it starts with the interior in equilibrium, the others reach it
with the first correction, which is linear in the interior DOFs); histories and fields
equal to 1e-10. Both factorization backends. No timings here.
"""

import copy
import importlib.util

import meshio
import numpy as np
import pytest
import scipy.sparse as sp
from test_solve_factorization import BACKEND_PARAMS, needs_pardiso

from fefric.fem import box_mesh
from fefric.fem.elasticity import averaged_nodal_stress, nodal_stress
from fefric.io.output import step_file
from fefric.io.scene import DEFAULT_SCENE, scene_from_dict
from fefric.run import run_scene
from fefric.solve.paths import make_path

RTOL = 1e-10
FORCES = ("Fx", "Fy", "Fz", "Fn", "Ft1", "Ft2")
COUNTS = ("n_contact", "n_slip", "newton_iterations")
PATHS = ("condensed", "sparse", "full")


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


def _dead_load_3d():
    d = copy.deepcopy(DEFAULT_SCENE)
    d["mesh"]["cells"] = [4, 4, 2]
    d["load"] = [
        {"steps": 2, "displacement": [0.0, "free", "free"], "force": ["free", "free", -0.005]},
        {"steps": 4, "displacement": [0.05, "free", "free"], "force": ["free", "free", -0.005]},
    ]
    return d


SCENES = [_frictionless_2d, _anisotropic_3d, _dead_load_3d]


def _history(folder):
    rows = np.genfromtxt(folder / "history.csv", delimiter=",", names=True)
    return np.atleast_1d(rows)


def _close(a, b, scale=None):
    """|a - b| <= RTOL * scale, the scale by default the largest entry of a and b."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if scale is None:
        scale = max(np.abs(a).max(initial=0.0), np.abs(b).max(initial=0.0), 1e-300)
    return np.abs(a - b).max(initial=0.0) <= RTOL * scale


@pytest.mark.parametrize("backend", BACKEND_PARAMS)
@pytest.mark.parametrize("make_scene", SCENES, ids=lambda f: f.__name__)
def test_the_three_paths_agree(make_scene, backend, tmp_path, monkeypatch):
    import fefric.solve.model as model

    built = []
    original = model.build_model

    def on_backend(scene, solver_kind=None):
        built.append(original(scene, solver_kind, backend=backend))
        return built[-1]

    monkeypatch.setattr("fefric.run.build_model", on_backend)
    scene = scene_from_dict(make_scene())
    runs = {}
    for kind in PATHS:
        summary = run_scene(scene, tmp_path / kind, solver=kind, write=True)
        assert summary.solver == kind
        runs[kind] = summary
    for m in built:
        path = next(iter(m.paths.values()))
        assert path.name == m.solver_kind
    ref = _history(tmp_path / "full")
    force_scale = max(np.abs(ref[c]).max() for c in FORCES)  # a zero column compares to it
    assert abs(ref["Fn"][-1]) > 0.0  # the block is in contact: the test compares something
    for kind in ("condensed", "sparse"):
        fast = _history(tmp_path / kind)
        assert len(fast) == len(ref) > 0
        for column in FORCES:
            assert _close(fast[column], ref[column], force_scale), (kind, column)
        for column in COUNTS:
            np.testing.assert_array_equal(fast[column], ref[column], err_msg=column)
        for step in range(1, len(fast) + 1):
            a = meshio.read(tmp_path / kind / step_file(step)).point_data
            b = meshio.read(tmp_path / "full" / step_file(step)).point_data
            assert a.keys() == b.keys()
            for name in a:
                assert _close(a[name], b[name]), (kind, step, name)
        # the same iterates: residual histories of equal lengths, equal where they are
        # above the linear solvers' tolerance (the corrections are solved to 1e-12, or to
        # 1e-4 of Newton's tolerance near convergence); the condensed path's start has the
        # interior in equilibrium, the full path's after its first correction
        first = 1 if kind == "condensed" else 0
        for h_fast, h_ref in zip(
            runs[kind].residual_histories, runs["full"].residual_histories, strict=True
        ):
            assert len(h_fast) == len(h_ref)
            h_fast, h_ref = np.asarray(h_fast)[first:], np.asarray(h_ref)[first:]
            above = h_ref > 1e-6
            np.testing.assert_allclose(h_fast[above], h_ref[above], rtol=1e-6)


@needs_pardiso
def test_memory_estimates_of_the_factors():
    """PARDISO's estimates: an LU of J holds more than a Cholesky of K̄, which holds more
    than K̄ itself."""
    from test_solve_factorization import block_system

    from fefric.solve.factorization import factor_memory

    A, _ = block_system(cells=(8, 8, 4), springs=1.0)
    lu, cholesky = factor_memory(A, symmetric=False), factor_memory(A, symmetric=True)
    assert lu > cholesky > 12.0 * A.nnz


def test_auto_takes_the_cheaper_path_that_fits(monkeypatch):
    """Small contact faces: condensed. Above the limit, by PARDISO's estimates of J's
    sparse factor: the condensed path while its dense factorization of J costs no more
    flops than the sparse one and the Cholesky factor (half the LU's bytes) with its
    dense n_c × n_c arrays fits; else the sparse path (its LU), then the condensed one if
    only it fits, then the iterative one (when pyamg is installed)."""
    from test_solve_factorization import block_system

    import fefric.solve.paths as paths

    A, contact = block_system(cells=(3, 3, 2))
    index = contact.reshape(-1, 3)
    n = contact.size
    assert paths.auto_path(A, index, False) == "condensed"
    # without MKL there is no estimate of the sparse factor: above the limit, sparse
    monkeypatch.setattr(paths, "resolve_backend", lambda backend: "superlu")
    assert paths.auto_path(A, index, False, limit=1) == "sparse"
    # with it, the choice follows PARDISO's estimates (stood in for below)
    monkeypatch.setattr(paths, "resolve_backend", lambda backend: "pardiso")
    matrices = 3 * 12.0 * A.nnz
    dense = (2 + 7 / 6) * 8.0 * n**2  # H, its copy, one kept factorization of J
    lu = 0.2 * dense  # a large contact face: the dense arrays rule
    sparse_flops = {"3d": n**3, "strip": 1e-3 * n**3}  # against the dense LU's (2/3) n³
    expected = "iterative" if importlib.util.find_spec("pyamg") else "sparse"
    for kind, flops in sparse_flops.items():
        monkeypatch.setattr(
            paths, "factor_cost", lambda A, symmetric, f=flops: (0.5 * lu if symmetric else lu, f)
        )

        def decide(budget, symmetric=False):  # ``budget``: the bytes a path may plan to use
            return paths.auto_path(A, index, symmetric, memory=budget / 0.8, limit=1)

        condensed = 0.5 * lu + dense + matrices
        assert decide(1.001 * condensed) == ("condensed" if kind == "3d" else "sparse")
        assert decide(0.999 * condensed) == "sparse"  # lu + matrices fits
        assert decide(0.999 * (lu + matrices)) == expected
        # frictionless: J is factored by Cholesky
        assert decide(0.999 * (lu + matrices), symmetric=True) == "sparse"
        assert decide(0.999 * (0.5 * lu + matrices), symmetric=True) == expected
    # only the condensed path fits (J's LU 4 dense arrays, its Cholesky 2): it is taken,
    # whatever it costs
    monkeypatch.setattr(paths, "factor_cost", lambda A, symmetric: (4 * dense, 1.0))
    budget = 3.5 * dense + matrices
    assert paths.auto_path(A, index, False, memory=budget / 0.8, limit=1) == "condensed"


@needs_pardiso
def test_auto_takes_the_sparse_path_for_a_block_one_element_thick():
    """A 2D strip of 4,000 × 1 cells (its 8,002 free DOFs all on the contact face): the
    dense factorization of J would cost 342 GFlop, the sparse one a few MFlop: sparse.
    A 3D block above the limit keeps the condensed path (its dense LU about 0.3 of the
    sparse)."""
    import fefric.solve.paths as paths
    from fefric.fem import ConstrainedSystem, box_mesh, stiffness_matrix

    for box, cells, expected in (
        ([2.0, 0.5], [4000, 1], "sparse"),
        ([1.0, 1.0, 0.5], [12, 12, 6], "condensed"),
    ):
        block = box_mesh(box, cells, "quad1" if len(cells) == 2 else "hex1")
        dim = len(cells)
        K = stiffness_matrix(block, 1.0, 0.3)
        system = ConstrainedSystem(K, dim, block.loaded_nodes, ["displacement"] * dim)
        dofs = dim * block.contact_nodes[:, None] + np.arange(dim)
        index = system.reduced_index(dofs.ravel()).reshape(dofs.shape)
        assert paths.auto_path(system.reduced_stiffness, index, False, limit=100) == expected


def test_unknown_path_is_named():
    with pytest.raises(ValueError, match="solver.linear = 'direct': must be one of"):
        make_path("direct", sp.identity(3, format="csr"), np.zeros((1, 3), int), True)


@pytest.mark.parametrize("element", ["quad1", "tri1", "hex1", "tet1"])
def test_fast_stress_recovery_equals_the_direct_average(element):
    dim = 2 if element in ("quad1", "tri1") else 3
    block = box_mesh([1.0] * dim, [3] * dim, element, np.eye(dim)[-1])
    u = np.random.default_rng(1).normal(size=block.points.size)
    fast = nodal_stress(block, u, 2.0, 0.3)
    assert _close(fast, averaged_nodal_stress(block, u, 2.0, 0.3))
    assert _close(nodal_stress(block, u, 2.0, 0.3), fast)  # the cached operators again
