"""The contact laws as complementarity functions (fefric.contact.complementarity), at
single points: the same solutions for every ρ, the penalty law's forces and tangent at
ρ = 1, a consistent linearization (finite differences) at every ρ, and the damping of a
slip reversal that is its purpose."""

import numpy as np
import pytest
from law_tables import LAW_TABLES

from fefric.contact.complementarity import NodalTractions, linearize
from fefric.contact.nodes import ContactState, NodeToPlane
from fefric.contact.plane import RigidPlane
from fefric.contact.return_map import SLIP, STICK, friction_response
from fefric.laws import law_from_table

EPS_N, EPS_T = 1e3, 5e2
NAMES = list(LAW_TABLES)


def make_law(name, theta=0.7):
    return law_from_table({**LAW_TABLES[name], "theta": theta})


def complementarity(p_trial, t_trial, p, t, rho, law, rho_normal=None):
    """(C_n, C_T) of the module docstring, straight from their definitions (ρ_T = ``rho``,
    ρ_N = ``rho_normal``, default the same)."""
    rho_n = rho if rho_normal is None else rho_normal
    blend = (1.0 - rho_n) * p + rho_n * p_trial
    q = np.maximum(blend, 0.0)
    b = (1.0 - rho)[:, None] * t + rho[:, None] * t_trial
    projected = friction_response(b, q, blend >= 0.0, law)[0]
    return p - q, t - projected


