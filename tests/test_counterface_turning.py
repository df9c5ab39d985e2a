"""A block on a turning counterface (a pin-on-disc): the plane turns about the axis
through ``counterface.center`` along its normal, and every contact node slides with its
own velocity ω × r; the friction and wear laws' axes turn with the counterface."""

import numpy as np
import pytest

from fefric.contact.plane import RigidPlane
from fefric.io.scene import scene_from_dict
from fefric.solve.march import initial_state, march
from fefric.solve.model import build_model
from fefric.solve.plan import scene_plan
from fefric.solve.stepping import StepSolver

CENTRE = [-1.5, 0.5, 0.0]  # the block [0, 1]²'s centre is 2 from the disc's axis


def _march(d):
    """(model, the last state, its report) of the scene table ``d``."""
    scene = scene_from_dict(d)
    model = build_model(scene)
    stepper = StepSolver(model, scene.solver, scene.contact, scene.wear_law)
    plan = scene_plan(scene, model.dim, model.block.h_contact)
    start = plan.start(initial_state(model, scene.contact, scene.wear_law))
    *_, (state, report, _) = march(model, stepper, plan, start)
    return model, state, report


def _pin(friction, turns=0.25, steps=6, extra=None):
    held = [0.0, 0.0, -0.005]
    d = {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": [6, 6, 3]},
        "material": {"E": 1.0, "nu": 0.3},
        "friction": friction,
        "load": [
            {"steps": 2, "displacement": held},
            {
                "steps": steps,
                "displacement": held,
                "counterface": {"center": CENTRE, "turns": turns},
            },
        ],
    }
    d.update(extra or {})
    return d


@pytest.mark.parametrize("turns", [0.25, -0.25])
def test_friction_follows_the_disc_at_every_node(turns):
    """Coulomb friction in full slip: the plane's tangential traction on each node is
    μ p along the disc's motion there (the disc drags the pin along): over a step that
    turns the disc by Δφ, the node slides relative to the disc by (I − R(Δφ))(x − c) in
    the disc's axes of the step's end, the chord of its circle about the axis."""
    mu = 0.3
    model, state, report = _march(_pin({"limit": "coulomb", "mu": mu}, turns))
    node_to_plane = model.node_to_plane
    resp = report.result.response
    angle = state.contact.angle
    assert angle == pytest.approx(2 * np.pi * turns)
    loaded = resp.pressure > 1e-3 * resp.pressure.max()
    drag = -node_to_plane.global_vectors(resp.traction, angle)  # plane on block, tangential
    x = node_to_plane.coordinates + state.displacement.reshape(-1, 3)[model.block.contact_nodes]
    radius = (x - np.array(CENTRE))[:, :2]
    turn = 2 * np.pi * turns / 6  # the last step's Δφ
    c, s = np.cos(turn), np.sin(turn)
    slid = radius - radius @ np.array([[c, s], [-s, c]])  # (I − R(Δφ)) r, rows
    direction = np.zeros_like(x)
    direction[:, :2] = -slid / np.linalg.norm(slid, axis=1)[:, None]
    along = np.einsum("ij,ij->i", drag, direction)
    np.testing.assert_allclose(along[loaded], mu * resp.pressure[loaded], rtol=1e-6)
    across = np.linalg.norm(drag - along[:, None] * direction, axis=1)
    # the nodes themselves move a little within the step (the block deforms as the
    # traction turns with the disc): their own displacement adds to the slip
    assert np.max(across[loaded]) <= 1e-4 * mu * resp.pressure.max()


def test_the_laws_axes_turn_with_the_counterface():
    """An elliptic law (c1 along the counterface's axis 1, c2 across): as the disc turns,
    a node's slip direction relative to the counterface's axes turns with it, so the
    friction magnitude |T|/p = f(α) changes with the angle of the disc and equals the
    law's value at the slip direction in the counterface's axes."""
    friction = {"limit": "elliptic", "c1": 0.4, "c2": 0.2}
    model, state, report = _march(_pin(friction, turns=0.125, steps=4))
    resp = report.result.response
    loaded = resp.pressure > 1e-3 * resp.pressure.max()
    law = model.node_to_plane.law
    traction = resp.traction[loaded]  # T, in the counterface's axes (theta = 0)
    alpha = np.arctan2(traction[:, 1], traction[:, 0])
    ratio = np.linalg.norm(traction, axis=1) / resp.pressure[loaded]
    np.testing.assert_allclose(ratio, law.f_local(alpha), rtol=1e-6)
    # the disc has turned by 45°: in its axes the slip is no longer along the sliding
    # direction seen from the block's axes; f(α) spans the law's range across the face
    assert 0.2 - 1e-9 < ratio.min() < ratio.max() < 0.4 + 1e-9


def test_tangential_position_is_the_counterface_frame():
    """A point fixed in space, seen from a counterface turned by φ about c, is the point
    turned by −φ about c; global_position inverts tangential_position."""
    plane = RigidPlane.from_arrays([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], center=CENTRE)
    x = np.array([[0.3, 0.7, 0.0], [1.0, -0.2, 0.0]])
    phi = 0.7
    local = plane.tangential_position(x, 0.0, phi)
    c, s = np.cos(-phi), np.sin(-phi)
    r = x[:, :2] - np.array(CENTRE[:2])
    turned = np.stack([c * r[:, 0] - s * r[:, 1], s * r[:, 0] + c * r[:, 1]], axis=1)
    np.testing.assert_allclose(local, turned + np.array(CENTRE[:2]), atol=1e-14)
    np.testing.assert_allclose(plane.global_position(local, 0.0, phi), x, atol=1e-14)


@pytest.mark.parametrize(
    ("change", "key", "allowed"),
    [
        ({"turns": 0.0}, "load[1].counterface.turns", "must not be 0"),
        ({"turns": float("nan")}, "load[1].counterface.turns", ""),
        ({"center": [0.0, 1.0]}, "load[1].counterface.center", ""),
    ],
)
def test_bad_counterface_is_one_error(change, key, allowed):
    from fefric.errors import InputError

    d = _pin({"limit": "coulomb", "mu": 0.3})
    d["load"][1]["counterface"].update(change)
    with pytest.raises(InputError) as err:
        scene_from_dict(d)
    assert err.value.key == key
    assert allowed in str(err.value)


def test_counterface_needs_3d():
    from fefric.errors import InputError

    d = {
        "mesh": {"box": [1.0, 0.5], "cells": [4, 2]},
        "friction": {"limit": "coulomb", "mu": 0.3},
        "load": [{"steps": 1, "displacement": [0.0, -0.01], "counterface": {"turns": 1.0}}],
    }
    with pytest.raises(InputError) as err:
        scene_from_dict(d)
    assert err.value.key == "load[0].counterface"
    assert "3D" in str(err.value)
