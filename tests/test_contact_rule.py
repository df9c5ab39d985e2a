"""A driven contact point reproduces the laws' rule at steady sliding (issue 3).

A single point (many of them, one per slip direction β, in one vectorised call) is held at
a fixed pressure p and driven by equal slip increments Δs e_β, committing after every
increment as the FE step loop does. At steady sliding the whole increment is irreversible
and along β, so the return map must give T = p·law.traction(β) (t_n, t_t of
``point_rule``), on the limit surface |T| = p f(α), with dissipation T·Δs_p = p t_n |Δs|.
"""

import numpy as np
import pytest
from law_tables import LAW_TABLES

from fefric.contact import SLIP, RigidPlane, contact_response
from fefric.contact.nodes import ContactState, NodeToPlane
from fefric.laws import law_from_table, point_rule

LAWS = {
    **LAW_TABLES,
    "super1.1-elliptic": {
        "limit": "superelliptic",
        "c1": 0.4,
        "c2": 0.2,
        "n": 1.1,
        "potential": "elliptic",
        "p": 0.5,
    },
    # the rhombus: corners in f, a smooth slip direction (the ellipse's normal)
    "rhombus-elliptic": {
        "limit": "superelliptic",
        "c1": 0.4,
        "c2": 0.2,
        "n": 1.0,
        "potential": "elliptic",
        "p": 0.5,
    },
}
THETAS = (0.0, 0.7)
CASES = [(name, theta) for name in LAWS for theta in THETAS]
IDS = [f"{name}-theta{theta}" for name, theta in CASES]

PRESSURE = 2.0
PENALTY_N = 1e3
PENALTY_T = 1e2


def make_law(name, theta):
    return law_from_table({**LAWS[name], "theta": theta})


def directions(theta):
    """A full circle of slip directions, with the global and the law's axes exactly."""
    quarter = 0.5 * np.pi * np.arange(4)
    return np.concatenate([np.linspace(0.0, 2.0 * np.pi, 25)[1:-1], quarter, theta + quarter])


def f_max(law):
    return float(law.f(np.linspace(0.0, 2.0 * np.pi, 721)).max())


def drive(law, beta, pressure, step, traction=None, max_steps=400, tol=1e-14):
    """Slip increments ``step``·e_β at fixed pressure, committed each step until T is steady.

    Returns the last response and the committed traction before it.
    """
    nc = beta.size
    increment = step * np.stack([np.cos(beta), np.sin(beta)], -1)
    gap = np.full(nc, -pressure / PENALTY_N)
    traction = np.zeros((nc, 2)) if traction is None else traction
    slipping = np.zeros(nc, dtype=bool)
    scale = tol * pressure * f_max(law)
    for _ in range(max_steps):
        old = traction
        resp = contact_response(
            gap, increment, old, law, PENALTY_N, PENALTY_T, slipping_before=slipping
        )
        traction, slipping = resp.traction, resp.status == SLIP
        if np.max(np.abs(traction - old)) <= scale:
            break
    return resp, old


@pytest.mark.parametrize(("name", "theta"), CASES, ids=IDS)
def test_steady_sliding_reproduces_rule(name, theta):
    law = make_law(name, theta)
    beta = directions(theta)
    # increments of three elastic ranges: steady after tens of steps
    step = 3.0 * PRESSURE * f_max(law) / PENALTY_T
    resp, old = drive(law, beta, PRESSURE, step)
    assert np.all(resp.status == SLIP)
    expected = PRESSURE * law.traction(beta)
    np.testing.assert_allclose(resp.traction, expected, rtol=0, atol=1e-10)
    rule = point_rule(law, beta)
    e_beta = np.stack([np.cos(beta), np.sin(beta)], -1)
    e_perp = np.stack([-np.sin(beta), np.cos(beta)], -1)
    t_n = np.sum(resp.traction * e_beta, 1) / PRESSURE
    t_t = np.sum(resp.traction * e_perp, 1) / PRESSURE
    np.testing.assert_allclose(t_n, rule.t_n, rtol=0, atol=1e-10)
    np.testing.assert_allclose(t_t, rule.t_t, rtol=0, atol=1e-10)
    # the whole increment is irreversible and along β
    np.testing.assert_allclose(resp.slip_increment, step * e_beta, rtol=0, atol=1e-10 * step)
    # on the limit surface: |T| = p f(α), α the direction of T
    size = np.hypot(resp.traction[:, 0], resp.traction[:, 1])
    alpha = np.arctan2(resp.traction[:, 1], resp.traction[:, 0])
    np.testing.assert_allclose(size, PRESSURE * law.f(alpha), rtol=1e-10)
    np.testing.assert_allclose(size, PRESSURE * rule.f, rtol=1e-10)
    # dissipation increment T·Δs_p = p t_n |Δs| > 0
    dissipation = np.sum(resp.traction * resp.slip_increment, 1)
    np.testing.assert_allclose(dissipation, PRESSURE * rule.t_n * step, rtol=1e-9)
    assert np.all(dissipation > 0.0)


