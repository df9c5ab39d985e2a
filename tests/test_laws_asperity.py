"""The asperity model of section 2: eqns (2)–(23) against each other (ERRATA §1.1–1.6)."""

import numpy as np
import pytest

from fefric.laws import asperity, law_from_table, point_rule
from fefric.laws.limits import AsperityLimit

BETA = np.linspace(0.0, 2.0 * np.pi, 361)
CASES = [(0.25, 0.3), (0.75, 0.6), (1.5, 0.9 * np.arctan(1 / 1.5)), (0.1, 1.2)]


def _force_balance(mu, phi, beta):
    """(R_x, R_y)/R_z from eqns (1), (2) directly: β₀ from tan β₀ = tan β cos φ."""
    beta0 = np.arctan2(np.sin(beta) * np.cos(phi), np.cos(beta))
    t_xi, t_eta = mu * np.cos(beta0), mu * np.sin(beta0)
    r_z = np.cos(phi) - t_xi * np.sin(phi)
    return (np.sin(phi) + t_xi * np.cos(phi)) / r_z, t_eta / r_z


@pytest.mark.parametrize(("mu", "phi"), CASES)
def test_face_ratios_7_equal_force_balance_2(mu, phi):
    for face in (phi, -phi):
        np.testing.assert_allclose(
            asperity.face_force_ratios(mu, face, BETA), _force_balance(mu, face, BETA), atol=1e-13
        )


@pytest.mark.parametrize(("mu", "phi"), CASES)
def test_11_equals_12_with_19_and_two_faces(mu, phi):
    mux, muy = asperity.friction_coefficients(mu, phi, BETA)  # (11)
    alpha = asperity.force_angle(phi, BETA)  # (12)
    f = AsperityLimit(mu, phi).f(alpha)  # (19)
    np.testing.assert_allclose(mux, f * np.cos(alpha), atol=1e-13)
    np.testing.assert_allclose(muy, f * np.sin(alpha), atol=1e-13)
    gap = (np.arctan2(muy, mux) - alpha + np.pi) % (2 * np.pi) - np.pi
    np.testing.assert_allclose(gap, 0.0, atol=1e-12)
    two = asperity.two_face_force_ratios(mu, phi, phi, BETA)  # (8), (9), φ1 = φ2
    np.testing.assert_allclose(two, (mux, muy), atol=1e-13)
    # the law's own rule vs the general route (19) + (15)
    law = law_from_table({"limit": "asperity", "mu": mu, "phi": phi})
    own, general = point_rule(law, BETA), point_rule(law, BETA, "general")
    np.testing.assert_allclose(own.t_n, general.t_n, atol=1e-12)
    np.testing.assert_allclose(own.t_t, general.t_t, atol=1e-12)


@pytest.mark.parametrize(("mu", "phi"), CASES)
def test_principal_coefficients_13_14(mu, phi):
    mu1, mu2 = asperity.principal_coefficients(mu, phi)
    assert mu1 == pytest.approx(mu / (1 - (1 + mu**2) * np.sin(phi) ** 2), rel=1e-14)
    assert mu2 == pytest.approx(mu / np.cos(phi), rel=1e-14)
    mux, muy = asperity.friction_coefficients(mu, phi, np.array([0.0, 0.5 * np.pi]))
    assert mux[0] == pytest.approx(mu1, rel=1e-13)
    assert muy[1] == pytest.approx(mu2, rel=1e-13)
    ratio = (1 + mu**2) * np.cos(phi) - mu**2 / np.cos(phi)
    assert asperity.principal_ratio(mu, phi) == pytest.approx(mu2 / mu1, rel=1e-13)
    assert ratio == pytest.approx(mu2 / mu1, rel=1e-13)
    assert ratio <= 1.0


