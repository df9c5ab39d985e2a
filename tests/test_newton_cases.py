"""The contact Newton on the cases where Newton on the displacements alone crawled: every
step within 8 iterations, the converged result against the theory, and quadratic
convergence in the last iterations (fefric.solve.newton, fefric.contact.complementarity).

* Cattaneo–Mindlin: a half cylinder pressed by a dead load P and sheared by a dead load
  Q (augmented Lagrangian, Coulomb): Hertz's p0 and a after the press, the stick zone
  c = a √(1 − Q/μP) within a node spacing after the shear; also with a stick penalty of
  1e4 E/h (the case of 59 iterations in one step before).
* a 3D block going from stick to full slip in one large step, in 1 + 2 steps: the
  friction force of the point rule.
* a 3D 8×8×4 block pressed onto the plane in 3 steps: equilibrium, and no tangential
  resultant (the anisotropic law is centrosymmetric).
* stick penalties from 1e1 to 1e4 E/h on the shipped 3D scenes.
"""

import copy
import tomllib

import numpy as np
import pytest
from example_loader import EXAMPLES, load_example

from fefric.io.scene import DEFAULT_SCENE, scene_from_dict
from fefric.laws import point_rule
from fefric.run import run_scene
from fefric.solve.stepping import StepOptions

MAX_ITERATIONS = 8


def convergence_orders(histories, floor=1e-13):
    """Orders log(r₂/r₁)/log(r₁/r₀) of successive relative residuals in the last
    iterations of each solve (above rounding, below 1e-2)."""
    orders = []
    for history in histories:
        r = np.asarray(history)
        for r0, r1, r2 in zip(r[:-2], r[1:-1], r[2:], strict=True):
            if r2 > floor and r0 < 1e-2 and r1 < r0:
                orders.append(np.log(r2 / r1) / np.log(r1 / r0))
    return np.asarray(orders)


@pytest.mark.parametrize(
    ("size", "penalty", "q_ratio"),
    [("small", 100.0, 0.8), ("full", 100.0, 0.8), ("full", 1e4, 0.5)],
)
def test_cattaneo_mindlin(size, penalty, q_ratio, tmp_path, monkeypatch):
    example = load_example("cattaneo_mindlin_2d")
    if q_ratio != 0.8:  # the scene file's shear is 0.8 μP
        scene_dict = example.scene_dict

        def other_shear(size="small", penalty_tangential=None):
            d = scene_dict(size, penalty_tangential)
            d["load"][1]["force"][0] *= q_ratio / 0.8
            return d

        monkeypatch.setattr(example, "scene_dict", other_shear)
    r = example.main(size, out_dir=tmp_path, penalty_tangential=penalty)
    assert r["Q"] / (example.MU * r["P"]) == pytest.approx(q_ratio)
    assert r["newton_iterations"].max() <= MAX_ITERATIONS, r["newton_iterations"]
    assert r["p0_fe"] == pytest.approx(r["p0"], rel=0.03)
    assert r["a_fe"] == pytest.approx(r["a"], rel=0.03)
    assert r["c"] == pytest.approx(r["a"] * np.sqrt(1.0 - q_ratio))
    # c/a of the theory, with the contact half-width the mesh resolves
    c = r["a_fe"] * np.sqrt(1.0 - q_ratio)
    assert abs(r["c_fe"] - c) <= r["spacing"], (r["c_fe"], c, r["spacing"])
    slipping = r["status"] == 2
    assert slipping.any() and (r["status"] == 1).any()  # partial slip
    # where it slips, |q| = μ p
    np.testing.assert_allclose(np.abs(r["q"][slipping]), example.MU * r["p"][slipping], rtol=1e-8)
    # plane strain with Coulomb friction is piecewise linear: once the active set is
    # right the step is exact, faster than quadratic (r_last ≤ r_before²)
    for history in r["residual_histories"]:
        if len(history) >= 2:
            assert history[-1] <= max(history[-2] ** 2, 1e-13), history


def _block_scene(cells, loads):
    d = copy.deepcopy(DEFAULT_SCENE)
    d["mesh"]["cells"] = list(cells)
    d["load"] = loads
    return d


