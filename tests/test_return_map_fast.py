"""The return map's search by distance bands gives the whole-grid answer (3D, k = 2).

``solve_slip`` tries the coarse grid's cells nearest to α_trial first: the centre cell
and two neighbours on each side (r at their ends only), then the rest; the whole grid
at once stays reachable as ``nearest_cells_first=False``. Both must agree to rounding in
traction, tangent, status and slip, for every law, with extreme anisotropy, trials on
the axes and on the limit surface, p = 0 nodes and mixed stick / slip / open nodes.
"""

import numpy as np
import pytest

from fefric.contact import OPEN, SLIP, STICK, contact_response, return_map
from fefric.laws import law_from_table

LAWS = {
    "coulomb": {"limit": "coulomb", "mu": 0.3},
    "elliptic-p0.5": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": 0.5},
    # c2/c1 = 0.05; elliptic potentials at both ends of p, power potentials just inside
    # the two admissible intervals of p (0, 0.0205) and (0.9795, 1)
    "thin-associated": {"limit": "elliptic", "c1": 0.4, "c2": 0.02},
    "thin-p0": {"limit": "elliptic", "c1": 0.4, "c2": 0.02, "potential": "elliptic", "p": 0.0},
    "thin-p1": {"limit": "elliptic", "c1": 0.4, "c2": 0.02, "potential": "elliptic", "p": 1.0},
    "thin-power-0.02": {
        "limit": "elliptic",
        "c1": 0.4,
        "c2": 0.02,
        "potential": "power",
        "p": 0.02,
    },
    "thin-power-0.98": {
        "limit": "elliptic",
        "c1": 0.4,
        "c2": 0.02,
        "potential": "power",
        "p": 0.98,
    },
    "super1.2": {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 1.2},
    "super8-elliptic-p0.3": {
        "limit": "superelliptic",
        "c1": 0.4,
        "c2": 0.2,
        "n": 8.0,
        "potential": "elliptic",
        "p": 0.3,
    },
    "fourier-power-0.18": {
        "limit": "fourier",
        "a": [2.0, 0.0, 0.5],
        "potential": "power",
        "p": 0.18,
    },
    "asperity-symmetric": {"limit": "asperity", "mu": 0.3, "phi": 0.5},
    "asperity-asymmetric": {"limit": "asperity", "mu": 0.3, "phi1": 0.5, "phi2": 0.2},
}
EPS = 100.0
FIELDS = ("pressure", "traction", "dT_dslip", "dT_dgap", "slip_increment")


def make_law(name, theta):
    return law_from_table({**LAWS[name], "theta": theta})


def both_paths(*args, **kwargs):
    """contact_response with the fast path, and with the full grid only."""
    fast = contact_response(*args, **kwargs)
    full = contact_response(*args, **kwargs, nearest_cells_first=False)
    return fast, full


def assert_same(fast, full):
    np.testing.assert_array_equal(fast.status, full.status)
    for name in FIELDS:
        a, b = getattr(fast, name), getattr(full, name)
        assert np.all(np.isfinite(a)), name
        scale = np.max(np.abs(b), initial=0.0)
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * scale, err_msg=name)