@pytest.mark.parametrize("name", ["elliptic-p0.5", "super4-elliptic", "asperity-asymmetric"])
def test_many_small_increments_through_nodes(name):
    """The FE route: NodeToPlane.evaluate + commit with small increments, inclined plane."""
    law = make_law(name, 0.4)
    beta = directions(0.4)
    nc = beta.size
    normal = np.array([0.3, -0.2, 1.0]) / np.linalg.norm([0.3, -0.2, 1.0])
    plane = RigidPlane.from_arrays([0.1, 0.2, -0.3], normal)
    rt = plane.tangents
    rng = np.random.default_rng(3)
    coords = rng.uniform(-1.0, 1.0, (nc, 3))
    coords -= (plane.gap(coords, 0.0))[:, None] * normal  # on the plane
    areas = rng.uniform(0.5, 2.0, nc)
    contact = NodeToPlane(plane, coords, areas, law, PENALTY_N, PENALTY_T)
    state = ContactState.initial(plane.tangential_position(coords, 0.0))
    step = 0.5 * PRESSURE * f_max(law) / PENALTY_T  # two increments per elastic range
    e_beta = np.stack([np.cos(beta), np.sin(beta)], -1)
    u = -(PRESSURE / PENALTY_N) * normal[None, :] + np.zeros((nc, 3))
    for _ in range(1000):
        u = u + (step * e_beta) @ rt
        forces, _, resp = contact.return_map_tangent(u, 0.0, state)
        old = state.traction
        state = contact.commit(u, 0.0, state, resp)
        if np.max(np.abs(state.traction - old)) <= 1e-13:
            break
    pressure = resp.pressure  # 2 up to the rounding of the inclined geometry
    np.testing.assert_allclose(pressure, PRESSURE, rtol=1e-9)
    expected = pressure[:, None] * law.traction(beta)
    np.testing.assert_allclose(state.traction, expected, atol=1e-10)
    expected_force = areas[:, None] * (pressure[:, None] * normal - expected @ rt)
    np.testing.assert_allclose(forces, expected_force, atol=1e-9)
    assert np.all(state.status == SLIP)
    # per step, dissipation p t_n |Δs| once sliding is steady
    before = state.dissipation.copy()
    u = u + (step * e_beta) @ rt
    _, _, resp = contact.return_map_tangent(u, 0.0, state)
    state = contact.commit(u, 0.0, state, resp)
    rule = point_rule(law, beta)
    np.testing.assert_allclose(state.dissipation - before, pressure * rule.t_n * step, rtol=1e-9)


REVERSAL = ["coulomb", "elliptic-p0.5", "super20", "super4-elliptic", "fourier-power"]
REVERSAL += ["asperity-asymmetric"]


@pytest.mark.parametrize("theta", THETAS)
@pytest.mark.parametrize("name", REVERSAL)
def test_sliding_reversal(name, theta):
    """After steady sliding along β, sliding along β + π gives p·traction(β + π)."""
    law = make_law(name, theta)
    beta = directions(theta)
    step = 3.0 * PRESSURE * f_max(law) / PENALTY_T
    resp, _ = drive(law, beta, PRESSURE, step)
    resp, _ = drive(law, beta + np.pi, PRESSURE, step, traction=resp.traction)
    np.testing.assert_allclose(
        resp.traction, PRESSURE * law.traction(beta + np.pi), rtol=0, atol=1e-10
    )


@pytest.mark.parametrize("theta", [0.0, 0.7])
@pytest.mark.parametrize(
    "table",
    [
        LAWS["asperity-asymmetric"],
        {"limit": "asperity", "mu": 0.4, "phi1": 0.2, "phi2": 0.9},
        LAWS["elliptic-p0.5"],
        LAWS["coulomb"],
    ],
    ids=["asym", "asym2", "elliptic", "coulomb"],
)
def test_plane_strain_forward_backward(table, theta):
    """2D (k = 1): forward slip gives μ⁺ p, backward −μ⁻ p (in_plane_coefficients)."""
    law = law_from_table({**table, "theta": theta})
    mu_f, mu_b = law.in_plane_coefficients()
    rule = point_rule(law, np.array([0.0, np.pi]))
    np.testing.assert_allclose([mu_f, mu_b], rule.t_n, rtol=1e-14)
    if table["limit"] == "asperity" and table["phi1"] != table["phi2"]:
        assert abs(mu_f - mu_b) > 1e-3  # the test sees the asymmetry
    p = np.array([0.5, 2.0])
    gap = -p / PENALTY_N
    traction = np.zeros((2, 1))
    for direction, mu in ((1.0, mu_f), (-1.0, -mu_b), (1.0, mu_f)):
        slipping = np.zeros(2, dtype=bool)
        step = direction * 0.3 * p[:, None] * max(mu_f, mu_b) / PENALTY_T
        for _ in range(30):
            resp = contact_response(
                gap, step, traction, law, PENALTY_N, PENALTY_T, slipping_before=slipping
            )
            traction, slipping = resp.traction, resp.status == SLIP
        np.testing.assert_allclose(traction[:, 0], mu * p, rtol=1e-14)
        np.testing.assert_allclose(resp.slip_increment, step, rtol=1e-12)
        np.testing.assert_allclose(resp.dT_dslip, 0.0)
        np.testing.assert_allclose(resp.dT_dgap[:, 0], -PENALTY_N * mu)
