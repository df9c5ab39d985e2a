"""A 3D block in steady sliding reproduces the point rule of its friction law.

Once every contact node slips steadily with the block's velocity (direction β), each
node carries T = p t(β) (ERRATA §4: the plane's friction force on the block is −T), so
the resultant of the plane on the block gives −(Ft1, Ft2)·(e_β, e_β⊥)/Fn = (t_n, t_t)
of :func:`fefric.laws.point_rule`, whatever the pressure distribution (ν ≠ 0, dead
load). Pushed in x with y free, the block drifts until the friction force has no y
component: the force angle is α = 0 and the slip angle ``law.slip_direction(0)``.
"""

import numpy as np
import pytest
from test_fe_support import ELLIPTIC, iterations_line, point_data, run

from fefric.laws import point_rule
from fefric.laws.closed_forms import superelliptic_elliptic_traction

PRESS = -0.005  # top face displacement (block height 0.25: strain 2 %)
SLIDE = 0.1  # sliding distance: ~20 elastic slip lengths, transient decayed to ~1e-6


def _block(nu, loads, friction=ELLIPTIC):
    return {
        "mesh": {"box": [1.0, 1.0, 0.25], "cells": [6, 6, 2], "element": "hex1"},
        "material": {"E": 1.0, "nu": nu},
        "contact": {"penalty_normal": 100.0, "penalty_tangential": 100.0},
        "friction": dict(friction),
        "load": loads,
    }


def _sliding_loads(beta, dead_load):
    e = [SLIDE * np.cos(beta), SLIDE * np.sin(beta)]
    if dead_load:  # x, y prescribed; z a total force (the top moves rigidly in z)
        force = ["free", "free", -0.02]
        return [
            {"steps": 2, "displacement": [0.0, 0.0, "free"], "force": force},
            {"steps": 10, "displacement": [e[0], e[1], "free"], "force": force},
        ]
    return [
        {"steps": 2, "displacement": [0.0, 0.0, PRESS]},
        {"steps": 10, "displacement": [e[0], e[1], PRESS]},
    ]


@pytest.mark.parametrize(
    "beta, nu, dead_load",
    [(0.2, 0.0, False), (1.3, 0.0, False), (2.6, 0.0, False), (-0.3, 0.3, True)],
)
def test_steady_sliding_reproduces_the_point_rule(tmp_path, beta, nu, dead_load):
    scene, summary, h = run(_block(nu, _sliding_loads(beta, dead_load)), tmp_path, write=False)
    iterations = iterations_line(f"steady sliding beta={beta} nu={nu}", summary)
    last = h[-1]
    assert last["n_slip"] == last["n_contact"] == 49  # every contact node slips
    e_beta = np.array([np.cos(beta), np.sin(beta)])
    e_perp = np.array([-np.sin(beta), np.cos(beta)])
    friction_on_block = np.array([last["Ft1"], last["Ft2"]])
    t_n = -friction_on_block @ e_beta / last["Fn"]
    t_t = -friction_on_block @ e_perp / last["Fn"]
    rule = point_rule(scene.law, beta)
    assert t_n == pytest.approx(float(rule.t_n), abs=1e-3)
    assert t_t == pytest.approx(float(rule.t_t), abs=1e-3)
    assert abs(t_t) > 0.05  # the friction force is not parallel to the slip
    if dead_load:
        assert last["Fn"] == pytest.approx(0.02, rel=1e-12)
    assert iterations[-1] <= 4  # steady sliding: Newton from the last step converges fast


@pytest.mark.parametrize("beta", [0.2, 1.3, 2.6, -0.3])
def test_rhombic_limit_with_elliptic_potential_slides_by_eqn_65(tmp_path, beta):
    """The superellipse at n = 1 (a rhombus, corners and all) with the elliptic potential:
    the slip direction is the smooth ellipse's normal, so the return map has no corner to
    find, and steady sliding gives the closed form (65) (law axes rotated by θ)."""
    theta, c1, c2, p = 0.4, 0.4, 0.2, 0.5
    rhombus = {
        "limit": "superelliptic", "c1": c1, "c2": c2, "n": 1.0, "theta": theta,
        "potential": "elliptic", "p": p,
    }  # fmt: skip
    block = _block(0.3, _sliding_loads(beta, False), rhombus)
    scene, summary, h = run(block, tmp_path, write=False)
    last = h[-1]
    assert last["n_slip"] == last["n_contact"] == 49
    tx, ty = superelliptic_elliptic_traction(c1, c2, 1.0, p, beta - theta)
    rotation = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    traction = rotation @ [tx, ty]
    friction_on_block = np.array([last["Ft1"], last["Ft2"]]) / last["Fn"]
    for e in (np.array([np.cos(beta), np.sin(beta)]), np.array([-np.sin(beta), np.cos(beta)])):
        assert -friction_on_block @ e == pytest.approx(traction @ e, abs=1e-5)
    assert max(summary.newton_iterations) <= 8


@pytest.mark.parametrize("theta", [0.5, 1.0, -0.4])
@pytest.mark.parametrize("z_mode", ["displacement", "force"])
def test_push_in_x_with_y_free_drifts_at_the_rule_angle(tmp_path, theta, z_mode):
    if z_mode == "displacement":
        loads = [
            {"steps": 2, "displacement": [0.0, "free", PRESS]},
            {"steps": 10, "displacement": [SLIDE, "free", PRESS]},
        ]
    else:
        force = ["free", "free", -0.02]
        loads = [
            {"steps": 2, "displacement": [0.0, "free", "free"], "force": force},
            {"steps": 10, "displacement": [SLIDE, "free", "free"], "force": force},
        ]
    friction = dict(ELLIPTIC, theta=theta)
    scene, summary, h = run(_block(0.3, loads, friction), tmp_path)
    iterations_line(f"drift theta={theta} z={z_mode}", summary)
    n = len(h)
    points, before = point_data(tmp_path, n - 1)
    _, after = point_data(tmp_path, n)
    bottom = np.isclose(points[:, 2], 0.0)
    predicted = float(scene.law.slip_direction(0.0))
    assert abs(predicted) > 0.2  # a real drift, not along the push
    # the accumulated slip of the last step, node by node
    slip = after["slip"][bottom] - before["slip"][bottom]
    angles = np.arctan2(slip[:, 1], slip[:, 0])
    np.testing.assert_allclose(angles, predicted, atol=1e-3)
    # and the mean displacement increment of the bottom (the block's drift)
    du = (after["displacement"][bottom] - before["displacement"][bottom]).mean(axis=0)
    assert np.arctan2(du[1], du[0]) == pytest.approx(predicted, abs=1e-3)
    assert abs(h[-1]["Fy"]) < 1e-10 * h[-1]["Fn"]  # y is free: no force along it
