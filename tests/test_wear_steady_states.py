"""The steady states of wear, against their analytic forms: a punch clamped in rotation
wears until the wear it adds per cycle is the same at every contact node; it then only
approaches the counterface, and its pressure follows from the uniform wear rate."""

import numpy as np
import pytest
from example_loader import load_example

from fefric.contact.counterface import sample
from fefric.io.scene import scene_from_dict
from fefric.solve.march import initial_state, march
from fefric.solve.model import build_model
from fefric.solve.plan import scene_plan
from fefric.solve.stepping import StepSolver

pin = load_example("pin_on_disc_3d")


def _march(scene):
    """Run ``scene`` with the march's own functions: (model, the last state, the
    pressures of each step of the last computed cycle)."""
    model = build_model(scene)
    stepper = StepSolver(model, scene.solver, scene.contact, scene.wear_law)
    plan = scene_plan(scene, model.dim, model.block.h_contact)
    start = plan.start(initial_state(model, scene.contact, scene.wear_law))
    pressures = []
    for state, report, _ in march(model, stepper, plan, start):
        if state.cycles is not None and state.cycles.phase == 1:
            pressures = []
        pressures.append(report.result.response.pressure)
    return model, state, np.array(pressures)


def _radius(model):
    x = model.node_to_plane.coordinates
    return np.hypot(x[:, 0] - pin.CENTRE[0], x[:, 1] - pin.CENTRE[1])


def _continuous_steady_pressure(radius):
    """P / (r ∫ dA / r) over the unit face, the integral by the midpoint rule (1e-6)."""
    s = (np.arange(2000) + 0.5) / 2000
    x, y = np.meshgrid(s, s)
    integral = np.mean(1.0 / np.hypot(x - pin.CENTRE[0], y - pin.CENTRE[1]))
    return pin.FORCE / (radius * integral)


def test_pin_on_disc_steady_pressure_is_inverse_to_the_radius():
    """A clamped pin under a turning disc (isotropic Archard wear, a counterface that does
    not wear): at the steady state (the run stops itself there) each node wears γ p 2π r
    per turn, the same everywhere, so p_i = P / (r_i Σ_j A_j / r_j) at every node (to the
    steady tolerance) and p = P / (r ∫ dA / r) within 3 % away from the face's edge; the
    pressure has left its initial distribution (the edges carried the most)."""
    scene = scene_from_dict(pin.scene("small"))
    model, state, pressures = _march(scene)
    assert state.cycles.steady
    assert 10 < state.cycles.represented < scene.cycles.count
    pressure = pressures[-1]
    areas = model.node_to_plane.areas
    radius = _radius(model)
    discrete = pin.FORCE / (radius * np.sum(areas / radius))
    np.testing.assert_allclose(pressure, discrete, rtol=2 * scene.cycles.steady_tolerance)
    x = model.node_to_plane.coordinates
    inside = np.all((x[:, :2] > 1e-9) & (x[:, :2] < 1 - 1e-9), axis=1)
    continuous = _continuous_steady_pressure(radius)
    np.testing.assert_allclose(pressure[inside], continuous[inside], rtol=0.03)


def test_pin_on_disc_counterface_wears_its_share():
    """With counterface_fraction f the track's worn volume is f / (1 − f) times the pin's
    at every step (the two shares of the same wear, the track's deposited on its grid
    without loss), and the pin meets the track it wore: its gap offsets are its wear plus
    the track's depth under it."""
    fraction = 0.3
    d = pin.scene("small", gamma=0.02)
    d["wear"]["counterface_fraction"] = fraction
    d["cycles"] = {"first": 2, "count": 2}
    model, state, _ = _march(scene_from_dict(d))
    contact = state.contact
    spacing = model.block.h_contact
    pin_volume = float(contact.wear @ model.node_to_plane.areas)
    track_volume = float(np.sum(contact.counterface_depth)) * spacing**2
    assert track_volume == pytest.approx(fraction / (1 - fraction) * pin_volume, rel=1e-12)
    grid = (contact.counterface_keys, contact.counterface_depth)
    under = sample(grid, contact.tangential_position, spacing)
    np.testing.assert_allclose(contact.gap_offset, contact.wear + under, rtol=1e-12)
    # the track is a ring about the disc's axis: its depth at the pin's radius
    assert np.count_nonzero(contact.counterface_depth) > 4 * len(contact.wear)


def _punch(friction, q=1.0, count=20_000):
    """A 3D flat punch, dead-loaded and clamped in rotation, slid back and forth."""
    force, stroke = 0.01, 0.05
    hold = {"force": ["free", "free", -force]}
    return scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [5, 5, 2]},
            "material": {"E": 1.0, "nu": 0.3},
            "friction": friction,
            "wear": {"gamma": 0.05, "q": q},
            "load": [
                {"steps": 2, "displacement": [0.0, 0.0, "free"], **hold},
                {"steps": 3, "displacement": [stroke, 0.0, "free"], **hold},
                {"steps": 3, "displacement": [0.0, 0.0, "free"], **hold},
            ],
            "cycles": {"first": 2, "count": count, "tolerance": 1e-2, "until": "steady"},
        }
    )


def _first_cycle_pressures(scene):
    """The pressures of the steps of the first cycle (no wear yet to speak of)."""
    from dataclasses import replace

    first = replace(scene, cycles=replace(scene.cycles, count=1, tolerance=None, until="count"))
    return _march(first)[2]


@pytest.mark.parametrize(
    ("friction", "q"),
    [
        ({"limit": "coulomb", "mu": 0.3}, 1.0),
        (
            {
                "limit": "elliptic",
                "c1": 0.4,
                "c2": 0.2,
                "theta": 0.5,
                "potential": "elliptic",
                "p": 0.5,
            },
            2.0,
        ),
    ],
)
def test_reciprocating_punch_wears_to_a_uniform_mean_pressure(friction, q):
    """A flat punch slid back and forth: its edges carry the most at first; at the steady
    state the wear per cycle, γ Σ_strokes p |Δs| d̃(β)^q, is uniform, and since a stroke
    and its return have d̃(β + π) = d̃(β) (a centrally symmetric law, isotropic or
    anisotropic alike), the pressure averaged over the cycle is P/A at every node inside
    the face (within 3 %): the edge peaks have worn away. Anisotropy changes how fast,
    not where the wear goes."""
    scene = _punch(friction, q)
    first_pressures = _first_cycle_pressures(scene)
    model, state, pressures = _march(scene)
    assert state.cycles.steady and state.cycles.represented < scene.cycles.count
    mean_pressure = 0.01 / model.node_to_plane.areas.sum()  # P / A
    x = model.node_to_plane.coordinates
    inside = np.all((x[:, :2] > 1e-9) & (x[:, :2] < 1 - 1e-9), axis=1)
    mean = pressures.mean(axis=0)  # the last cycle's pressures, averaged over its steps
    np.testing.assert_allclose(mean[inside], mean_pressure, rtol=0.03)
    # at first the edges carried more than P / A and the inside less
    start = first_pressures.mean(axis=0)
    assert np.max(np.abs(start - mean_pressure)) > 3 * np.max(np.abs(mean - mean_pressure))
