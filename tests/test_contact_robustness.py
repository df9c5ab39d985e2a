"""Contact invariants, extreme parameters without NaN, and the augmented Lagrangian at a
point (issue 3). RuntimeWarnings are errors (pyproject), so "no warnings" is checked too.
"""

from dataclasses import replace

import numpy as np
import pytest

from fefric.contact import OPEN, SLIP, STICK, RigidPlane, contact_response, normal_pressure
from fefric.contact.nodes import ContactState, NodeToPlane
from fefric.laws import law_from_table

LAWS = {
    "coulomb": {"limit": "coulomb", "mu": 0.3},
    "elliptic-p0.5": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": 0.5},
    "thin-associated": {"limit": "elliptic", "c1": 0.4, "c2": 0.02},
    "thin-p0": {"limit": "elliptic", "c1": 0.4, "c2": 0.02, "potential": "elliptic", "p": 0.0},
    "thin-p0.5": {"limit": "elliptic", "c1": 0.4, "c2": 0.02, "potential": "elliptic", "p": 0.5},
    "thin-p1": {"limit": "elliptic", "c1": 0.4, "c2": 0.02, "potential": "elliptic", "p": 1.0},
    "super1.1": {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 1.1},
    "super20": {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 20.0},
    "super20-elliptic-p0": {
        "limit": "superelliptic",
        "c1": 0.4,
        "c2": 0.2,
        "n": 20.0,
        "potential": "elliptic",
        "p": 0.0,
    },
    "fourier-power": {"limit": "fourier", "a": [2.0, 0.0, 0.5], "potential": "power", "p": 0.15},
    "asperity-near-critical": {"limit": "asperity", "mu": 0.99 / np.tan(0.6), "phi": 0.6},
    "asperity-asymmetric-near-critical": {
        "limit": "asperity",
        "mu": 0.99 / np.tan(0.6),
        "phi1": 0.6,
        "phi2": 0.3,
    },
}
NAMES = list(LAWS)


def make_law(name, theta=0.7):
    return law_from_table({**LAWS[name], "theta": theta})


def random_inputs(rng, nc, scale_slip, k=2):
    gap = rng.uniform(-2e-3, 1e-3, nc)  # about a third open
    slip = rng.normal(size=(nc, k)) * scale_slip
    return gap, slip


def sequence(law, rng, eps_n, eps_t, steps=12, nc=40, k=2, multiplier=False):
    """Random committed sequences of responses (stick checked: T = T_old + ε_T Δs);
    yields (response, old traction)."""
    old = np.zeros((nc, k))
    before = np.zeros(nc, dtype=bool)
    lam = rng.uniform(0.0, 1.0, nc) if multiplier else None
    for _ in range(steps):
        gap = rng.uniform(-2.0, 1.0, nc) / eps_n
        slip = rng.normal(size=(nc, k)) * rng.choice([0.0, 1e-3, 1.0, 1e3], (nc, 1)) / eps_t
        resp = contact_response(gap, slip, old, law, eps_n, eps_t, lam, slipping_before=before)
        stick = resp.status == STICK
        expected = old[stick] + eps_t * slip[stick]
        np.testing.assert_allclose(resp.traction[stick], expected, rtol=1e-14, atol=1e-300)
        yield resp, old
        old = np.where((resp.pressure > 0.0)[:, None], resp.traction, 0.0)
        before = resp.status == SLIP


def limit_value(law, traction, p):
    k = traction.shape[1]
    if k == 1:
        mu_f, mu_b = law.in_plane_coefficients()
        return p * np.where(traction[:, 0] >= 0.0, mu_f, mu_b)
    alpha = np.arctan2(traction[:, 1], traction[:, 0])
    return p * law.f(alpha)


def all_finite(resp):
    for name in ("pressure", "dp_dgap", "traction", "dT_dslip", "dT_dgap", "slip_increment"):
        assert np.all(np.isfinite(getattr(resp, name))), name


@pytest.mark.parametrize("k", [2, 1])
@pytest.mark.parametrize("name", NAMES)
def test_invariants_along_random_histories(name, k):
    law = make_law(name)
    rng = np.random.default_rng(5)
    for eps in (1e1, 1e4, 1e8):
        for resp, _ in sequence(law, rng, eps, eps, k=k):
            all_finite(resp)
            p = resp.pressure
            size = np.linalg.norm(resp.traction, axis=1)
            limit = limit_value(law, resp.traction, p)
            assert np.all(size <= limit * (1 + 1e-12) + 1e-14 * p)
            assert np.all(p >= 0.0)
            # D = T·Δs_p ≥ 0 (zero at stick)
            dissipation = np.sum(resp.traction * resp.slip_increment, 1)
            assert np.all(dissipation >= -1e-14 * np.max(p, initial=1.0) / eps)
            assert np.all(resp.slip_increment[resp.status != SLIP] == 0.0)
            slipping = resp.status == SLIP
            np.testing.assert_allclose(size[slipping], limit[slipping], rtol=1e-10)
            opened = resp.status == OPEN
            assert np.all(resp.traction[opened] == 0.0) and np.all(p[opened] == 0.0)


