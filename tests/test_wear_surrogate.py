"""A cycle's wear as a piecewise-linear function of the profile (fefric.solve.wear_surrogate):
the pressures it predicts when open nodes enter the contact against the re-solved step,
and its Jacobian against finite differences."""

import numpy as np
import pytest
from example_loader import load_example
from test_wear_sensitivity import _pressures_with_offset, _solved

from fefric.io.scene import scene_from_dict
from fefric.solve import wear_surrogate as surrogate
from fefric.solve.wear_sensitivity import step_response


def _cylinder(vertical):
    """The half disc of wear_cylinder_2d pressed and slid one step, dead-loaded or held:
    its contact is a few nodes wide and the nodes beside it are open."""
    d = load_example("wear_cylinder_2d").scene("small")
    press, slide = d["load"][0], dict(d["load"][1], steps=1)
    if vertical == "displacement":
        press = {"steps": 3, "displacement": [0.0, -0.004]}
        slide = {"steps": 1, "displacement": [0.01, -0.004]}
    else:
        slide["displacement"] = [0.01, "free"]
    d["load"] = [press, slide]
    d.pop("cycles", None)
    return scene_from_dict(d)


def _step_model(scene):
    """(model, stepper, state before the step, step, report, the step's CycleModel)."""
    model, stepper, before, step, report = _solved(scene)
    pressure = report.result.response.pressure
    response = step_response(model, stepper, step, report.result.start, report.result, pressure)
    # Δw = p: c = 1 at every node, the model's "wear" is the pressure itself
    assert np.all(response.scale == 1.0)
    cycle = surrogate.stack(None, response)
    return model, stepper, before, step, report, surrogate.CycleModel(cycle, pressure, 0 * pressure)


@pytest.mark.parametrize(("vertical", "within"), [("force", 1e-10), ("displacement", 0.1)])
def test_nodes_entering_the_contact_take_the_pressures_of_the_resolved_step(vertical, within):
    """Offsets that close the gaps of the two open nodes beside the contact (each by 1.5
    times its gap) make them touch. The surrogate's pressures, the two entering nodes'
    complementarity solved with their neighbours' friction, are those of the step
    re-solved with the offsets: to 1e-10 of the largest pressure under the dead load,
    where the entering nodes slide as their neighbours do; to 10 % held, where the
    re-solved step starts their friction from zero (they stick for part of it). Without
    the entering nodes (the linearized contact) they are off by more than 3 times as
    much."""
    model, stepper, before, step, report, cycle_model = _step_model(_cylinder(vertical))
    pressure = report.result.response.pressure
    response = cycle_model.response
    loaded = np.flatnonzero(pressure > 0.0)
    x = model.node_to_plane.coordinates[:, 0]
    opened = np.flatnonzero(pressure == 0.0)
    beside = [opened[np.argmin(np.where(x[opened] < x[loaded].min(), -x[opened], np.inf))]]
    beside.append(opened[np.argmin(np.where(x[opened] > x[loaded].max(), x[opened], np.inf))])
    offset = np.zeros_like(pressure)
    offset[beside] = -1.5 * response.gap[0, beside]
    resolved = _pressures_with_offset(model, stepper, before, step, offset)
    assert np.all(resolved[beside] > 0.0)  # they touch
    predicted, _, touching = surrogate.wear_rate(cycle_model, offset)
    assert set(np.flatnonzero(touching[0])) == set(beside)
    scale = np.max(resolved)
    assert np.max(np.abs(predicted - resolved)) <= within * scale
    linear = pressure + (response.dp_dgap[0][:, None] * response.moved[0]) @ offset
    assert np.max(np.abs(linear - resolved)) > 3 * np.max(np.abs(predicted - resolved))


def test_the_jacobian_of_the_wear_rate_is_its_finite_difference():
    """∂F̃/∂y by central differences at a profile where two nodes have entered the contact
    (no node changes its set over the difference): to 1e-6 of the largest entry."""
    model, _, _, _, report, cycle_model = _step_model(_cylinder("force"))
    response = cycle_model.response
    pressure = report.result.response.pressure
    opened = np.flatnonzero(pressure == 0.0)
    nearest = opened[np.argsort(response.gap[0, opened])[:2]]
    y = np.zeros_like(pressure)
    y[nearest] = -1.5 * response.gap[0, nearest]
    rate, jacobian, touching = surrogate.wear_rate(cycle_model, y)
    assert touching[0, nearest].all()
    h = 1e-6 * model.block.h_contact
    difference = np.empty_like(jacobian)
    for j in range(len(y)):
        step = np.zeros_like(y)
        step[j] = h
        plus = surrogate.wear_rate(cycle_model, y + step)[0]
        minus = surrogate.wear_rate(cycle_model, y - step)[0]
        difference[:, j] = (plus - minus) / (2 * h)
    assert np.max(np.abs(difference - jacobian)) <= 1e-6 * np.max(np.abs(jacobian))
    assert np.all(np.isfinite(rate))


def test_the_integrated_wear_of_a_linear_model_is_its_exponential():
    """Without entries F̃ is affine, F0 + A (y − y0): the integration's ROS2 steps give
    y0 + A⁻¹ (e^{hA} − I) F0 within their tolerance, however stiff A (here λ to −80)."""
    from scipy.linalg import expm

    a = np.array([[-80.0, 78.0], [78.0, -80.0]])
    f0 = np.array([1.0, 0.5])
    cycle = surrogate.CycleResponse(
        pressure=np.ones((1, 2)),
        gap=np.zeros((1, 2)),
        dp_dgap=np.full((1, 2), -1.0),
        moved=-a[None],  # G M = A with G = −1
        entering=np.zeros((1, 0), int),
        push=np.zeros((1, 2, 0)),
        scale=np.ones((1, 2)),
        penalty=np.array([1.0]),
    )
    model = surrogate.CycleModel(cycle, f0, np.zeros(2))
    h = 3.0
    exact = np.linalg.solve(a, (expm(h * a) - np.eye(2)) @ f0)
    for tolerance in (1e-4, 1e-7):
        y, steps = surrogate.integrate(model, np.zeros(2), h, tolerance)
        assert np.max(np.abs(y - exact)) <= 20 * tolerance
    assert steps > 1
