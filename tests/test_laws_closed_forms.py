"""The paper's closed forms against the general route of eqn (29), and their identities."""

import numpy as np
import pytest

from fefric.laws import closed_forms as cf
from fefric.laws import law_from_table, point_rule

BETA = np.linspace(0.0, 2.0 * np.pi, 721)
TOL = 1e-12


def _ell(c1, c2, p, theta=0.0, n=None):
    table = {"limit": "elliptic", "c1": c1, "c2": c2, "potential": "elliptic", "p": p}
    if n is not None:
        table.update(limit="superelliptic", n=n)
    return law_from_table({**table, "theta": theta})


CLOSED_LAWS = {
    "coulomb": {"limit": "coulomb", "mu": 0.3},
    "elliptic_assoc": {"limit": "elliptic", "c1": 0.4, "c2": 0.2},
    "elliptic_p0": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": 0.0},
    "elliptic_p05": {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": 0.5},
    "elliptic_m005": {
        "limit": "elliptic",
        "c1": 1.0,
        "c2": 0.05,
        "potential": "elliptic",
        "p": 0.7,
    },
    "super_assoc_4": {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 4.0},
    "super_assoc_105": {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 1.05},
    "super_assoc_50": {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 50.0},
    "super_ell": {
        "limit": "superelliptic",
        "c1": 0.4,
        "c2": 0.2,
        "n": 4.0,
        "potential": "elliptic",
        "p": 0.3,
    },
    "super_ell_p1": {
        "limit": "superelliptic",
        "c1": 0.5,
        "c2": 0.1,
        "n": 1.5,
        "potential": "elliptic",
        "p": 1.0,
    },
    "asperity": {"limit": "asperity", "mu": 0.4, "phi": 0.6},
}


@pytest.mark.parametrize("name", list(CLOSED_LAWS))
@pytest.mark.parametrize("theta", [0.0, 0.7])
def test_closed_form_equals_general_route(name, theta):
    law = law_from_table({**CLOSED_LAWS[name], "theta": theta})
    closed = point_rule(law, BETA, "closed" if name != "asperity" else "auto")
    general = point_rule(law, BETA, "general")
    for key in ("t_n", "t_t", "f"):
        np.testing.assert_allclose(getattr(closed, key), getattr(general, key), rtol=0, atol=TOL)
    # α is determined to rounding where the map is well conditioned; compare T instead
    t_c = np.stack([np.cos(closed.alpha), np.sin(closed.alpha)]) * closed.f
    t_g = np.stack([np.cos(general.alpha), np.sin(general.alpha)]) * general.f
    np.testing.assert_allclose(t_c, t_g, rtol=0, atol=TOL)


@pytest.mark.parametrize("p", [0.0, 0.3, 0.5, 1.0])
def test_elliptic_46_47_55_against_general(p):
    c1, c2 = 0.4, 0.2
    law = _ell(c1, c2, p)
    rule = point_rule(law, BETA, "general")
    t_n, t_t = cf.elliptic_tn_tt(c1, c2, p, BETA)  # (46) with the sign of (31)
    np.testing.assert_allclose(t_n, rule.t_n, atol=TOL)
    np.testing.assert_allclose(t_t, rule.t_t, atol=TOL)
    np.testing.assert_allclose(cf.elliptic_dissipation(c1, c2, p, BETA), rule.d, atol=TOL)
    alpha = cf.elliptic_force_angle(c1, c2, p, BETA)  # (47)
    np.testing.assert_allclose(alpha, rule.alpha, atol=1e-11)
    # (47) literally: tan β = m^(−2p) tan α
    inner = np.abs(np.cos(BETA)) > 1e-3
    m = c2 / c1
    np.testing.assert_allclose(
        np.tan(BETA[inner]), m ** (-2 * p) * np.tan(rule.alpha[inner]), rtol=1e-9, atol=1e-12
    )


def test_printed_46_sign_is_opposite_to_31():
    """ERRATA §2: (46)₂ as printed is −t_t of (31)."""
    c1, c2, p = 0.4, 0.2, 0.5
    rule = point_rule(_ell(c1, c2, p), BETA, "general")
    m = c2 / c1
    r = np.sqrt(np.cos(BETA) ** 2 + (m ** (2 * p - 1) * np.sin(BETA)) ** 2)
    printed = c1 * (1 - m ** (2 * p)) * np.sin(BETA) * np.cos(BETA) / r
    np.testing.assert_allclose(printed + rule.t_t, 0.0, atol=TOL)
    assert np.max(np.abs(printed - rule.t_t)) > 0.05


@pytest.mark.parametrize("p", [0.0, 0.25, 0.5, 1.0])
@pytest.mark.parametrize("theta", [0.4, -1.1, 2.5])
def test_matrix_form_51_in_rotated_axes(p, theta):
    """(51) with C = Q C⁰ Qᵀ, M = Q M⁰ Qᵀ, Q = Q(θ) equals (45) in axes rotated by θ."""
    c1, c2 = 0.5, 0.15
    law = _ell(c1, c2, p, theta)
    v = np.stack([np.cos(BETA), np.sin(BETA)], axis=-1)
    expected = cf.elliptic_traction_matrix_form(c1, c2, p, theta, v)
    np.testing.assert_allclose(law.traction(BETA), expected, atol=TOL)
    np.testing.assert_allclose(law.traction(BETA, "general"), expected, atol=TOL)


@pytest.mark.parametrize("theta", [0.3, 1.9])
def test_p_half_is_zmitrowicz_52(theta):
    """p = ½: M = I and T = C v/|v|, eqn (52)."""
    c1, c2 = 0.4, 0.1
    q = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    c = q @ np.diag([c1, c2]) @ q.T
    speed = np.linspace(0.5, 3.0, BETA.size)
    v = speed[:, None] * np.stack([np.cos(BETA), np.sin(BETA)], axis=-1)
    expected = (v @ c.T) / np.linalg.norm(v, axis=-1)[:, None]
    law = _ell(c1, c2, 0.5, theta)
    np.testing.assert_allclose(law.traction(BETA), expected, atol=TOL)
    np.testing.assert_allclose(law.traction(BETA, "general"), expected, atol=TOL)


@pytest.mark.parametrize(
    "table",
    [
        {"limit": "elliptic", "c1": 0.4, "c2": 0.2},
        {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "elliptic", "p": 1.0},
        {"limit": "elliptic", "c1": 0.4, "c2": 0.2, "potential": "power", "p": 1.0},
        {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 4.0},
        {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 1.5, "potential": "power", "p": 1.0},
        {"limit": "fourier", "a": [1.0, 0.1, 0.02]},
    ],
)
def test_p_one_is_normality(table):
    """p = 1: the slip is normal to the limit curve, β = α − arctan(f′/f)."""
    law = law_from_table({**table, "theta": 0.2})
    rule = point_rule(law, BETA)
    local = rule.alpha - 0.2
    lim = law.limit
    expected = rule.alpha - np.arctan(lim.df(local) / lim.f(local))
    np.testing.assert_allclose(expected, BETA, atol=1e-11)


def _superelliptic_dissipation_61(c1, c2, n, v):
    e = n / (n - 1.0)
    return (np.abs(c1 * v[..., 0]) ** e + np.abs(c2 * v[..., 1]) ** e) ** (1.0 / e)


def _grad(fun, v, h=1e-6):
    out = np.empty_like(v)
    for i in range(2):
        dv = np.zeros(2)
        dv[i] = h
        out[..., i] = (fun(v + dv) - fun(v - dv)) / (2 * h)
    return out


@pytest.mark.parametrize("n", [1.5, 2.0, 4.0, 10.0])
def test_superelliptic_63_64_62(n):
    c1, c2 = 0.4, 0.2
    beta = BETA[(np.abs(np.cos(BETA)) > 1e-2) & (np.abs(np.sin(BETA)) > 1e-2)]
    law = law_from_table({"limit": "superelliptic", "c1": c1, "c2": c2, "n": n})
    general = law.traction(beta, "general")
    tx, ty = cf.superelliptic_associated_traction(c1, c2, n, beta)  # (63)
    np.testing.assert_allclose(np.stack([tx, ty], -1), general, atol=TOL)
    alpha = cf.superelliptic_associated_force_angle(c1, c2, n, beta)  # (64)
    np.testing.assert_allclose(
        np.abs(np.tan(beta)), (c1 / c2) ** n * np.abs(np.tan(alpha)) ** (n - 1), rtol=1e-9
    )
    v = np.stack([np.cos(beta), np.sin(beta)], -1)
    d61 = _superelliptic_dissipation_61(c1, c2, n, v)
    np.testing.assert_allclose(d61, np.sum(general * v, -1), atol=TOL)
    np.testing.assert_allclose(cf.superelliptic_associated_dissipation(c1, c2, n, beta), d61)
    grad = _grad(lambda w: _superelliptic_dissipation_61(c1, c2, n, w), v)  # (62)
    np.testing.assert_allclose(grad, general, atol=1e-8)


def _d66(c1, c2, n, p, v):
    m = c2 / c1
    r = (np.abs(v[..., 0]) ** n + m ** ((2 * p - 1) * n) * np.abs(v[..., 1]) ** n) ** (1 / n)
    return c1 * (v[..., 0] ** 2 + m ** (2 * p) * v[..., 1] ** 2) / r


@pytest.mark.parametrize(("n", "p"), [(4.0, 0.3), (2.0, 0.5), (3.0, 1.0), (1.5, 0.0), (2.0, 1.0)])
def test_66_is_a_potential_of_65_only_for_n2_p1(n, p):
    """ERRATA §1.11–12: D of (66) is T·v of (65), but ∂D/∂v = T only when n = 2, p = 1."""
    c1, c2 = 0.4, 0.2
    beta = BETA[(np.abs(np.cos(BETA)) > 1e-2) & (np.abs(np.sin(BETA)) > 1e-2)]
    v = np.stack([np.cos(beta), np.sin(beta)], -1)
    t = np.stack(cf.superelliptic_elliptic_traction(c1, c2, n, p, beta), -1)
    np.testing.assert_allclose(t, _ell(c1, c2, p, n=n).traction(beta, "general"), atol=TOL)
    d = _d66(c1, c2, n, p, v)
    np.testing.assert_allclose(d, np.sum(t * v, -1), atol=TOL)
    np.testing.assert_allclose(d, cf.superelliptic_elliptic_dissipation(c1, c2, n, p, beta))
    # on F = 0: the corrected (65) lies on the superellipse (58)
    np.testing.assert_allclose(np.abs(t[:, 0] / c1) ** n + np.abs(t[:, 1] / c2) ** n, 1.0)
    mismatch = np.max(np.abs(_grad(lambda w: _d66(c1, c2, n, p, w), v) - t))
    if (n, p) == (2.0, 1.0):
        assert mismatch < 1e-8
    else:
        assert mismatch > 1e-2


def test_superelliptic_n2_reduces_to_elliptic():
    for p in (0.0, 0.4, 1.0):
        a = cf.superelliptic_elliptic_traction(0.4, 0.2, 2.0, p, BETA)
        b = cf.elliptic_traction(0.4, 0.2, p, BETA)
        np.testing.assert_allclose(a, b, atol=1e-15)
    a = cf.superelliptic_associated_traction(0.4, 0.2, 2.0, BETA)
    np.testing.assert_allclose(a, cf.elliptic_traction(0.4, 0.2, 1.0, BETA), atol=1e-15)


@pytest.mark.parametrize("name", ["elliptic_p05", "super_ell", "asperity", "super_assoc_4"])
def test_objectivity_53_54(name):
    """T(Q v; θ + ψ) = Q T(v; θ): rotating the frame rotates the force."""
    psi = 0.83
    q = np.array([[np.cos(psi), -np.sin(psi)], [np.sin(psi), np.cos(psi)]])
    law = law_from_table({**CLOSED_LAWS[name], "theta": 0.3})
    rotated = law_from_table({**CLOSED_LAWS[name], "theta": 0.3 + psi})
    np.testing.assert_allclose(rotated.traction(BETA + psi), law.traction(BETA) @ q.T, atol=TOL)