@pytest.mark.parametrize("name", ["elliptic-p0.5", "asperity-asymmetric-near-critical"])
def test_response_is_pure(name):
    law = make_law(name)
    rng = np.random.default_rng(6)
    gap, slip = random_inputs(rng, 30, 1e-3)
    old = rng.normal(size=(30, 2)) * 0.1
    before = rng.uniform(size=30) < 0.5
    lam = rng.uniform(0.0, 1.0, 30)
    args = [gap, slip, old, law, 1e3, 1e3, lam]
    copies = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
    before_copy = before.copy()
    first = contact_response(*args, slipping_before=before)
    second = contact_response(*args, slipping_before=before)
    for field in ("pressure", "dp_dgap", "traction", "dT_dslip", "dT_dgap", "status"):
        np.testing.assert_array_equal(getattr(first, field), getattr(second, field))
    for a, c in zip(args, copies, strict=True):
        if isinstance(a, np.ndarray):
            np.testing.assert_array_equal(a, c)
    np.testing.assert_array_equal(before, before_copy)


def node_model(law, dim=3, nc=6, velocity=None, augmented=False):
    normal = np.array([0.3, -0.2, 1.0])[:dim] if dim == 3 else np.array([0.3, 1.0])
    plane = RigidPlane.from_arrays(np.zeros(dim), normal, velocity)
    rng = np.random.default_rng(8)
    coords = rng.uniform(-1.0, 1.0, (nc, dim))
    coords -= plane.gap(coords, 0.0)[:, None] * plane.normal
    contact = NodeToPlane(plane, coords, np.ones(nc), law, 1e3, 1e3)
    state = ContactState.initial(plane.tangential_position(coords, 0.0), augmented=augmented)
    return contact, state


def test_nodal_evaluate_is_pure_and_commit_resets_open_nodes():
    law = make_law("elliptic-p0.5")
    contact, state = node_model(law, velocity=[0.01, 0.0, -0.003])
    n, rt = contact.plane.normal, contact.plane.tangents
    press = -1e-3 * n + np.array([2e-3, 1e-3]) @ rt
    u = np.tile(press, (6, 1))
    forces, stiffness, resp = contact.return_map_tangent(u, 0.0, state)
    assert np.all(resp.status == SLIP)
    again = contact.return_map_tangent(u.copy(), 0.0, state)
    np.testing.assert_array_equal(forces, again[0])
    np.testing.assert_array_equal(stiffness, again[1])
    state = contact.commit(u, 0.0, state, resp)
    assert np.all(np.linalg.norm(state.traction, axis=1) > 0.0)
    assert np.all(state.dissipation > 0.0)
    # lift nodes 0..2 off the plane: zero force and tangent, traction reset on commit
    u2 = u.copy()
    u2[:3] += 5e-3 * n
    forces, stiffness, resp = contact.return_map_tangent(u2, 0.5, state)
    assert list(resp.status[:3]) == [OPEN] * 3
    np.testing.assert_array_equal(forces[:3], 0.0)
    np.testing.assert_array_equal(stiffness[:3], 0.0)
    dissipation = state.dissipation.copy()
    state = contact.commit(u2, 0.5, state, resp)
    np.testing.assert_array_equal(state.traction[:3], 0.0)
    np.testing.assert_array_equal(state.dissipation[:3], dissipation[:3])
    # re-contact: starts from zero traction (stick) at the new position
    u3 = u2.copy()
    u3[:3] -= 5e-3 * n
    _, _, resp = contact.return_map_tangent(u3, 0.5, state)
    assert np.all(resp.status[:3] == STICK)
    np.testing.assert_allclose(resp.traction[:3], 0.0, atol=1e-9)


# --- extremes -----------------------------------------------------------------------


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("eps", [1e1, 1e4, 1e8])
def test_extremes_no_nan(name, eps):
    """Penalties 1e1..1e8, tiny pressures, huge increments, exact axes, zero increments."""
    law = make_law(name)
    axes = law.theta + 0.5 * np.pi * np.arange(4)
    beta = np.concatenate([axes, 0.5 * np.pi * np.arange(4), np.linspace(0, 6, 13)])
    nc = beta.size
    e = np.stack([np.cos(beta), np.sin(beta)], -1)
    for p in (1e-300, 1e-12, 1.0):
        gap = np.full(nc, -p / eps)
        for size in (0.0, 1e-3, 1.0, 1e3):  # times the elastic range p f / ε
            slip = size * p * 0.5 / eps * e
            old = 0.5 * p * law.traction(beta)  # inside
            with np.errstate(divide="raise", over="raise", invalid="raise"):
                resp = contact_response(gap, slip, old, law, eps, eps)
            all_finite(resp)
            if size == 0.0:  # zero slip increment: stick, T unchanged
                assert np.all(resp.status == STICK)
                np.testing.assert_array_equal(resp.traction, old)
            size_t = np.linalg.norm(resp.traction, axis=1)
            assert np.all(size_t <= limit_value(law, resp.traction, resp.pressure) * (1 + 1e-12))
        if p >= 1e-12:
            # huge increment along β from anywhere: T = p traction(β) in one step
            # (off by ~ f/increment: the direction of T_trial − T is e_β only in the limit)
            resp = contact_response(gap, 1e9 * p / eps * e, 0.0 * e, law, eps, eps)
            assert np.all(resp.status == SLIP)
            np.testing.assert_allclose(
                resp.traction, resp.pressure[:, None] * law.traction(beta), atol=1e-5 * p
            )


