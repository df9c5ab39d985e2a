"""The consistent contact tangent against finite differences (issue 3, STYLE.md item 6).

``contact_response``: dT/dslip and dT/dgap; ``NodeToPlane.evaluate``: K = −∂f/∂u, 3D and
2D, inclined and moving planes. States are random (fixed seeds) and well inside the
stick or the slip branch, so that no difference crosses the stick/slip boundary; nodes
exactly on the limit with ``slipping_before`` are checked one-sided, outwards.
"""

from dataclasses import replace

import numpy as np
import pytest
from law_tables import LAW_TABLES

from fefric.contact import OPEN, SLIP, STICK, RigidPlane, contact_response
from fefric.contact.nodes import ContactState, NodeToPlane
from fefric.laws import admissible_p, law_from_table
from fefric.laws.limits import Elliptic, Fourier

LAWS = dict(LAW_TABLES)


def _near_convexity_limit():
    """Power potentials with p just inside the admissible range (fefric.laws.admissible_p)."""
    fourier = admissible_p(Fourier((2.0, 0.0, 0.5)))[0][1]  # 3/16
    thin = admissible_p(Elliptic(0.4, 0.02))  # m = 0.05: [0, p1] ∪ [p2, 1]
    return {
        "fourier-pmax": {
            "limit": "fourier",
            "a": [2.0, 0.0, 0.5],
            "potential": "power",
            "p": fourier - 2e-3,
        },
        "thin-ellipse-p2": {
            "limit": "elliptic",
            "c1": 0.4,
            "c2": 0.02,
            "potential": "power",
            "p": thin[1][0] + 2e-3,
        },
    }


LAWS.update(_near_convexity_limit())
CASES = [(name, theta) for name in LAWS for theta in (0.0, 0.9)]
IDS = [f"{name}-theta{theta}" for name, theta in CASES]

EPS_N, EPS_T = 1e3, 1e3
NC = 24


def make_law(name, theta):
    return law_from_table({**LAWS[name], "theta": theta})


def random_state(law, rng, branch, nc=NC, k=2):
    """(gap, slip increment, committed traction) well inside the stick or slip branch."""
    p = rng.uniform(0.5, 2.0, nc)
    gap = -p / EPS_N
    if k == 1:
        mu_f, mu_b = law.in_plane_coefficients()
        old = rng.uniform(-0.5, 0.5, (nc, 1)) * p[:, None] * min(mu_f, mu_b)
        if branch == "stick":
            trial = old * 0.5
        else:
            sign = np.where(rng.uniform(size=nc) < 0.5, -1.0, 1.0)
            trial = (sign * p * np.where(sign > 0, mu_f, mu_b) * rng.uniform(1.5, 4.0, nc))[:, None]
        return gap, (trial - old) / EPS_T, old
    alpha_old = rng.uniform(0.0, 2 * np.pi, nc)
    size_old = rng.uniform(0.0, 0.6, nc) * p * law.f(alpha_old)
    old = size_old[:, None] * np.stack([np.cos(alpha_old), np.sin(alpha_old)], -1)
    alpha = rng.uniform(0.0, 2 * np.pi, nc)
    e = np.stack([np.cos(alpha), np.sin(alpha)], -1)
    factor = rng.uniform(0.1, 0.7, nc) if branch == "stick" else rng.uniform(1.3, 5.0, nc)
    trial = (factor * p * law.f(alpha))[:, None] * e
    return gap, (trial - old) / EPS_T, old


def response(law, gap, slip, old, slipping_before=None):
    return contact_response(gap, slip, old, law, EPS_N, EPS_T, slipping_before=slipping_before)


def fd_contact(law, gap, slip, old, h_slip, h_gap, slipping_before=None):
    """Central differences of T with respect to each slip component and the gap."""
    nc, k = slip.shape
    dslip = np.zeros((nc, k, k))
    for j in range(k):
        e = np.zeros(k)
        e[j] = h_slip
        plus = response(law, gap, slip + e, old, slipping_before).traction
        minus = response(law, gap, slip - e, old, slipping_before).traction
        dslip[:, :, j] = (plus - minus) / (2 * h_slip)
    plus = response(law, gap + h_gap, slip, old, slipping_before).traction
    minus = response(law, gap - h_gap, slip, old, slipping_before).traction
    return dslip, (plus - minus) / (2 * h_gap)