@pytest.mark.parametrize(("mu", "phi"), CASES)
def test_p_of_23_reproduces_the_rule_22(mu, phi):
    c1, c2, p = asperity.ellipse_fit(mu, phi)
    assert (c1, c2) == pytest.approx(asperity.principal_coefficients(mu, phi), rel=1e-14)
    # (22): tan α = (μ2/μ1)^(2p) tan β = cos²φ tan β
    assert (c2 / c1) ** (2 * p) == pytest.approx(np.cos(phi) ** 2, rel=1e-12)
    fitted = law_from_table(
        {"limit": "elliptic", "c1": c1, "c2": c2, "potential": "elliptic", "p": p}
    )
    np.testing.assert_allclose(
        fitted.force_direction(BETA), asperity.force_angle(phi, BETA), atol=1e-12
    )


@pytest.mark.parametrize("mu", [0.1, 0.5, 1.5])
def test_23_limit_at_phi_zero(mu):
    """ERRATA §3.10: p → 1/(1 + 2μ²) as φ → 0."""
    limit = 1.0 / (1.0 + 2.0 * mu**2)
    assert asperity.ellipse_fit(mu, 0.0)[2] == pytest.approx(limit, rel=1e-14)
    assert asperity.ellipse_fit(mu, 1e-4)[2] == pytest.approx(limit, abs=1e-7)
    assert asperity.ellipse_fit(mu, 1e-7)[2] == pytest.approx(limit, abs=1e-9)
    assert asperity.ellipse_fit(mu, 2e-6)[2] == pytest.approx(limit, abs=1e-9)


@pytest.mark.parametrize(("phi1", "phi2"), [(0.3, 0.6), (0.7, 0.1), (0.2, 1.0)])
def test_frictionless_asymmetric_surface_has_no_mean_force(phi1, phi2):
    """ERRATA §1.4: μ = 0 ⇒ conservative springs ⇒ mean tangential force 0 (λ = tan φ2/tan φ1)."""
    tx, ty = asperity.two_face_force_ratios(0.0, phi1, phi2, BETA)
    np.testing.assert_allclose(tx, 0.0, atol=1e-15)
    np.testing.assert_allclose(ty, 0.0, atol=1e-15)
    # the printed λ = tan φ1 / tan φ2 would not give zero
    lam = np.tan(phi1) / np.tan(phi2)
    printed = (lam * np.tan(phi1) - np.tan(phi2)) / (lam + 1)
    assert abs(printed) > 1e-2


@pytest.mark.parametrize("phi", [0.1, 0.5, 1.0, 1.4])
def test_admissibility_5_6(phi):
    beta = np.linspace(-0.5 * np.pi + 1e-3, 0.5 * np.pi - 1e-3, 2001)
    mu_cr = asperity.critical_mu(phi, beta)  # (5)
    assert np.min(mu_cr) == pytest.approx(1.0 / np.tan(phi), rel=1e-9)  # (6), at β = 0
    assert asperity.critical_mu(phi) == pytest.approx(1.0 / np.tan(phi), rel=1e-15)
    below = 0.999 / np.tan(phi)
    s = np.sqrt(1 + np.tan(phi) ** 2 * np.cos(BETA) ** 2)
    assert np.all(np.cos(phi) * s - below * np.tan(phi) * np.cos(BETA) > 0)  # (4)
    with pytest.raises(Exception, match="mu_cr"):
        law_from_table({"limit": "asperity", "mu": 1.0001 / np.tan(phi), "phi": phi})


def test_asymmetric_surface_rule():
    law = law_from_table({"limit": "asperity", "mu": 0.3, "phi1": 0.5, "phi2": 0.2})
    rule = point_rule(law, BETA)
    tx, ty = asperity.two_face_force_ratios(0.3, 0.5, 0.2, BETA)
    np.testing.assert_allclose(rule.t_n, tx * np.cos(BETA) + ty * np.sin(BETA), atol=1e-14)
    np.testing.assert_allclose(rule.f, law.f(rule.alpha), rtol=1e-10)
    # not symmetric under β → β + π (the limit surface loses central symmetry)
    i = np.argmin(np.abs(BETA - 0.0)), np.argmin(np.abs(BETA - np.pi))
    assert abs(rule.t_n[i[0]] - rule.t_n[i[1]]) > 1e-3
    # inverse map round trip α → β → α
    np.testing.assert_allclose(law.force_direction(law.slip_direction(BETA)), BETA, atol=1e-10)
