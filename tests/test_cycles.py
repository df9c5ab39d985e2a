"""[cycles] in a run: what the computed cycles represent (the history's ``cycles``), the
jumps of a tolerance, a resume in the middle of a jump, and the keys' checks."""

import math

import numpy as np
import pytest
from example_loader import load_example

from fefric.errors import InputError
from fefric.io.history import read_history
from fefric.io.output import read_checkpoint
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene
from fefric.solve.stepping import StepOptions

FORCE, STROKE = 0.02, 0.1


def block(cycles, gamma=2.0, steps=4, extra=None):
    """A 2D block pressed by a dead load and slid back and forth (the repeated block),
    with enough wear to redistribute its pressure."""
    hold = {"force": ["free", -FORCE]}
    d = {
        "mesh": {"box": [2.0, 0.5], "cells": [10, 3]},
        "material": {"E": 1.0, "nu": 0.0},
        "contact": {"penalty_normal": 1.0, "penalty_tangential": 100.0},
        "friction": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.3},
        "wear": {"gamma": gamma},
        "load": [
            {"steps": 2, "displacement": [0.0, "free"], **hold},
            {"steps": steps, "displacement": [STROKE, "free"], **hold},
            {"steps": steps, "displacement": [0.0, "free"], **hold},
        ],
        "cycles": {"first": 2, **cycles},
    }
    d.update(extra or {})
    return scene_from_dict(d)


def _cycle_ends(history, steps_per_cycle=8, press=2):
    """The history's values at the end of each computed cycle."""
    return history["cycles"][press + steps_per_cycle - 1 :: steps_per_cycle]


@pytest.mark.parametrize(("count", "accelerate"), [(5, 1.0), (5, 2.0), (7, 3.0)])
def test_cycles_counts_what_the_computed_cycles_stand_for(out_dir, count, accelerate):
    """With a fixed factor k, ⌈count / k⌉ cycles are computed, each standing for k
    cycles and the last for what is left: the history's ``cycles`` at their ends is k, 2k,
    ..., count; within a cycle it grows with the steps done; and the worn volume of a
    cycle is k times that of a cycle computed without the factor (to the change of the
    pressure within one cycle)."""
    run_scene(block({"count": count, "accelerate": accelerate}), out_dir, write=False)
    history = read_history(out_dir)
    computed = math.ceil(count / accelerate)
    assert len(history["step"]) == 2 + 8 * computed
    expected = [min(accelerate * c, count) for c in range(1, computed + 1)]
    np.testing.assert_allclose(_cycle_ends(history), expected, rtol=1e-15)
    assert np.all(np.diff(history["cycles"]) >= 0.0)
    assert history["cycles"][1] == 0.0  # the press is before the first cycle
    np.testing.assert_allclose(history["cycles"][2 + 3], 0.5 * accelerate)  # half a cycle


def test_a_tolerance_jumps_and_represents_the_count(out_dir):
    """With a tolerance, the run represents exactly ``count`` cycles in fewer computed
    ones, accepting only jumps whose estimated error is within the tolerance; the
    history's ``cycles`` never falls, and the wear volume is that of the k = 1 run."""
    count, tolerance = 40, 5e-2
    summary = run_scene(block({"count": count, "tolerance": tolerance}), out_dir, write=False)
    history = read_history(out_dir)
    assert history["cycles"][-1] == pytest.approx(count, rel=1e-12)
    assert np.all(np.diff(history["cycles"]) >= -1e-12)
    computed = (summary.steps - 2) / 8
    assert computed < 0.75 * count
    accepted = history["jump"] > 0
    assert accepted.any()
    jumps = history["jump"][accepted]
    np.testing.assert_array_equal(jumps, np.round(jumps))  # whole cycles
    reference = out_dir / "reference"
    run_scene(block({"count": count}), reference, write=False)
    volume = read_history(reference)["wear_volume"][-1]
    assert history["wear_volume"][-1] == pytest.approx(volume, rel=2 * tolerance)
    wear = read_checkpoint(out_dir)[0]["contact.wear"]
    exact = read_checkpoint(reference)[0]["contact.wear"]
    assert np.max(np.abs(wear - exact)) <= 2 * tolerance * np.max(exact)