def check_contact_tangent(law, gap, slip, old, status, slipping_before=None):
    resp = response(law, gap, slip, old, slipping_before)
    assert np.all(resp.status == status)
    # steps well below the distance to the stick/slip boundary (a fraction of p f)
    h_slip, h_gap = 1e-6 / EPS_T, 1e-6 / EPS_N
    dslip, dgap = fd_contact(law, gap, slip, old, h_slip, h_gap, slipping_before)
    # stick/slip must not change under the differences
    for s in (slip + h_slip, slip - h_slip):
        assert np.all(response(law, gap, s, old, slipping_before).status == status)
    np.testing.assert_allclose(resp.dT_dslip, dslip, rtol=0, atol=1e-6 * EPS_T)
    np.testing.assert_allclose(resp.dT_dgap, dgap, rtol=0, atol=1e-6 * EPS_N)
    return resp


@pytest.mark.parametrize(("name", "theta"), CASES, ids=IDS)
@pytest.mark.parametrize("branch", ["stick", "slip"])
def test_contact_response_tangent_3d(name, theta, branch):
    law = make_law(name, theta)
    rng = np.random.default_rng(11)
    gap, slip, old = random_state(law, rng, branch)
    status = STICK if branch == "stick" else SLIP
    resp = check_contact_tangent(law, gap, slip, old, status)
    if branch == "stick":
        np.testing.assert_allclose(resp.dT_dslip, EPS_T * np.eye(2)[None].repeat(NC, 0))
        np.testing.assert_allclose(resp.dT_dgap, 0.0)
    else:  # the slip tangent is not the stick one and is nonsymmetric in general
        assert np.max(np.abs(resp.dT_dslip - EPS_T * np.eye(2))) > 1e-3 * EPS_T


@pytest.mark.parametrize("name", ["asperity-asymmetric", "elliptic-p0.5", "coulomb"])
@pytest.mark.parametrize("branch", ["stick", "slip"])
def test_contact_response_tangent_2d(name, branch):
    law = make_law(name, 0.3)
    rng = np.random.default_rng(12)
    gap, slip, old = random_state(law, rng, branch, k=1)
    status = STICK if branch == "stick" else SLIP
    check_contact_tangent(law, gap, slip, old, status)


def limit_normal(law, beta):
    """Unit outward normal n_F of the limit curve at the force for slip directions β."""
    local = np.asarray(beta) - law.theta
    s = local if law.parameter == "beta" else law.force_direction(beta) - law.theta
    cp = law.curve(s)
    n = np.stack([cp.dt[:, 1], -cp.dt[:, 0]], -1)
    n *= np.sign(np.sum(n * cp.t, -1))[:, None] / np.hypot(n[:, 0], n[:, 1])[:, None]
    c, sn = np.cos(law.theta), np.sin(law.theta)
    return n @ np.array([[c, sn], [-sn, c]])


def one_sided(fun, x, direction, h):
    """Second-order one-sided difference of fun at x along direction."""
    return (-3 * fun(x) + 4 * fun(x + h * direction) - fun(x + 2 * h * direction)) / (2 * h)