def test_stick_to_full_slip_in_one_step(tmp_path):
    """1 press + 2 slide steps of 0.025 each (20 elastic slip lengths): each slide step
    goes from the committed state to full slip; the friction force per normal force is
    the point rule's for the sliding direction once every node slips."""
    slide = [0.05, 0.02, -0.01]
    d = _block_scene(
        (16, 16, 8),
        [{"steps": 1, "displacement": [0.0, 0.0, -0.01]}, {"steps": 2, "displacement": slide}],
    )
    scene = scene_from_dict(d)
    summary = run_scene(scene, tmp_path, write=False)
    h = np.genfromtxt(tmp_path / "history.csv", delimiter=",", names=True)
    assert max(summary.newton_iterations) <= MAX_ITERATIONS, summary.newton_iterations
    last = h[-1]
    assert last["n_slip"] == last["n_contact"] > 250  # full slip
    beta = np.arctan2(slide[1], slide[0])
    e_beta = np.array([np.cos(beta), np.sin(beta)])
    e_perp = np.array([-np.sin(beta), np.cos(beta)])
    friction = -np.array([last["Ft1"], last["Ft2"]]) / last["Fn"]
    rule = point_rule(scene.law, beta)
    # the edges of the face slip a little off β (Poisson): a few per mille
    assert friction @ e_beta == pytest.approx(float(rule.t_n), abs=5e-3)
    assert friction @ e_perp == pytest.approx(float(rule.t_t), abs=5e-3)
    assert abs(float(rule.t_t)) > 0.01  # the force is not parallel to the slip
    orders = convergence_orders(summary.residual_histories[1:])
    assert len(orders) >= 1 and orders.min() > 1.8, orders


def test_press_of_a_block_in_three_steps(tmp_path):
    d = _block_scene((8, 8, 4), [{"steps": 3, "displacement": [0.0, 0.0, -0.01]}])
    summary = run_scene(scene_from_dict(d), tmp_path, write=False)
    assert max(summary.newton_iterations) <= MAX_ITERATIONS, summary.newton_iterations
    h = np.genfromtxt(tmp_path / "history.csv", delimiter=",", names=True)
    assert np.all(h["Fn"] > 0.0) and np.all(np.diff(h["Fn"]) > 0.0)
    assert np.all(h["n_slip"] > 0)  # the edges slip outwards: the test sees friction work
    # the law is centrosymmetric (T(β + π) = −T(β)) and the block symmetric: no net friction
    assert np.abs(np.stack([h["Ft1"], h["Ft2"]])).max() <= 1e-9 * h["Fn"].max()


@pytest.mark.parametrize("penalty", [1e1, 1e2, 1e3, 1e4])
@pytest.mark.parametrize("name", ["block_sliding_3d", "dead_load_3d", "block_sliding_2d"])
def test_stick_penalties_from_10_to_10000(name, penalty, tmp_path):
    """The iteration counts do not depend on the stick penalty (ρ scales with it)."""
    with open(EXAMPLES / "scenes" / f"{name}.toml", "rb") as f:
        d = tomllib.load(f)
    d.setdefault("contact", {})["penalty_tangential"] = penalty
    summary = run_scene(scene_from_dict(d), tmp_path, write=False)
    its = np.asarray(summary.newton_iterations)
    assert its.max() <= MAX_ITERATIONS and its.mean() <= 5.0, its


@pytest.mark.parametrize(("normal", "tangential"), [(1e3, 1e1), (1e1, 1e3), (1e4, 1e2)])
def test_normal_and_stick_penalties_far_apart(normal, tangential, tmp_path):
    """A stiff normal penalty with a soft stick penalty (and the reverse): each blend's
    weight scales with its own penalty, so that the pressure scaling the limit surface
    does not swing between iterates (with one weight for both, ε_N = 100 ε_T made a node
    at the edge of the contact zone cycle between open and closed: 33 iterations). The
    sliding force stays the rule's."""
    with open(EXAMPLES / "scenes" / "block_sliding_3d.toml", "rb") as f:
        d = tomllib.load(f)
    d["mesh"]["cells"] = [6, 6, 3]
    d["contact"].update(penalty_normal=normal, penalty_tangential=tangential)
    scene = scene_from_dict(d)
    summary = run_scene(scene, tmp_path, write=False)
    its = np.asarray(summary.newton_iterations)
    assert its.max() <= MAX_ITERATIONS and its.mean() <= 5.0, its
    last = np.genfromtxt(tmp_path / "history.csv", delimiter=",", names=True)[-1]
    beta = np.arctan2(0.02, 0.05)
    friction = -np.array([last["Ft1"], last["Ft2"]]) / last["Fn"]
    rule = point_rule(scene.law, beta)
    e_beta = np.array([np.cos(beta), np.sin(beta)])
    assert friction @ e_beta == pytest.approx(float(rule.t_n), abs=1e-2)


def test_strongly_curved_limit_surface(tmp_path):
    """A superellipse with n = 1.1 (the default scene's law otherwise): near its tips the
    slip direction turns fast with the force direction, and full Newton steps alternate
    between two iterates in some sliding steps; a shorter step (only when a full
    step changes no node's branch and lowers the residual by less than half) converges
    every step within 8 iterations."""
    d = copy.deepcopy(DEFAULT_SCENE)
    d["friction"] = {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 1.1}
    summary = run_scene(scene_from_dict(d), tmp_path / "backtracking", write=False)
    assert max(summary.newton_iterations) <= MAX_ITERATIONS, summary.newton_iterations

    full_steps = StepOptions(line_search=False)
    summary = run_scene(scene_from_dict(d), tmp_path / "full", write=False, options=full_steps)
    assert max(summary.newton_iterations) > 3 * MAX_ITERATIONS  # cycles, then step cuts
