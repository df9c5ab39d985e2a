"""The pressure sensitivity ∂p/∂o of a converged step (the Jacobian of the wear per cycle)
against finite differences of re-solved steps, and its invariants."""

from dataclasses import replace

import numpy as np
import pytest

from fefric.io.scene import scene_from_dict
from fefric.solve.march import advance, initial_state
from fefric.solve.model import build_model
from fefric.solve.plan import scene_plan
from fefric.solve.stepping import StepSolver
from fefric.solve.wear_sensitivity import step_response

FORCE = 0.02


def _scene(vertical, linear="auto"):
    """A 2D block pressed (dead load, or held) and slid: the pressures are uneven."""
    hold = {"force": ["free", -FORCE]} if vertical == "force" else {}
    y = "free" if vertical == "force" else -0.004
    d = {
        "mesh": {"box": [2.0, 0.5], "cells": [12, 4]},
        "material": {"E": 1.0, "nu": 0.3},
        "contact": {"penalty_normal": 10.0, "penalty_tangential": 100.0},
        "wear": {"gamma": 1e-3},
        "solver": {"linear": linear},
        "load": [
            {"steps": 2, "displacement": [0.0, y], **hold},
            {"steps": 2, "displacement": [0.05, y], **hold},
        ],
    }
    d["friction"] = {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.3}
    return scene_from_dict(d)


def pressure_sensitivity(model, stepper, step, start, result):
    """S = G M of the step's response (the rows of the wear Jacobian A before Δw/p)."""
    response = step_response(model, stepper, step, start, result, np.zeros(len(start.wear)))
    return response.dp_dgap[:, None] * response.moved


def _solved(scene):
    """(model, stepper, the state before the last step, the step, its report)."""
    model = build_model(scene)
    stepper = StepSolver(model, scene.solver, scene.contact, scene.wear_law)
    plan = scene_plan(scene, model.dim)
    state = plan.start(initial_state(model, scene.contact, scene.wear_law))
    while True:
        step = plan.next_step(state)
        after, report = advance(model, stepper, state, step)
        if plan.next_step(after) is None:
            return model, stepper, state, step, report
        state = after


def _pressures_with_offset(model, stepper, before, step, offset):
    contact = replace(
        before.contact,
        gap_offset=before.contact.gap_offset + offset,
        offset_increment=np.zeros_like(offset),
    )
    _, report = advance(model, stepper, replace(before, contact=contact), step)
    return report.result.response.pressure


@pytest.mark.parametrize(
    ("vertical", "linear"),
    [("force", "condensed"), ("displacement", "condensed"), ("force", "sparse")],
)
def test_sensitivity_is_the_derivative_of_the_pressures(vertical, linear):
    """S[:, j] = ∂p/∂o_j, by central differences of the re-solved step (no node changes
    status over the difference), to 1e-5 of the column, on the condensed path (a dense
    J on the contact DOFs) and the sparse one (J on all DOFs)."""
    model, stepper, before, step, report = _solved(_scene(vertical, linear=linear))
    result = report.result
    sensitivity = pressure_sensitivity(model, stepper, step, result.start, result)
    pressure = result.response.pressure
    loaded = np.flatnonzero(pressure > 1e-3 * pressure.max())
    delta = 1e-7 * model.block.h_contact
    for j in loaded[[0, len(loaded) // 2, -1]]:
        offset = np.zeros(len(pressure))
        offset[j] = delta
        plus = _pressures_with_offset(model, stepper, before, step, offset)
        minus = _pressures_with_offset(model, stepper, before, step, -offset)
        difference = (plus - minus) / (2 * delta)
        scale = np.max(np.abs(sensitivity[:, j]))
        assert np.max(np.abs(difference - sensitivity[:, j])) <= 1e-5 * scale
        assert sensitivity[j, j] < 0.0  # a node worn deeper carries less


def test_a_uniform_offset_moves_a_dead_loaded_block_only():
    """Under a dead load the total force is fixed: Σ A_i δp_i = 0 for any offset (the
    columns of A S sum to zero), and a uniform offset changes no pressure (S 1 = 0); a
    held block is unloaded by it (S 1 < 0 where it carries load)."""
    model, stepper, _, step, report = _solved(_scene("force"))
    result = report.result
    sensitivity = pressure_sensitivity(model, stepper, step, result.start, result)
    areas = model.node_to_plane.areas
    scale = np.max(np.abs(sensitivity))
    assert np.max(np.abs(areas @ sensitivity)) <= 1e-8 * scale * areas.max()
    assert np.max(np.abs(sensitivity.sum(axis=1))) <= 1e-8 * scale
    model, stepper, _, step, report = _solved(_scene("displacement"))
    result = report.result
    held = pressure_sensitivity(model, stepper, step, result.start, result)
    loaded = result.response.pressure > 0
    assert np.all(held.sum(axis=1)[loaded] < 0.0)
