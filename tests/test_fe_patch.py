"""Uniform-pressure patch test and the augmented Lagrangian's penetration control.

A frictionless block of height H pressed by a uniform displacement d of its top face,
the top free tangentially (or ν = 0 with the top held tangentially), is in uniaxial
stress: σ_nn = −p everywhere. The block (modulus E_eff: E in 3D, E/(1 − ν²) in plane
strain) and the penalty ε_N = penalty·E/h act as springs in series:

    p = d / (H / E_eff + 1 / ε_N),    penetration = p / ε_N,    Fn = p · area.

Linear and quadratic elements represent this state exactly and lumped areas integrate a
uniform traction exactly (1/6, 2/3, 1/6 on a three-node edge), so all of it holds to
rounding.
"""

import warnings

import numpy as np
import pytest
import scipy.linalg
from test_fe_support import iterations_line, point_data, run, stress_tensors

from fefric.solve.model import build_model

E, H, D = 2.0, 0.5, 0.01


def _patch(dim, element, nu, lateral, penalty=10.0, method="penalty"):
    box = [1.0, 0.8, H] if dim == 3 else [1.0, H]
    cells = [4, 3, 2] if dim == 3 else [5, 2]
    return {
        "mesh": {"box": box, "cells": cells, "element": element},
        "material": {"E": E, "nu": nu},
        "contact": {"method": method, "penalty_normal": penalty},
        "load": [{"steps": 2, "displacement": [lateral] * (dim - 1) + [-D]}],
    }


def _exact(scene, nu, lateral):
    dim = scene.dim
    e_eff = E / (1.0 - nu**2) if (dim == 2 and lateral == "free") else E
    eps_n = scene.contact.penalty_normal * E / build_model(scene).block.h_contact
    p = D / (H / e_eff + 1.0 / eps_n)
    area = np.prod(scene.mesh.box[:-1])
    return p, p / eps_n, area


CASES = [
    (3, "hex1", 0.3, "free"),
    (3, "tet1", 0.3, "free"),
    (2, "quad1", 0.3, "free"),
    (2, "tri1", 0.3, "free"),
    (3, "hex1", 0.0, 0.0),
    (3, "tet1", 0.0, 0.0),
    (2, "quad1", 0.0, 0.0),
    (2, "tri1", 0.0, 0.0),
    (3, "hex2", 0.3, "free"),
    (2, "quad2", 0.3, "free"),
    (2, "tri2", 0.3, "free"),
    (3, "hex2", 0.0, 0.0),
    (2, "quad2", 0.0, 0.0),
    (2, "tri2", 0.0, 0.0),
]


@pytest.mark.parametrize("solver", ["condensed", "full"])
@pytest.mark.parametrize("dim, element, nu, lateral", CASES)
def test_uniform_pressure_patch_is_exact(tmp_path, dim, element, nu, lateral, solver):
    d = _patch(dim, element, nu, lateral)
    with warnings.catch_warnings():
        # frictionless with a tangentially free top: the block's tangential rigid motion
        # is not determined (reported: the condensed path warns of an ill-conditioned
        # contact Jacobian); the stresses and pressures are determined and exact
        if lateral == "free":
            warnings.simplefilter("ignore", scipy.linalg.LinAlgWarning)
        scene, summary, h = run(d, tmp_path, solver=solver)
    iterations_line(f"patch {element} nu={nu} {solver}", summary)
    p_exact, penetration, area = _exact(scene, nu, lateral)
    points, data = point_data(tmp_path, len(h))
    bottom = np.isclose(points[:, dim - 1], 0.0)
    np.testing.assert_allclose(data["contact_pressure"][bottom], p_exact, rtol=1e-10)
    assert h[-1]["Fn"] == pytest.approx(p_exact * area, rel=1e-10)
    assert h[-1]["n_contact"] == bottom.sum()
    # uniaxial stress: σ_nn = −p at every node, shear and lateral stresses vanish
    stress = stress_tensors(data["stress"])
    expected = np.zeros((3, 3))
    expected[dim - 1, dim - 1] = -p_exact
    if dim == 2:  # plane strain: σzz = ν(σxx + σyy), out of the plane
        expected[2, 2] = -nu * p_exact
    np.testing.assert_allclose(
        stress, np.broadcast_to(expected, stress.shape), atol=1e-10 * p_exact
    )
    # the penalty's penetration, p / ε_N
    gap = points[bottom, dim - 1] + data["displacement"][bottom, dim - 1]
    np.testing.assert_allclose(-gap, penetration, rtol=1e-9)


def _max_penetration(out_dir, step, dim):
    points, data = point_data(out_dir, step)
    gap = points[:, dim - 1] + data["displacement"][:, dim - 1]
    return -gap[data["contact_pressure"] > 0.0].min()


def _press_3d(method, penalty):
    """A default-like frictional 3D block (ν = 0.3, top held): a non-uniform pressure."""
    return {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": [4, 4, 2]},
        "material": {"E": 1.0, "nu": 0.3},
        "contact": {
            "method": method,
            "penalty_normal": penalty,
            "penalty_tangential": 100.0,
            "tolerance": 1e-4,
        },
        "friction": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.5},
        "load": [{"steps": 2, "displacement": [0.0, 0.0, -0.01]}],
    }


@pytest.mark.parametrize("penalty", [1.0, 10.0, 100.0])
def test_augmented_lagrangian_penetration_below_tolerance(tmp_path, penalty):
    d = _press_3d("augmented", penalty)
    scene, summary, h = run(d, tmp_path)
    iterations_line(f"augmented penalty={penalty}", summary)
    h_contact = build_model(scene).block.h_contact
    penetration = _max_penetration(tmp_path, len(h), 3)
    assert 0.0 <= penetration <= scene.contact.tolerance * h_contact
    assert h[-1]["n_contact"] > 0


def test_plain_penalty_penetration_scales_as_one_over_penalty(tmp_path):
    """Penalty: penetration·penalty → a constant as the penalty grows (series springs)."""
    results = {}
    for penalty in (1.0, 10.0, 100.0, 1000.0):
        out = tmp_path / f"pen{penalty:g}"
        scene, summary, h = run(_patch(3, "hex1", 0.0, 0.0, penalty=penalty), out)
        results[penalty] = _max_penetration(out, len(h), 3)
        p_exact, penetration, _ = _exact(scene, 0.0, 0.0)
        assert results[penalty] == pytest.approx(penetration, rel=1e-9)
    # series springs: penetration·penalty = p h/E grows to D h E_eff/(H E) (rigid plane)
    scaled = np.array([results[k] * k for k in sorted(results)])
    assert np.all(np.diff(scaled) > 0.0)  # approaches the rigid-block limit from below
    assert scaled[-1] / scaled[-2] == pytest.approx(1.0, abs=1e-2)
    assert results[1000.0] / results[100.0] == pytest.approx(0.1, rel=1e-2)
