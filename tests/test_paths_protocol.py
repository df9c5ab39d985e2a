"""The correction paths behind one protocol: built by name from the registry, each an
instance of CorrectionPath, each counting its work in the one statistics type."""

import importlib.util

import numpy as np
import pytest
from test_solve_paths import _dead_load_3d

from fefric.io.scene import scene_from_dict
from fefric.run import run_scene
from fefric.solve.model import build_model
from fefric.solve.paths import PATH_BUILDERS, PATHS, CorrectionPath, make_path
from fefric.solve.statistics import PathStatistics

KINDS = [k for k in PATH_BUILDERS if k != "iterative" or importlib.util.find_spec("pyamg")]


@pytest.mark.parametrize("kind", KINDS)
def test_every_registered_path_keeps_the_protocol_and_counts_its_corrections(tmp_path, kind):
    """Newton solves one correction per iteration: every path's statistics count as many
    solves as the run's Newton iterations (a dead load: two systems of load modes, one
    path each), and at least one factorization."""
    scene = scene_from_dict(_dead_load_3d())
    summary = run_scene(scene, tmp_path, solver=kind, write=False)
    assert len(summary.path_statistics) == 1  # the same modes in both segments
    total = sum(summary.path_statistics.values(), PathStatistics())
    assert total.solves == sum(summary.newton_iterations) > 0
    assert total.factorizations >= 1
    assert all(seconds >= 0.0 for seconds in total.seconds.values())
    model = build_model(scene, kind)
    path = model.system_for(scene.loads[0].modes).path
    assert isinstance(path, CorrectionPath) and path.name == kind
    assert path.statistics().solves == 0  # a new path has solved nothing


def test_an_unknown_path_names_the_registry():
    with pytest.raises(ValueError) as info:
        make_path("mumps", None, None, True)
    assert str(info.value) == f"solver.linear = 'mumps': must be one of {PATHS}"
    assert PATHS == ("auto", "condensed", "sparse", "full", "iterative")


def test_residual_evaluations_compute_no_tangent(tmp_path):
    """Newton linearizes the complementarity functions, so the contact responses of its
    residual evaluations (seen by the observer at every iterate) carry no return-map
    tangent; the run slides (the slip branch of the return map is taken)."""
    from test_solve_paths import _anisotropic_3d

    from fefric.contact import SLIP
    from fefric.solve.stepping import StepOptions

    responses = []
    options = StepOptions(observer=lambda iteration: responses.append(iteration.response))
    run_scene(scene_from_dict(_anisotropic_3d()), tmp_path, write=False, options=options)
    assert responses and any(np.any(r.status == SLIP) for r in responses)
    assert all(r.dT_dslip is None and r.dT_dgap is None for r in responses)
