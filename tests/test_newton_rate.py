"""Newton converges quadratically in steady sliding; the start of a step; the contact-set
search of a one-step Hertz press."""

import numpy as np
from test_fe_hertz import A_HERTZ, hertz_scene
from test_fe_support import MESHES

from fefric.io.scene import scene_from_dict
from fefric.run import run_scene
from fefric.solve.model import build_model
from fefric.solve.stepping import StepOptions


def test_sliding_steps_converge_quadratically(tmp_path):
    scene = scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [6, 6, 3]},
            "friction": {
                "limit": "elliptic",
                "c1": 0.4,
                "c2": 0.2,
                "theta": 0.5,
                "potential": "elliptic",
                "p": 0.5,
            },
            "solver": {"tolerance": 1e-13},
            "load": [
                {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
                {"steps": 8, "displacement": [0.06, 0.02, -0.01]},
            ],
        }
    )
    summary = run_scene(scene, tmp_path, write=False)
    orders = []
    for history in summary.residual_histories[4:]:  # steady sliding
        r = np.asarray(history)
        # order from three successive residuals, above rounding: log(r2/r1) / log(r1/r0)
        for r0, r1, r2 in zip(r[:-2], r[1:-1], r[2:], strict=True):
            if r2 > 1e-14 and r0 < 1e-1:
                orders.append(np.log(r2 / r1) / np.log(r1 / r0))
    assert len(orders) >= 5, "too few iterations in the asymptotic range"
    assert np.median(orders) > 1.8, orders  # quadratic: order 2


def _sliding_scene(steps):
    return scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [6, 6, 3]},
            "friction": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.5},
            "load": [
                {"steps": 2, "displacement": [0.0, 0.0, -0.01]},
                {"steps": steps, "displacement": [0.06, 0.02, -0.01]},
            ],
        }
    )


def test_extrapolated_start_of_steady_sliding(tmp_path):
    """In steady sliding the displacement grows by the same increment every step, so the
    linear extrapolation of the last increment starts Newton near the solution: the
    first residual drops by orders of magnitude against the start from the last
    solution, and the converged steps are the same."""
    scene = _sliding_scene(8)
    with_trend = run_scene(scene, tmp_path / "trend", write=False)
    plain_start = StepOptions(extrapolate=False)
    without = run_scene(scene, tmp_path / "plain", write=False, options=plain_start)
    first = [h[0] for h in with_trend.residual_histories[6:]]
    plain = [h[0] for h in without.residual_histories[6:]]
    # the sliding transient dies out: the extrapolation gets better step by step
    assert np.all(np.diff(first) < 0.0), first
    assert max(first[-2:]) < 1e-2 * min(plain), (first, plain)
    # pressing with every node in stick is linear: the extrapolated second press step is
    # the solution itself, to rounding (no Newton iteration), unlike the plain start
    assert with_trend.newton_iterations[1] == 0 < without.newton_iterations[1]
    assert with_trend.residual_histories[1][0] < 1e-12
    assert sum(with_trend.newton_iterations[6:]) < sum(without.newton_iterations[6:])


def test_extrapolated_start_of_steady_wear_steps(tmp_path):
    """The trend leaves out the accommodation of the wear increment its step started
    from, and each start adds its own (``_predict``). Counting it twice would press every
    node in by one wear increment (a first residual near 1e-4, two Newton iterations per
    step); leaving the shift out would extrapolate the last wear increment instead of the
    current one. Steady wear steps start within 1e-5 and take at most one iteration, and
    the worn state is that of starting every step from the last solution."""
    d = {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": [5, 5, 3]},
        "friction": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "theta": 0.5},
        "wear": {"gamma": 0.01, "q": 2.0},
        "load": [
            {"steps": 3, "displacement": [0.0, 0.0, -0.01]},
            {"steps": 30, "displacement": [0.06, 0.03, -0.01]},
        ],
    }
    trend = run_scene(scene_from_dict(d), tmp_path / "trend", write=False)
    first = [h[0] for h in trend.residual_histories[-10:]]
    assert max(first) < 1e-5, first
    assert max(trend.newton_iterations[-10:]) <= 1
    plain_start = StepOptions(extrapolate=False)
    plain = run_scene(scene_from_dict(d), tmp_path / "plain", write=False, options=plain_start)
    assert sum(plain.newton_iterations[-10:]) > 10
    volumes = []
    for folder in ("trend", "plain"):
        rows = np.genfromtxt(tmp_path / folder / "history.csv", delimiter=",", names=True)
        volumes.append(rows["wear_volume"])
    np.testing.assert_allclose(volumes[0], volumes[1], rtol=1e-9)


def test_moving_wear_patch_and_reversals_keep_newton_short(tmp_path):
    """The reciprocating cylinder wears a different patch every step (the start takes
    the current wear increment, not the extrapolation of the last one) and reverses its
    slip at every stroke: at most 8 Newton iterations per step, 5 on average."""
    from example_loader import load_example

    scene = scene_from_dict(load_example("wear_cylinder_2d").scene("small"))
    summary = run_scene(scene, tmp_path, write=False)
    its = np.asarray(summary.newton_iterations)
    assert its.max() <= 8 and its.mean() <= 5.0, its


def test_one_step_hertz_press_halves_the_excess_width_per_iteration(tmp_path):
    """The contact-set search of a one-step Hertz press (BENCHMARKS.md, set_search.py):
    on a strip of half-width b > a the Hertz pressure is ∝ (a² + b² − 2x²)/√(b² − x²),
    zero at x² = (a² + b²)/2, so each iteration that opens the nodes that pull halves
    b² − a²; a search that cut its steps (as an exact line search does) would not."""
    a = A_HERTZ
    statuses = []

    def recording(iteration):
        statuses.append(iteration.response.status.copy())

    d = hertz_scene(str(MESHES / "half_cylinder_2d.msh"))
    d["load"][0]["steps"] = 1
    scene = scene_from_dict(d)
    run_scene(scene, tmp_path, write=False, options=StepOptions(observer=recording))
    block = build_model(scene).block
    x = np.abs(block.points[block.contact_nodes, 0])
    widths = np.array([x[status != 0].max() for status in statuses[1:]])
    spacing = np.diff(np.unique(x))[np.searchsorted(np.unique(x), a)]  # node spacing at a
    excess = widths**2 / a**2 - 1.0
    outside = excess[excess > 4.0 * spacing / a]  # more than two nodes beyond a
    assert len(outside) >= 4, excess
    ratios = outside[1:] / outside[:-1]
    np.testing.assert_allclose(ratios, 0.5, atol=0.07, err_msg=str(excess))
    assert abs(widths[-1] - a) < spacing  # the Hertz width, to a node
