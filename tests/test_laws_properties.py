"""Invariants over random admissible parameters (fixed seeds), extremes, convexity of g."""

import warnings

import numpy as np
import pytest

from fefric.errors import InputError
from fefric.laws import admissible_p, law_from_table, point_rule
from fefric.laws.limits import Elliptic, Fourier, Superelliptic

BETA = np.linspace(0.0, 2.0 * np.pi, 181)


def _random_tables(rng, count):
    tables = []
    while len(tables) < count:
        kind = rng.integers(6)
        c1 = rng.uniform(0.05, 1.0)
        m = np.exp(rng.uniform(np.log(0.05), 0.0))
        p = rng.uniform(0.0, 1.0)
        n = np.exp(rng.uniform(0.0, np.log(50.0)))
        if kind == 0:
            t = {"limit": "elliptic", "c1": c1, "c2": m * c1, "potential": "elliptic", "p": p}
        elif kind == 1:
            t = {"limit": "superelliptic", "c1": c1, "c2": m * c1, "n": max(n, 1.05)}
        elif kind == 2:
            t = {"limit": "superelliptic", "c1": c1, "c2": m * c1, "n": max(n, 1.05)}
            t.update(potential="elliptic", p=p)
        elif kind == 3:
            a0 = rng.uniform(0.2, 2.0)
            t = {"limit": "fourier", "a": [a0, *(a0 * rng.uniform(-0.15, 0.15, 2))]}
            t.update(potential="power", p=p)
        elif kind == 4:
            mu = rng.uniform(0.05, 1.5)
            t = {"limit": "asperity", "mu": mu, "phi": rng.uniform(0, 0.9 * np.arctan(1 / mu))}
        else:
            mu = rng.uniform(0.05, 1.0)
            top = 0.9 * np.arctan(1 / mu)
            t = {"limit": "asperity", "mu": mu, "phi1": rng.uniform(0, top)}
            t["phi2"] = rng.uniform(0, top)
        t["theta"] = rng.uniform(-np.pi, np.pi)
        try:
            law_from_table(t)
        except InputError:
            continue  # e.g. a non-convex power potential: outside the model
        tables.append(t)
    return tables


TABLES = _random_tables(np.random.default_rng(20240611), 36)


@pytest.mark.parametrize("table", TABLES, ids=[f"{t['limit']}-{i}" for i, t in enumerate(TABLES)])
def test_rule_invariants(table):
    law = law_from_table(table)
    rng = np.random.default_rng(7)
    beta = np.concatenate([BETA, rng.uniform(-20.0, 20.0, 60)])
    r = point_rule(law, beta)
    for name in ("alpha", "f", "g", "t_n", "t_t", "delta", "d", "vbar"):
        assert np.all(np.isfinite(getattr(r, name))), name
    # |T| = N f(α): the force is on the limit surface
    np.testing.assert_allclose(np.hypot(r.t_n, r.t_t), law.f(r.alpha), rtol=1e-10)
    np.testing.assert_allclose(r.f, law.f(r.alpha), rtol=1e-10)
    # D ≥ 0 (strictly: t_n = f cos δ > 0), δ ∈ (−π/2, π/2), α on β's branch
    assert np.all(r.d > 0.0)
    assert np.all(np.abs(r.delta) < 0.5 * np.pi)
    np.testing.assert_allclose(r.alpha - r.beta, r.delta, atol=1e-15)
    np.testing.assert_allclose(r.t_t, r.t_n * np.tan(r.delta), atol=1e-10)  # (31)₂
    np.testing.assert_array_equal(r.d, r.t_n)
    np.testing.assert_allclose(r.vbar * r.d, 1.0, rtol=1e-15)
    # the force direction is consistent with the traction vector
    t = law.traction(beta)
    np.testing.assert_allclose(t[:, 0], r.f * np.cos(r.alpha), atol=1e-12)
    np.testing.assert_allclose(t[:, 1], r.f * np.sin(r.alpha), atol=1e-12)
    # round trip β → α → β (the explicit map α → β of eqn 29 is well conditioned)
    np.testing.assert_allclose(law.slip_direction(r.alpha), beta, atol=1e-9)
    # α → β → α: exact where dβ/dα is not tiny; where the map is numerically flat
    # (flat faces, ERRATA §3.6) the result is some α of the same fibre β(α)
    alpha = beta
    back = law.force_direction(law.slip_direction(alpha))
    h = 1e-6
    slope = (law.slip_direction(alpha + h) - law.slip_direction(alpha - h)) / (2 * h)
    good = slope > 1e-3
    np.testing.assert_allclose(back[good], alpha[good], atol=1e-9)
    np.testing.assert_allclose(law.slip_direction(back), law.slip_direction(alpha), atol=1e-9)


