"""Newton's stopping rule and the tolerance of its inexact corrections (newton.py), at
single points, and their effect on a run."""

import pytest

from fefric.io.scene import scene_from_dict
from fefric.run import run_scene
from fefric.solve.newton import START_MARGIN, converged, linear_rtol

TOL = 1e-10


def _stops(it, rel):
    """Does Newton stop, converged, at iteration ``it`` with relative residual ``rel``?"""
    return converged([rel], it, TOL)


@pytest.mark.parametrize("factor", [0.5, 0.05])
def test_a_start_needs_a_margin_an_iterate_does_not(factor):
    """Within the tolerance but not within the margin: converged after an iteration, not
    as a start (a start accepted there would pass its error on to the extrapolation)."""
    assert factor * TOL > START_MARGIN * TOL
    assert not _stops(0, factor * TOL)
    assert _stops(1, factor * TOL)
    assert _stops(0, 0.5 * START_MARGIN * TOL)
    assert not _stops(1, 2.0 * TOL)


def test_correction_tolerance_follows_the_distance_to_convergence():
    """Far from the solution the corrections are solved to the floor (a direct solve to
    rounding); near it to 1e-4 of the tolerance on the residual's relative scale; never
    looser than the ceiling."""
    assert linear_rtol(0.2, TOL) == 1e-12  # far
    near = 2e-10  # relative residual
    assert linear_rtol(near, TOL) * near == pytest.approx(1e-4 * TOL)
    assert linear_rtol(2e-15, TOL) == 1e-2
    assert linear_rtol(0.0, TOL) == 1e-2


def test_accepted_starts_lie_within_the_margin(tmp_path):
    """Pressing in stick is linear: the extrapolated start of a press step is the
    solution to rounding and is accepted (0 iterations); every step that took no
    iteration ends within the margin, every other within the tolerance."""
    scene = scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [4, 4, 2]},
            "friction": {"limit": "coulomb", "mu": 0.5},
            "load": [{"steps": 6, "displacement": [0.0, 0.0, -0.01]}],
        }
    )
    summary = run_scene(scene, tmp_path, write=False)
    assert 0 in summary.newton_iterations[1:]
    for its, history in zip(summary.newton_iterations, summary.residual_histories, strict=True):
        assert history[-1] <= (TOL if its else START_MARGIN * TOL)
