"""Stiff and extreme scenes: each converges (cutting steps if it must) and is finite.

Small 3D blocks (4 × 4 × 2 hex) pressed and slid at an angle to the orthotropy axes.
Each scene must run to its end without ConvergenceError, with no NaN or inf in
history.csv nor in the point data, and show the physics it is about (zero force while
lifted off, stick in the centre when only pressed, the force reversing with the slip).
The full and condensed Newton paths solve the same equations with the same iterates:
their histories agree to 1e-10 relative.
"""

import math

import numpy as np
import pytest
from test_fe_support import ELLIPTIC, assert_finite, iterations_line, point_data, run

PRESS = [{"steps": 2, "displacement": [0.0, 0.0, -0.01]}]
SLIDE = [{"steps": 6, "displacement": [0.05, 0.02, -0.01]}]


def block(
    friction=ELLIPTIC, nu=0.3, penalty=100.0, loads=PRESS + SLIDE, cells=(4, 4, 2), tangential=None
):
    tangential = penalty if tangential is None else tangential
    d = {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": list(cells)},
        "material": {"E": 1.0, "nu": nu},
        "contact": {"penalty_normal": penalty, "penalty_tangential": tangential},
        "load": loads,
    }
    if friction is not None:
        d["friction"] = dict(friction)
    return d


SUPERELLIPTIC = {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "theta": 0.5}
SUPERELLIPTIC |= {"potential": "elliptic", "p": 0.5}
PHI = 0.5

SCENES = {
    "penalty 1e1": block(penalty=1e1),
    "penalty 1e8": block(penalty=1e8, tangential=100.0),
    "penalty 1e8 tangential": block(penalty=1e8),
    "elliptic m=0.05 p=1": block(friction=dict(ELLIPTIC, c2=0.02, p=1.0)),
    "elliptic m=0.05 p=0": block(friction=dict(ELLIPTIC, c2=0.02, p=0.0)),
    "superelliptic n=1.1": block(friction=dict(SUPERELLIPTIC, n=1.1)),
    "superelliptic n=20": block(friction=dict(SUPERELLIPTIC, n=20.0)),
    "elliptic p=0": block(friction=dict(ELLIPTIC, p=0.0)),
    "elliptic p=1": block(friction=dict(ELLIPTIC, p=1.0)),
    "asperity mu=0.95 mu_cr": block(
        friction={"limit": "asperity", "mu": 0.95 / math.tan(PHI), "phi": PHI, "theta": 0.5}
    ),
    "nu=0.49": block(nu=0.49),
}
SLOW = {"superelliptic n=1.1", "penalty 1e8"}
SLOW |= {"penalty 1e8 tangential"}


@pytest.mark.parametrize(
    "name",
    [pytest.param(n, marks=pytest.mark.slow) if n in SLOW else n for n in SCENES],
)
def test_extreme_scene_converges_and_is_finite(tmp_path, name):
    _, summary, h = run(SCENES[name], tmp_path)
    iterations_line(name, summary)
    assert len(h) == 8
    assert_finite(tmp_path, h)
    assert h[-1]["n_contact"] > 0 and h[-1]["Fn"] > 0.0


def test_sliding_reversal(tmp_path):
    """Forward then backward: the friction force reverses and slip becomes steady again."""
    loads = PRESS + SLIDE + [{"steps": 8, "displacement": [-0.03, -0.01, -0.01]}]
    _, summary, h = run(block(loads=loads), tmp_path)
    iterations_line("reversal", summary)
    assert_finite(tmp_path, h)
    forward = np.array([0.05, 0.02]) / np.hypot(0.05, 0.02)
    along = np.array([h["Ft1"], h["Ft2"]]).T @ forward  # plane on block, along the push
    assert along[7] < 0.0 < along[-1]  # resists the forward, then the backward slide
    assert h[7]["n_slip"] == h[-1]["n_slip"] == h[-1]["n_contact"]


def test_separation_and_recontact(tmp_path):
    """Press, lift the block off the plane, press again: zero force while open."""
    loads = [
        {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
        {"steps": 2, "displacement": [0.02, 0.0, -0.01]},
        {"steps": 2, "displacement": [0.02, 0.0, 0.01]},  # lifted: top 0.01 above
        {"steps": 2, "displacement": [0.02, 0.0, -0.01]},
        {"steps": 2, "displacement": [0.04, 0.0, -0.01]},
    ]
    _, summary, h = run(block(loads=loads), tmp_path)
    iterations_line("separation", summary)
    assert_finite(tmp_path, h)
    lifted = h[5]  # end of the lift segment
    assert lifted["n_contact"] == 0
    for key in ("Fx", "Fy", "Fz", "Fn", "Ft1", "Ft2"):
        assert lifted[key] == 0.0
    points, data = point_data(tmp_path, 6)
    assert np.all(data["contact_pressure"] == 0.0)
    assert np.all(data["contact_status"] == 0)
    # pressed again to the same depth: about the normal force before the lift (not
    # exactly: the frictional state of the re-contact differs from the slid one)
    assert h[7]["Fn"] == pytest.approx(h[3]["Fn"], rel=0.1)
    assert h[-1]["n_contact"] == h[3]["n_contact"]


def test_zero_slip_pressing_with_large_friction(tmp_path):
    """Pressing only, friction 2: the centre sticks, the tangential resultant vanishes."""
    friction = dict(ELLIPTIC, c1=2.0, c2=1.5)
    _, summary, h = run(block(friction=friction, loads=PRESS, cells=(6, 6, 3)), tmp_path)
    iterations_line("zero slip", summary)
    assert_finite(tmp_path, h)
    points, data = point_data(tmp_path, len(h))
    bottom = np.isclose(points[:, 2], 0.0)
    centre = bottom & (np.abs(points[:, 0] - 0.5) < 0.3) & (np.abs(points[:, 1] - 0.5) < 0.3)
    assert np.all(data["contact_status"][centre] == 1)  # stick
    assert np.all(data["slip"][bottom] == 0.0)
    # point symmetry of the block and π-periodicity of the law: no net tangential force
    assert np.hypot(h[-1]["Ft1"], h[-1]["Ft2"]) < 1e-10 * h[-1]["Fn"]


@pytest.mark.parametrize(
    "name", ["penalty 1e1", "superelliptic n=20", "nu=0.49", "separation", "frictionless"]
)
def test_full_and_condensed_paths_agree(tmp_path, name):
    if name == "separation":
        loads = [
            {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
            {"steps": 2, "displacement": [0.02, 0.0, 0.01]},
            {"steps": 2, "displacement": [0.04, 0.0, -0.01]},
        ]
        d = block(loads=loads)
    elif name == "frictionless":
        d = block(friction=None)
    else:
        d = SCENES[name]
    histories = {}
    for solver in ("condensed", "full"):
        _, summary, histories[solver] = run(d, tmp_path / solver, solver=solver, write=False)
        iterations_line(f"{name} {solver}", summary)
    c, f = histories["condensed"], histories["full"]
    columns = ("Fx", "Fy", "Fz", "Fn", "Ft1", "Ft2")
    a = np.array([c[k] for k in columns])
    b = np.array([f[k] for k in columns])
    assert np.max(np.abs(a - b)) <= 1e-10 * np.max(np.abs(a))
    for k in ("n_contact", "n_slip"):
        np.testing.assert_array_equal(c[k], f[k])