@pytest.mark.parametrize("name", ["coulomb", "super20", "asperity-asymmetric-near-critical"])
def test_separation_and_recontact_in_2d(name):
    law = make_law(name, 0.4)
    contact, state = node_model(law, dim=2)
    n, rt = contact.plane.normal, contact.plane.tangents
    mu_f, mu_b = law.in_plane_coefficients()
    step_size = 0.5 * max(mu_f, mu_b) * 1.0 / contact.penalty_tangential  # p = 1
    u = np.zeros((6, 2))
    for step in range(8):
        u = u + (-1e-3 * n if step == 0 else 0.0) + step_size * rt[0]
        _, _, resp = contact.return_map_tangent(u, 0.0, state)
        state = contact.commit(u, 0.0, state, resp)
    np.testing.assert_allclose(state.traction[:, 0], mu_f * resp.pressure, rtol=1e-12)
    u = u + 2e-3 * n  # separate
    forces, stiffness, resp = contact.return_map_tangent(u, 0.0, state)
    assert np.all(resp.status == OPEN)
    np.testing.assert_array_equal(forces, 0.0)
    np.testing.assert_array_equal(stiffness, 0.0)
    state = contact.commit(u, 0.0, state, resp)
    np.testing.assert_array_equal(state.traction, 0.0)
    u = u - 2e-3 * n  # re-contact and slide backwards
    for _ in range(8):
        u = u - step_size * rt[0]
        _, _, resp = contact.return_map_tangent(u, 0.0, state)
        state = contact.commit(u, 0.0, state, resp)
    np.testing.assert_allclose(state.traction[:, 0], -mu_b * resp.pressure, rtol=1e-12)


# --- augmented Lagrangian at a point -------------------------------------------------


def solve_spring(force, stiffness, penalty, multiplier):
    """Exact equilibrium of a node on a spring pushed into the plane with ``force``:
    k g + F = p(g) with p = ⟨λ − ε g⟩ (piecewise linear: Newton ends in ≤ 3 steps)."""
    g = 0.0
    for _ in range(5):
        p, dp, _ = normal_pressure(np.array([g]), penalty, np.array([multiplier]))
        residual = stiffness * g + force - p[0]
        if residual == 0.0:
            break
        g -= residual / (stiffness - dp[0])
    p, _, _ = normal_pressure(np.array([g]), penalty, np.array([multiplier]))
    return g, p[0]


@pytest.mark.parametrize("penalty", [1e1, 1e2, 1e4, 1e6])
def test_augmented_lagrangian_drives_penetration_to_zero(penalty):
    stiffness, force = 1.0, 0.1
    multiplier = 0.0
    tol = 1e-12 * force / stiffness
    penetrations = []
    for _ in range(200):
        g, p = solve_spring(force, stiffness, penalty, multiplier)
        np.testing.assert_allclose(stiffness * g + force, p, rtol=1e-13, atol=1e-16)
        penetrations.append(-g)
        if -g <= tol:
            break
        multiplier = p  # Uzawa update λ ← p
    penetrations = np.array(penetrations)
    assert penetrations[-1] <= tol
    assert np.all(penetrations >= 0.0)
    # linear convergence with the exact ratio k / (k + ε)
    ratio = stiffness / (stiffness + penalty)
    big = penetrations[:-1] > 1e3 * tol
    np.testing.assert_allclose(penetrations[1:][big] / penetrations[:-1][big], ratio, rtol=1e-6)
    # first iterate is the pure penalty: g = −F/(k + ε)
    np.testing.assert_allclose(penetrations[0], force / (stiffness + penalty), rtol=1e-13)


def test_augmented_lagrangian_through_nodes():
    """Multipliers in the contact state: λ ← p on the node-to-plane model, frictionless."""
    contact, state = node_model(None, nc=1, augmented=True)
    contact = replace(contact, penalty_normal=10.0)
    n = contact.plane.normal
    stiffness, force = 1.0, 0.1
    for _ in range(60):
        # node on a spring k pushed along −n: solve k g + F = p(g) exactly (1 DOF along n)
        g = 0.0
        for _ in range(5):
            u = (g * n)[None, :]
            forces, k_contact, resp = contact.return_map_tangent(u, 0.0, state)
            residual = stiffness * g + force - forces[0] @ n
            g -= residual / (stiffness + n @ k_contact[0] @ n)
        state = replace(state, multiplier=resp.pressure.copy())
    assert -g < 1e-12 and -g >= 0.0
    np.testing.assert_allclose(resp.pressure, force, rtol=1e-11)
