"""Wear over many steps: linear growth, convergence in the step size, stability of the
explicit update, cycle jumping, and a scene without wear.

The 2D block [0, 2] × [0, 0.5] (ν = 0) is pressed by a dead load and slid with a finite
friction: the frictional moment makes the pressure non-uniform, the wear redistributes
it (towards uniform, where the wear rate is the same everywhere), so the wear profile
depends on how the explicit update is integrated.
"""

import csv
from pathlib import Path

import numpy as np
import pytest

from fefric.io.output import read_checkpoint, read_series
from fefric.io.scene import scene_from_dict
from fefric.laws import point_rule
from fefric.run import run_scene

FRICTION = {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.3}
FORCE = 0.02  # per unit thickness on a length of 2: mean pressure 0.01


def block_2d(
    gamma,
    steps,
    stroke,
    cells=(20, 5),
    cycles=None,
    back=False,
    solver=None,
    wear=True,
    penalty=10.0,
):
    """Press (2 steps), slide by ``stroke`` in ``steps`` steps (and back, if asked).

    The normal penalty (units of E/h) is kept soft enough that a step's wear stays
    below the normal approach p/ε_N: with a stiffer one the whole face lifts off the
    plane under the dead load after a wear step, and Newton then fails (reported).
    """
    load = [
        {"steps": 2, "displacement": [0.0, "free"], "force": ["free", -FORCE]},
        {"steps": steps, "displacement": [stroke, "free"], "force": ["free", -FORCE]},
    ]
    if back:
        load.append({"steps": steps, "displacement": [0.0, "free"], "force": ["free", -FORCE]})
    d = {
        "mesh": {"box": [2.0, 0.5], "cells": list(cells)},
        "material": {"E": 1.0, "nu": 0.0},
        "contact": {"penalty_normal": penalty, "penalty_tangential": 100.0},
        "friction": FRICTION,
        "load": load,
    }
    if wear:
        d["wear"] = {"gamma": gamma, "q": 1.0}
    if cycles is not None:
        d["cycles"] = dict(zip(("count", "first", "accelerate"), cycles, strict=True))
    if solver is not None:
        d["solver"] = solver
    return scene_from_dict(d)


def final_wear(scene, folder):
    run_scene(scene, folder, write=False)
    return read_checkpoint(folder)[0]["contact.wear"]


def series(folder, name):
    """A point-data field of every written step, (steps, nodes)."""
    return np.array([m.point_data[name] for _, m in read_series(folder)])


def test_wear_depth_grows_linearly_with_sliding_distance(out_dir):
    """Steady sliding with a tiny γ: each node's w(s) is a straight line in s, of slope
    γ p_i d̃(0) with p_i that node's (steady) pressure."""
    gamma, steps, stroke = 1e-6, 16, 0.32
    scene = block_2d(gamma, steps, stroke, cells=(10, 3))
    run_scene(scene, out_dir, write=True)
    wear, pressure = series(out_dir, "wear_depth"), series(out_dir, "contact_pressure")
    contact = np.flatnonzero(pressure[-1] > 0.0)
    assert contact.size == 11
    distance = stroke * np.arange(1, steps + 1) / steps
    steady = slice(6, None)  # after the tangential load has built up
    w = wear[2:, contact]  # the sliding steps
    slope, offset = np.polyfit(distance[steady], w[steady], 1)
    fitted = np.outer(distance[steady], slope) + offset
    assert np.max(np.abs(fitted - w[steady])) < 1e-6 * np.max(w)
    expected = gamma * pressure[-1, contact] * point_rule(scene.law, [0.0]).d[0]
    np.testing.assert_allclose(slope, expected, rtol=1e-5)
    # and it is not a constant: the frictional moment tilts the pressure
    assert np.ptp(slope) > 0.1 * np.mean(slope)


def test_wear_profile_converges_first_order_in_the_steps_per_cycle(out_dir):
    """Error of the profile vs a run with 256 steps: order ≥ 0.9 (explicit update)."""
    gamma, stroke = 0.5, 0.2
    reference = final_wear(block_2d(gamma, 256, stroke), out_dir / "ref")
    counts = np.array([8, 16, 32])
    errors = []
    for n in counts:
        wear = final_wear(block_2d(gamma, int(n), stroke), out_dir / f"n{n}")
        errors.append(np.max(np.abs(wear - reference)) / np.max(reference))
    order = -np.polyfit(np.log(counts), np.log(errors), 1)[0]
    assert order >= 0.9, (errors, order)
    assert errors[-1] < 2e-3
    # the wear did redistribute the pressure: the profile is far from γ p₀ s d̃
    assert np.ptp(reference) > 0.5 * np.max(reference)


def pressure_jumps(folder):
    """max over the contact nodes of |p_{n+1} − p_n|, per step (the press steps left out)."""
    pressure = series(folder, "contact_pressure")[2:]
    return np.max(np.abs(np.diff(pressure, axis=0)), axis=1)


def growth(jumps, start=10):
    """Largest step-to-step pressure change after the first ``start`` sliding steps,
    relative to the largest during them (the slide's onset): > 1 means it grew."""
    return jumps[start:].max() / jumps[:start].max()