@pytest.mark.parametrize(("name", "theta"), CASES, ids=IDS)
def test_tangent_on_the_limit_slipping_before(name, theta):
    """A node exactly on the limit that slipped before: zero increment gives the committed
    traction with the slip tangent; one-sided differences outwards confirm it."""
    law = make_law(name, theta)
    rng = np.random.default_rng(13)
    alpha = rng.uniform(0.0, 2 * np.pi, 4 * NC)
    # away from the tips of n < 2 superellipses (α on an axis for a fan of β): there T is
    # not differentiable on the limit itself (dβ/dα = ∞)
    alpha = law.theta + alpha[np.abs(np.sin(2 * alpha)) > 0.1][:NC]
    beta = law.slip_direction(alpha)
    p = rng.uniform(0.5, 2.0, NC)
    gap = -p / EPS_N
    old = p[:, None] * law.traction(beta)
    zero = np.zeros((NC, 2))
    before = np.ones(NC, dtype=bool)
    resp = response(law, gap, zero, old, before)
    assert np.all(resp.status == SLIP)
    np.testing.assert_allclose(resp.traction, old, rtol=0, atol=1e-12)
    # outward: the trial leaves the limit surface along directions with d·n_F > 0
    normal = limit_normal(law, beta)
    h = 1e-7 / EPS_T
    for angle in (-1.0, 0.0, 0.6):
        c, s = np.cos(angle), np.sin(angle)
        d = normal @ np.array([[c, s], [-s, c]])

        def traction(s, d=d):
            return response(law, gap, s, old, before).traction

        fd = one_sided(traction, zero, d, h)
        np.testing.assert_allclose(
            np.einsum("nij,nj->ni", resp.dT_dslip, d), fd, rtol=0, atol=1e-5 * EPS_T
        )
    # a smaller pressure (larger gap) leaves the trial outside: slip branch again
    fd_gap = one_sided(lambda g: response(law, g, zero, old, before).traction, gap, 1.0, 1e-9)
    np.testing.assert_allclose(resp.dT_dgap, fd_gap, rtol=0, atol=1e-5 * EPS_N)


PLANES_3D = {
    "axis": ([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], None),
    "inclined": ([0.1, -0.2, 0.3], [0.3, -0.2, 1.0], None),
    "inclined-moving": ([0.1, -0.2, 0.3], [0.3, -0.2, 1.0], [0.05, 0.02, -0.01]),
    "x-normal": ([0.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.01, 0.0]),
}
PLANES_2D = {
    "axis": ([0.0, 0.0], [0.0, 1.0], None),
    "inclined-moving": ([0.1, -0.2], [0.3, 1.0], [0.03, -0.01]),
    "x-normal": ([0.0, 0.0], [1.0, 0.0], None),
}


def nodal_setup(law, plane, rng, branch, time, open_fraction=0.25):
    """Contact nodes and a committed state giving the wanted gaps and slip increments."""
    dim = plane.dim
    k = dim - 1
    gap, slip, old = random_state(law, rng, branch, k=k) if law else random_state_frictionless(rng)
    n_open = int(open_fraction * NC)
    gap[:n_open] = rng.uniform(1e-4, 1e-2, n_open)  # open nodes
    old[:n_open] = 0.0
    coords = rng.uniform(-1.0, 1.0, (NC, dim))
    u = rng.uniform(-1e-2, 1e-2, (NC, dim))
    x = coords + u
    # move each node along n to the wanted gap, then choose the committed position
    x += (gap - plane.gap(x, time))[:, None] * plane.normal
    coords = x - u
    tangential = plane.tangential_position(x, time) - slip
    status = np.where(np.arange(NC) < n_open, OPEN, STICK)
    state = replace(
        ContactState.initial(tangential),
        traction=old,
        status=status,
        displacement=u - slip @ plane.tangents,  # so that R_T (u − u_n) = slip
        time=time,
    )
    areas = rng.uniform(0.5, 2.0, NC)
    return NodeToPlane(plane, coords, areas, law, EPS_N, EPS_T), u, state, n_open


def random_state_frictionless(rng):
    p = rng.uniform(0.5, 2.0, NC)
    return -p / EPS_N, np.zeros((NC, 2)), np.zeros((NC, 2))


def fd_nodal(contact, u, time, state, h):
    dim = u.shape[1]
    stiffness = np.zeros((u.shape[0], dim, dim))
    for j in range(dim):
        e = np.zeros(dim)
        e[j] = h
        plus, _, _ = contact.return_map_tangent(u + e, time, state)
        minus, _, _ = contact.return_map_tangent(u - e, time, state)
        stiffness[:, :, j] = -(plus - minus) / (2 * h)
    return stiffness