def trials(law, rng, nc=200):
    """(gap, slip increment, committed traction): random directions and sizes (0.2–20
    times the limit), a tenth on the law's axes, some nodes at p = 0 and some open."""
    alpha = rng.uniform(-np.pi, np.pi, nc)
    alpha[: nc // 10] = law.theta + 0.5 * np.pi * rng.integers(-2, 3, nc // 10)
    gap = -rng.uniform(1e-3, 1e-2, nc)
    gap[nc // 10 : nc // 10 + 10] = 0.0  # p = 0: active, no friction
    gap[-20:] = rng.uniform(1e-4, 1e-3, 20)  # open
    p = EPS * np.maximum(-gap, 1e-3)
    size = p * law.f(alpha) * np.exp(rng.uniform(np.log(0.2), np.log(20.0), nc))
    trial = size[:, None] * np.stack([np.cos(alpha), np.sin(alpha)], -1)
    old = 0.5 * trial * rng.uniform(0.0, 1.0, (nc, 1))
    return gap, (trial - old) / EPS, old


@pytest.mark.parametrize("theta", [0.0, 0.7])
@pytest.mark.parametrize("name", LAWS)
def test_fast_path_agrees_with_full_grid(name, theta):
    law = make_law(name, theta)
    rng = np.random.default_rng(11)
    gap, slip, old = trials(law, rng)
    fast, full = both_paths(gap, slip, old, law, EPS, EPS)
    assert_same(fast, full)
    counts = np.bincount(fast.status, minlength=3)
    assert counts[OPEN] == 20 and counts[STICK] > 10 and counts[SLIP] > 100


@pytest.mark.parametrize("name", LAWS)
def test_fast_path_on_the_limit_surface(name):
    """Trials on the limit (to rounding): slip branch where the node slipped before, stick
    branch elsewhere (the tie-break of ``slipping_before``), same on both paths."""
    law = make_law(name, 0.3)
    rng = np.random.default_rng(12)
    nc = 60
    alpha = rng.uniform(-np.pi, np.pi, nc)
    alpha[:8] = law.theta + 0.5 * np.pi * np.arange(-4, 4)  # on the axes
    gap = -rng.uniform(1e-3, 1e-2, nc)
    p = -EPS * gap
    size = (1.0 - 1e-14) * p * law.f(alpha)  # on the limit to rounding, not beyond it
    traction = size[:, None] * np.stack([np.cos(alpha), np.sin(alpha)], -1)
    before = np.arange(nc) % 2 == 0
    args = (gap, np.zeros((nc, 2)), traction, law, EPS, EPS)
    fast, full = both_paths(*args, slipping_before=before)
    assert_same(fast, full)
    np.testing.assert_array_equal(fast.status, np.where(before, SLIP, STICK))
    np.testing.assert_allclose(fast.traction, traction, rtol=1e-9, atol=1e-12)
    stick_tangent = np.broadcast_to(EPS * np.eye(2), (nc, 2, 2))
    np.testing.assert_array_equal(fast.dT_dslip[~before], stick_tangent[~before])


def on_return(law, trial, traction, p):
    """|T| = p f(α_T) and trial − T = ε Δγ m(β(α_T)) with Δγ ≥ 0 (law in global axes)."""
    alpha = np.arctan2(traction[:, 1], traction[:, 0])
    np.testing.assert_allclose(np.hypot(*traction.T), p * law.f(alpha), rtol=1e-12)
    beta = law.slip_direction(alpha)
    m = np.stack([np.cos(beta), np.sin(beta)], -1)
    a = trial - traction
    np.testing.assert_allclose(a[:, 0] * m[:, 1] - a[:, 1] * m[:, 0], 0.0, atol=1e-10)
    assert np.all(np.sum(a * m, -1) > 0.0)


@pytest.mark.parametrize("name", ["thin-associated", "thin-p1", "thin-power-0.98"])
def test_fallback_to_the_far_cells_is_taken_and_right(name):
    """Far outside a thin ellipse near 45°, the return lies near the tip α ≈ 0, many
    cells away from α_trial: those nodes must reach the far band and still return."""
    law = make_law(name, 0.0)
    nc = 16
    alpha = np.linspace(0.6, 1.0, nc)
    p = np.full(nc, 0.5)
    trial = 50.0 * (p * law.f(alpha))[:, None] * np.stack([np.cos(alpha), np.sin(alpha)], -1)
    _, todo = return_map.solve_on_grid(law, trial, p, 32, return_map.COARSE_BANDS[0])
    assert todo.all()  # not in the cells near α_trial: the far band is searched
    fast, full = both_paths(-p / EPS, trial / EPS, np.zeros((nc, 2)), law, EPS, EPS)
    assert_same(fast, full)
    assert np.all(fast.status == SLIP)
    on_return(law, trial, fast.traction, p)
    alpha_return = np.arctan2(fast.traction[:, 1], fast.traction[:, 0])
    assert np.all(np.abs(alpha_return - alpha) > 5 * np.pi / 32)


def test_fast_path_is_taken_in_sliding():
    """Sliding on a moderately anisotropic law: just beyond the limit every node returns
    in the centre cell, after a whole step within the first band, to the roots of the
    whole grid."""
    law = make_law("elliptic-p0.5", 0.5)
    rng = np.random.default_rng(13)
    nc = 100
    alpha = rng.uniform(-np.pi, np.pi, nc)
    p = rng.uniform(0.1, 1.0, nc)
    trial = 1.1 * (p * law.f(alpha))[:, None] * np.stack([np.cos(alpha), np.sin(alpha)], -1)
    rot = np.array(
        [[np.cos(law.theta), -np.sin(law.theta)], [np.sin(law.theta), np.cos(law.theta)]]
    )
    trial_law = trial @ rot
    s_fast, todo = return_map.solve_on_grid(law, trial_law, p, 32, (0, 0))
    assert not todo.any()
    s_full = return_map.solve_slip(law, trial_law, p, nearest_cells_first=False)
    np.testing.assert_allclose(s_fast, s_full, rtol=0.0, atol=1e-14)
    # a whole sliding step (slip of 4 times the limit force along β from the limit):
    # the return is within the first band
    beta = law.slip_direction(alpha)
    step = 4.0 * (p * law.f(alpha))[:, None] * np.stack([np.cos(beta), np.sin(beta)], -1)
    trial_law = (trial / 1.1 + step) @ rot
    s_fast, todo = return_map.solve_on_grid(law, trial_law, p, 32, return_map.COARSE_BANDS[0])
    assert not todo.any()
    s_full = return_map.solve_slip(law, trial_law, p, nearest_cells_first=False)
    np.testing.assert_allclose(s_fast, s_full, rtol=0.0, atol=1e-14)


def test_no_nan_at_extreme_sizes():
    """Tiny and huge slip increments on a thin ellipse: finite on both paths."""
    law = make_law("thin-power-0.02", 0.4)
    rng = np.random.default_rng(14)
    for scale in (1e-12, 1.0, 1e9):
        gap, slip, old = trials(law, rng, 80)
        fast, full = both_paths(gap, scale * slip, old, law, EPS, EPS)
        assert_same(fast, full)