def test_thousand_wear_steps_show_no_growing_pressure_oscillation(out_dir):
    """1,000 steps (tiny mesh, Δw k/p ≈ 0.15 per step): the step-to-step pressure change
    never exceeds that of the slide's onset and decays to rounding; the worn-in pressure
    is uniform. A control with γ 15× larger and the increment limit lifted shows what a
    growing oscillation looks like (the block rocks from corner to corner), so the
    measure can fail."""
    # Newton tolerance 1e-13: the decay is followed far below the default 1e-10 (a step
    # that starts within the tolerance is accepted as it is, so the pressure changes
    # level off where the tolerance sets them)
    stable = block_2d(200.0, 1000, 1.0, cells=(8, 2), penalty=1.0, solver={"tolerance": 1e-13})
    run_scene(stable, out_dir / "stable", write=True)
    jumps = pressure_jumps(out_dir / "stable")
    assert jumps.size == 999
    assert growth(jumps) <= 1.0
    pressure = series(out_dir / "stable", "contact_pressure")[-1]
    windows = jumps.reshape(-1, 111).max(axis=1)
    # down to the floor of the Newton tolerance: the late windows do not grow beyond it
    assert np.all(np.diff(windows) <= 1e-10 * pressure.max())
    assert jumps[-100:].max() < 1e-9 * jumps[:100].max()
    loaded = pressure[pressure > 0]
    assert np.ptp(loaded) < 1e-9 * loaded.mean()  # worn in: uniform pressure
    control = block_2d(
        3000.0, 100, 0.1, cells=(8, 2), penalty=1.0, solver={"max_wear_increment": 1e6}
    )
    run_scene(control, out_dir / "unstable", write=True)
    unstable = pressure_jumps(out_dir / "unstable")
    assert growth(unstable) > 2.0
    assert unstable[-20:].min() > 0.1 * jumps[:10].max()  # and it does not die out


def history_volume(folder):
    with open(Path(folder) / "history.csv", newline="") as f:
        return np.array([float(r["wear_volume"]) for r in csv.DictReader(f)])


def test_cycle_jumping_error_is_bounded_and_grows_with_k(out_dir):
    """8 cycles computed vs 8/k cycles computed with ``accelerate = k`` (count = 8: the
    cycles represented).

    Where the pressure redistributes (γ = 2) the profile changes by a measured error
    that grows with k and stays bounded (k = 2: ~0.7 %, k = 4: ~2 %). In the linear
    regime (γ tiny) jumping does exactly what it says: the worn volume is k times that
    of the computed cycles, V_k = k Σ_{c ≤ 8/k} V_c, V_c the cycles of the full run. (It
    is not 8 V_steady: the first cycle starts from stick and wears less, and jumping
    multiplies that transient by k too.)
    """
    args = {"steps": 5, "stroke": 0.1, "cells": (10, 3), "back": True, "penalty": 1.0}
    steps_per_cycle = 10
    errors = {}
    for gamma in (2.0, 1e-6):
        folder = out_dir / f"g{gamma}k1"
        reference = final_wear(block_2d(gamma, cycles=(8, 2, 1.0), **args), folder)
        volume = history_volume(folder)
        per_cycle = np.diff(volume[1::steps_per_cycle])
        assert per_cycle.size == 8
        for k in (2, 4):
            scene = block_2d(gamma, cycles=(8, 2, float(k)), **args)
            folder = out_dir / f"g{gamma}k{k}"
            wear = final_wear(scene, folder)
            errors[gamma, k] = np.max(np.abs(wear - reference)) / np.max(reference)
            if gamma < 1e-3:
                jumped = history_volume(folder)[-1]
                assert jumped == pytest.approx(k * per_cycle[: 8 // k].sum(), rel=1e-6)
    assert 1e-3 < errors[2.0, 2] < errors[2.0, 4] < 0.05, errors
    assert errors[1e-6, 2] < errors[1e-6, 4] < 0.05, errors


def test_no_wear_table_means_no_wear_output(out_dir):
    run_scene(block_2d(0.0, 3, 0.05, cells=(4, 2), wear=False), out_dir, write=True)
    with open(out_dir / "history.csv", newline="") as f:
        header = next(csv.reader(f))
    for column in ("wear_volume", "max_wear_depth"):
        assert column not in header
    assert "dissipated_energy" in header  # a column of every scene with friction
    for _, mesh in read_series(out_dir):
        assert "wear_depth" not in mesh.point_data
        assert "contact_pressure" in mesh.point_data
    arrays, meta = read_checkpoint(out_dir)
    assert "contact.wear" not in arrays and "contact.gap_offset" not in arrays
    assert not (out_dir / "counterface").exists()
    # the same scene with γ = 0 has the columns and zero wear
    run_scene(block_2d(0.0, 3, 0.05, cells=(4, 2)), out_dir / "zero", write=True)
    with open(out_dir / "zero" / "history.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert float(rows[-1]["wear_volume"]) == 0.0
    assert float(rows[-1]["dissipated_energy"]) > 0.0