def check_nodal(contact, u, time, state, n_open, status):
    forces, stiffness, resp = contact.return_map_tangent(u, time, state)
    assert np.all(resp.status[:n_open] == OPEN)
    assert np.all(resp.status[n_open:] == status)
    fd = fd_nodal(contact, u, time, state, 1e-9)
    scale = contact.areas[:, None, None] * max(EPS_N, EPS_T)
    assert np.all(np.abs(stiffness - fd) <= 1e-6 * scale), np.max(np.abs(stiffness - fd) / scale)
    np.testing.assert_array_equal(forces[:n_open], 0.0)
    np.testing.assert_array_equal(stiffness[:n_open], 0.0)
    return stiffness


NODAL_LAWS = ["coulomb", "elliptic-p0.5", "super20-elliptic", "fourier-pmax", "asperity-asymmetric"]


@pytest.mark.parametrize("plane_name", list(PLANES_3D))
@pytest.mark.parametrize("name", NODAL_LAWS)
@pytest.mark.parametrize("branch", ["stick", "slip"])
def test_nodal_tangent_3d(plane_name, name, branch):
    point, normal, velocity = PLANES_3D[plane_name]
    plane = RigidPlane.from_arrays(point, normal, velocity)
    law = make_law(name, 0.9)
    rng = np.random.default_rng(21)
    time = 0.7
    contact, u, state, n_open = nodal_setup(law, plane, rng, branch, time)
    check_nodal(contact, u, time, state, n_open, STICK if branch == "stick" else SLIP)


@pytest.mark.parametrize("plane_name", list(PLANES_2D))
@pytest.mark.parametrize("name", ["asperity-asymmetric", "elliptic-p0.5"])
@pytest.mark.parametrize("branch", ["stick", "slip"])
def test_nodal_tangent_2d(plane_name, name, branch):
    point, normal, velocity = PLANES_2D[plane_name]
    plane = RigidPlane.from_arrays(point, normal, velocity)
    law = make_law(name, 0.9)
    rng = np.random.default_rng(22)
    time = 0.7
    contact, u, state, n_open = nodal_setup(law, plane, rng, branch, time)
    check_nodal(contact, u, time, state, n_open, STICK if branch == "stick" else SLIP)


@pytest.mark.parametrize("plane_name", ["inclined-moving", "x-normal"])
def test_nodal_tangent_frictionless(plane_name):
    point, normal, velocity = PLANES_3D[plane_name]
    plane = RigidPlane.from_arrays(point, normal, velocity)
    rng = np.random.default_rng(23)
    contact, u, state, n_open = nodal_setup(None, plane, rng, "stick", 0.3)
    stiffness = check_nodal(contact, u, 0.3, state, n_open, STICK)
    # frictionless: K = A ε n ⊗ n, symmetric
    np.testing.assert_allclose(stiffness, np.transpose(stiffness, (0, 2, 1)), atol=1e-12)


@pytest.mark.parametrize("k", [1, 2])
def test_open_and_touching_nodes(k):
    """Open: everything zero. Touching (p = 0): no traction, the stick tangent (by design:
    it is about to be pressed)."""
    law = make_law("elliptic-p0.5", 0.9)
    gap = np.array([1e-3, 0.0, -1e-3])
    old = np.zeros((3, k))
    resp = response(law, gap, np.full((3, k), 1e-2), old)
    assert list(resp.status) == [OPEN, STICK, SLIP]
    np.testing.assert_array_equal(resp.traction[:2], 0.0)
    np.testing.assert_array_equal(resp.dT_dslip[0], 0.0)
    np.testing.assert_array_equal(resp.dT_dgap[:2], 0.0)
    np.testing.assert_array_equal(resp.dT_dslip[1], EPS_T * np.eye(k))
    assert resp.dp_dgap[0] == 0.0 and resp.pressure[0] == 0.0
    assert resp.dp_dgap[1] == -EPS_N and resp.pressure[1] == 0.0