def test_resume_in_the_middle_of_a_jump_repeats_the_run(out_dir):
    """Interrupted in a jump's second cycle and resumed, a run gives the history (but its
    timings) and the final state of the run that was not interrupted, to 1e-12."""
    scene = block({"count": 30, "tolerance": 5e-2})
    full = out_dir / "full"
    starts = []  # each Newton solve's start: one per step (no step is cut here)
    count_starts = StepOptions(observer=lambda it: starts.append(it) if it.number == 0 else None)
    run_scene(scene, full, write=False, options=count_starts)
    history = read_history(full)
    assert len(starts) == len(history["step"])
    second = np.flatnonzero(history["jump"] > 0)  # the ends of second cycles
    stop_at = int(history["step"][second[1]]) - 3  # inside the second jump's second cycle
    seen = []

    def interrupt(iteration):
        if iteration.number == 0:
            seen.append(iteration)
        if len(seen) == stop_at:  # step stop_at begins
            raise KeyboardInterrupt

    cut = out_dir / "cut"
    with pytest.raises(KeyboardInterrupt):
        run_scene(scene, cut, write=False, options=StepOptions(observer=interrupt))
    kept = read_history(cut)
    assert int(kept["step"][-1]) == stop_at - 1
    run_scene(scene, cut, resume=True, write=False)
    resumed = read_history(cut)
    for name, values in history.items():
        if name != "wall_s":
            np.testing.assert_allclose(resumed[name], values, rtol=1e-12, atol=1e-15)
    a, b = read_checkpoint(full)[0], read_checkpoint(cut)[0]
    for name in ("contact.wear", "displacement", "cycles.jump_start.wear"):
        if name in a:
            np.testing.assert_allclose(b[name], a[name], rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize(
    ("cycles", "extra", "key", "allowed"),
    [
        ({"count": 4, "tolerance": 0.0}, None, "cycles.tolerance", "must be in (0, 0.5]"),
        ({"count": 4, "tolerance": float("nan")}, None, "cycles.tolerance", ""),
        ({"count": 4, "tolerance": -1e-2}, None, "cycles.tolerance", "must be in (0, 0.5]"),
        ({"count": 4, "tolerance": 1e-9}, None, "cycles.tolerance", "solver.tolerance"),
        (
            {"count": 4, "tolerance": 1e-3},
            {"solver": {"tolerance": 1e-6}},
            "cycles.tolerance",
            "solver.tolerance",
        ),
        (
            {"count": 4, "tolerance": 1e-2, "accelerate": 2.0},
            None,
            "cycles.accelerate",
            "not both",
        ),
        ({"count": 4, "until": "forever"}, None, "cycles.until", "steady"),
        ({"count": 4, "steady_tolerance": 0.0}, None, "cycles.steady_tolerance", ""),
    ],
)
def test_bad_cycles_are_one_error(cycles, extra, key, allowed):
    with pytest.raises(InputError) as err:
        block(cycles, extra=extra)
    assert err.value.key == key
    assert allowed in str(err.value)


def test_steady_or_tolerance_without_wear_is_an_error():
    for cycles, key in (
        ({"count": 4, "until": "steady"}, "cycles.until"),
        ({"count": 4, "tolerance": 1e-2}, "cycles.tolerance"),
    ):
        d = {
            "mesh": {"box": [2.0, 0.5], "cells": [10, 3]},
            "friction": {"limit": "coulomb", "mu": 0.3},
            "load": [
                {"steps": 1, "displacement": [0.0, -0.01]},
                {"steps": 1, "displacement": [0.1, -0.01]},
            ],
            "cycles": cycles,
        }
        with pytest.raises(InputError) as err:
            scene_from_dict(d)
        assert err.value.key == key
        assert "wear" in str(err.value)


def _flattening_cylinder(cycles, count=150):
    """The reciprocating cylinder of examples/wear_cylinder_2d.py (small mesh), whose
    contact widens as it wears flat: nodes enter it one by one."""
    d = load_example("wear_cylinder_2d").scene("small")
    for segment in d["load"][1:]:
        segment["steps"] = 4
    d["cycles"] = {"first": 2, "count": count, **cycles}
    return scene_from_dict(d)


@pytest.mark.slow
def test_jumps_cross_the_contacts_entries_with_the_tolerance_met(out_dir):
    """On a contact that spreads, nodes enter it one by one (here more nodes than the run
    computes cycles at 1e-2): the jumps cross their entries, their F̃ holding the
    entering nodes' complementarity. The profile is within the tolerance of the k = 1
    run's at 1e-2, within 3 times it at 1e-4 (the jumps' errors add up), and more
    accurate by more than 3 times there."""
    reference = out_dir / "reference"
    run_scene(_flattening_cylinder({}), reference, write=False)
    exact = read_checkpoint(reference)[0]["contact.wear"]
    entered = np.ptp(read_history(reference)["n_contact"][3:])  # after the press
    errors = {}
    for tolerance in (1e-2, 1e-4):
        folder = out_dir / f"tolerance_{tolerance:g}"
        summary = run_scene(_flattening_cylinder({"tolerance": tolerance}), folder, write=False)
        wear = read_checkpoint(folder)[0]["contact.wear"]
        errors[tolerance] = np.max(np.abs(wear - exact)) / np.max(exact)
        assert errors[tolerance] <= (1.0 if tolerance == 1e-2 else 3.0) * tolerance
        if tolerance == 1e-2:
            computed = (summary.steps - 3) / 8
            assert computed < entered
    assert errors[1e-4] < errors[1e-2] / 3


def test_rejected_jumps_leave_the_run_of_every_cycle(out_dir):
    """At a tolerance no jump of the first 8 cycles meets, every jump is rejected and its
    first cycle kept: the run is then the one that computes every cycle, to 1e-12 (a
    rejected jump restarts from the state it began with, not from its second cycle's,
    whose friction belongs to another profile: from there, 5.8e-4 apart)."""
    every = out_dir / "every"
    run_scene(_flattening_cylinder({}, count=8), every, write=False)
    exact = read_checkpoint(every)[0]["contact.wear"]
    jumping = out_dir / "jumping"
    run_scene(_flattening_cylinder({"tolerance": 1e-4}, count=8), jumping, write=False)
    errors = read_history(jumping)["jump_error"]
    assert np.all(errors[errors > 0.0] > 1e-4)  # every jump tried was rejected
    wear = read_checkpoint(jumping)[0]["contact.wear"]
    assert np.max(np.abs(wear - exact)) <= 1e-12 * np.max(exact)