@pytest.mark.parametrize("theta", [0.0, 0.4])
@pytest.mark.parametrize(
    "table",
    [
        {"limit": "elliptic", "c1": 1.0, "c2": 0.05, "potential": "elliptic", "p": 0.0},
        {"limit": "elliptic", "c1": 1.0, "c2": 0.05, "potential": "elliptic", "p": 1.0},
        {"limit": "elliptic", "c1": 1.0, "c2": 0.05, "potential": "elliptic", "p": 0.5},
        {"limit": "elliptic", "c1": 1.0, "c2": 0.05, "potential": "power", "p": 1.0},
        {"limit": "elliptic", "c1": 1.0, "c2": 0.05, "potential": "power", "p": 0.0},
        {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 1.05},
        {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 1.0},
        {"limit": "superelliptic", "c1": 0.4, "c2": 0.2, "n": 50.0},
        {"limit": "superelliptic", "c1": 1.0, "c2": 0.05, "n": 10.0},
        {"limit": "superelliptic", "c1": 1, "c2": 0.05, "n": 50, "potential": "elliptic", "p": 0},
        {"limit": "superelliptic", "c1": 1, "c2": 0.05, "n": 1.05, "potential": "elliptic", "p": 1},
        {"limit": "fourier", "a": [2.0, 0.0, 0.5], "potential": "power", "p": 0.1875},
        {"limit": "fourier", "a": [2.0, 0.0, 0.5], "potential": "power", "p": 0.0},
        {"limit": "asperity", "mu": 1.5, "phi": 0.9 * np.arctan(1 / 1.5)},
        {"limit": "asperity", "mu": 0.3, "phi": 0.0},
        {"limit": "asperity", "mu": 0.5, "phi1": 0.9, "phi2": 0.05},
    ],
)
def test_extremes_without_nan(table, theta):
    law = law_from_table({**table, "theta": theta})
    axes = np.arange(-4, 9) * 0.5 * np.pi
    half = np.pi / 2
    near = np.array([half, np.nextafter(half, 4), np.nextafter(half, 0), np.pi, 2 * np.pi])
    ulp4 = [half + k * np.spacing(half) for k in (-4, -3, 3, 4)]
    beta = np.concatenate([axes, near, ulp4, -near]) + theta
    for method in ("auto", "general"):
        r = point_rule(law, beta, method)
        for name in ("alpha", "f", "g", "t_n", "t_t", "delta", "d", "vbar"):
            assert np.all(np.isfinite(getattr(r, name))), (method, name)
        assert np.all(r.d > 0)
        np.testing.assert_allclose(np.hypot(r.t_n, r.t_t), law.f(r.alpha), rtol=1e-9)
    if table["limit"] != "asperity" or "phi" in table:
        # symmetric laws: on an orthotropy axis the force is along the slip, exactly
        on = point_rule(law, axes + theta)
        np.testing.assert_array_equal(on.delta, 0.0)
        np.testing.assert_array_equal(on.alpha, axes + theta)


def _errata_interval(m):
    rho = (1 + m**2) / (1 - m**2)
    disc = 9 - 8 * rho**2
    if disc <= 0:
        return None
    return 0.5 * (1 - np.sqrt(disc)), 0.5 * (1 + np.sqrt(disc))


@pytest.mark.parametrize("m", [0.02, 0.05, 0.1, 0.15, 0.17, 0.2, 0.5])
def test_convexity_interval_of_errata_2(m):
    """g = f^p of the ellipse is non-convex exactly on (p−, p+), ERRATA §2."""
    intervals = admissible_p(Elliptic(1.0, m))
    bad = _errata_interval(m)
    if bad is None:
        assert intervals == [(0.0, 1.0)]
        return
    (lo1, hi1), (lo2, hi2) = intervals
    assert (lo1, hi2) == (0.0, 1.0)
    assert hi1 == pytest.approx(bad[0], abs=1e-7)
    assert lo2 == pytest.approx(bad[1], abs=1e-7)
    mid = 0.5 * (bad[0] + bad[1])
    with pytest.raises(InputError, match="admissible p"):
        law_from_table({"limit": "elliptic", "c1": 1.0, "c2": m, "potential": "power", "p": mid})


@pytest.mark.parametrize("n", [1.0, 1.3, 1.9])
def test_admissible_p_of_a_superellipse_with_tips(n):
    """n < 2: f″ = −∞ at the tips. The scan stays finite there (no 0 · ∞ at p = 0) and
    admits both ends, g = 1 (the circle) and g = f (the convex superellipse itself)."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        intervals = admissible_p(Superelliptic(0.4, 0.2, n))
    assert intervals[0][0] == 0.0 and intervals[-1][1] == 1.0


def test_non_empty_iff_m_below_3_minus_2_sqrt2():
    edge = 3 - 2 * np.sqrt(2)
    assert _errata_interval(edge * 0.999) is not None
    assert _errata_interval(edge * 1.001) is None


def test_p_max_of_fig10_and_71():
    """ERRATA §3.5: p_max = 3/16 for a = (2, 0, 0.5); (a1 − a2)/(16 a2) for (71)."""
    (lo, hi), *rest = admissible_p(Fourier((2.0, 0.0, 0.5)))
    assert not rest and lo == 0.0
    assert hi == pytest.approx(3 / 16, abs=1e-8)
    a1, a2 = 0.1, 0.035
    (lo, hi), *rest = admissible_p(Fourier((a1, 0.0, a2)))
    assert not rest and lo == 0.0
    assert hi == pytest.approx((a1 - a2) / (16 * a2), abs=1e-8)
    for p in (0.05, 0.09):  # ERRATA §3.7: convex examples
        law_from_table({"limit": "fourier", "a": [a1, 0.0, a2], "potential": "power", "p": p})