def nodes(law, dim, nc=40, seed=0, velocity=None, augmented=False):
    """Contact nodes on an inclined (moving) plane, a committed state with tractions, and
    displacements that make about a third open, a third stick, a third slip."""
    normal = np.array([0.3, -0.2, 1.0])[:dim] if dim == 3 else np.array([0.3, 1.0])
    plane = RigidPlane.from_arrays(np.zeros(dim), normal, velocity)
    rng = np.random.default_rng(seed)
    coords = rng.uniform(-1.0, 1.0, (nc, dim))
    coords -= plane.gap(coords, 0.0)[:, None] * plane.normal
    rho = rng.uniform(0.01, 1.0, nc)
    contact = NodeToPlane(plane, coords, rng.uniform(0.5, 2.0, nc), law, EPS_N, EPS_T, rho)
    state = ContactState.initial(plane.tangential_position(coords, 0.0), augmented=augmented)
    k = dim - 1
    state = state.__class__(**{**state.__dict__, "traction": 0.1 * rng.normal(size=(nc, k))})
    if augmented:
        state = state.__class__(**{**state.__dict__, "multiplier": rng.uniform(0.0, 0.5, nc)})
    depth = rng.uniform(-1.0, 2.0, nc) * 1e-3  # penetration; negative: open
    slide = rng.normal(size=(nc, k)) * rng.choice([1e-5, 1e-2], (nc, 1))
    u = -depth[:, None] * plane.normal + slide @ plane.tangents
    return contact, state, u, rng


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_weight_one_is_the_penalty_law(name, dim):
    """ρ = 1: the predicted forces and the tangent are the return map's and its
    consistent tangent's, whatever the traction iterate."""
    contact, state, u, rng = nodes(make_law(name), dim, augmented=True)
    contact = NodeToPlane(**{**contact.__dict__, "trial_weight": np.ones(len(u))})
    forces, stiffness, resp = contact.return_map_tangent(u, 0.0, state)
    iterate = NodalTractions(rng.uniform(0, 1, len(u)), rng.normal(size=resp.traction.shape))
    predicted, blocks, _ = contact.linearize(u, 0.0, state, iterate)
    scale = np.abs(forces).max()
    np.testing.assert_allclose(predicted, forces, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(blocks, stiffness, rtol=0, atol=1e-10 * np.abs(stiffness).max())
    counts = np.bincount(resp.status, minlength=3)
    assert np.all(counts >= 3), counts  # the test sees open, stick and slip nodes


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", NAMES)
def test_solutions_are_fixed_points_for_every_weight(name, dim):
    """At the penalty law's tractions (p, T) = (⟨p_trial⟩, Π(T_trial)) both functions
    vanish and the linearization predicts them back, for every ρ."""
    law = make_law(name)
    contact, state, u, rng = nodes(law, dim)
    forces, resp = contact.response(u, 0.0, state)
    solution = NodalTractions(resp.pressure, resp.traction)
    p_trial = -EPS_N * contact.gap(u, 0.0, state)
    t_trial = state.traction + EPS_T * contact.slip_increment(u, 0.0, state)
    weights = [(np.full(len(u), 1e-4), None), (rng.uniform(0.01, 1.0, len(u)), None)]
    weights.append((rng.uniform(0.01, 1.0, len(u)), rng.uniform(1e-4, 1.0, len(u))))
    for rho, rho_normal in weights:
        c_n, c_t = complementarity(
            p_trial, t_trial, solution.pressure, solution.traction, rho, law, rho_normal
        )
        assert np.abs(c_n).max() <= 1e-12 * np.abs(p_trial).max()
        assert np.abs(c_t).max() <= 1e-10 * np.abs(t_trial).max()
        contact = NodeToPlane(
            **{**contact.__dict__, "trial_weight": rho, "normal_weight": rho_normal}
        )
        predicted = contact.linearize(u, 0.0, state, solution)[0]
        np.testing.assert_allclose(predicted, forces, rtol=0, atol=1e-9 * np.abs(forces).max())


@pytest.mark.parametrize("separate_weights", [False, True], ids=["one-weight", "rho_N-rho_T"])
@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("name", ["coulomb", "elliptic-p0.5", "super4-elliptic", "asperity"])
def test_linearization_is_consistent(name, dim, separate_weights):
    """The linearized functions are those of the Newton step: along the step
    (Δu, Δp, ΔT) to the predicted tractions, C(x + t Δx) = (1 − t) C(x) + O(t²)
    (a directional finite difference), at a traction iterate off the solution; with
    one weight for both blends and with a ρ_N of its own."""
    law = make_law(name)
    contact, state, u, rng = nodes(law, dim, seed=3)
    resp = contact.response(u, 0.0, state)[1]
    iterate = NodalTractions(
        resp.pressure * rng.uniform(0.8, 1.2, len(u)),
        resp.traction + 0.02 * rng.normal(size=resp.traction.shape),
    )
    rho = contact.trial_weight
    rho_normal = rng.uniform(1e-3, 1.0, len(u)) if separate_weights else None
    du = 1e-4 * rng.normal(size=u.shape)
    lin = linearize(
        -EPS_N * contact.gap(u, 0.0, state),
        state.traction + EPS_T * contact.slip_increment(u, 0.0, state),
        iterate,
        rho,
        law,
        EPS_N,
        EPS_T,
        contact.plane.normal,
        contact.plane.tangents,
        rho_normal=rho_normal,
    )
    target = lin.after(du)

    def functions(t):
        ut = u + t * du
        p = iterate.pressure + t * (target.pressure - iterate.pressure)
        tr = iterate.traction + t * (target.traction - iterate.traction)
        p_trial = -EPS_N * contact.gap(ut, 0.0, state)
        t_trial = state.traction + EPS_T * contact.slip_increment(ut, 0.0, state)
        c_n, c_t = complementarity(p_trial, t_trial, p, tr, rho, law, rho_normal)
        return np.concatenate([c_n, c_t.ravel()])

    c0 = functions(0.0)
    errors = [np.abs(functions(t) - (1.0 - t) * c0).max() / t for t in (1e-3, 1e-4)]
    # O(t) where the functions are smooth; rounding / t where they are piecewise linear (2D)
    assert errors[1] <= 0.2 * errors[0] + 1e-9 * np.abs(c0).max(), errors
    assert errors[1] <= 1e-4 * np.abs(c0).max(), errors


def test_slip_reversal_goes_through_stick():
    """2D, Coulomb μ: a node slipping forward (T = μp) whose trial jumps backward beyond
    −μp slips backward at ρ = 1 (Newton on the penalty law: the jump that makes its full
    steps cycle), but sticks at a small ρ unless the jump exceeds 2μp/ρ."""
    mu, p = 0.3, 2.0
    law = law_from_table({"limit": "coulomb", "mu": mu})
    iterate = NodalTractions(np.full(3, p), np.full((3, 1), mu * p))
    trial = np.array([[-1.5 * mu * p], [-10.0 * mu * p], [-300.0 * mu * p]])
    normal, tangents = np.array([0.0, 1.0]), np.array([[1.0, 0.0]])

    def branch(rho):
        lin = linearize(
            np.full(3, p), trial, iterate, np.full(3, rho), law, 1.0, 1.0, normal, tangents
        )
        slope = lin.dtraction_du[:, 0, 0]  # stick: ε_T, slip: 0
        return np.where(slope > 0.0, STICK, SLIP), lin.traction[:, 0]

    status, traction = branch(1.0)
    assert np.all(status == SLIP) and np.allclose(traction, -mu * p)
    status, traction = branch(0.01)  # 2 μp / ρ = 200 μp
    assert status.tolist() == [STICK, STICK, SLIP]
    np.testing.assert_allclose(traction[:2], trial[:2, 0])  # stick: the trial itself
    assert traction[2] == pytest.approx(-mu * p)
