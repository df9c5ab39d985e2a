"""The asperity model of orthotropic friction, section 2, eqns (1)–(23).

Wedge asperities of angles φ1, φ2 against isotropic springs sliding with friction μ.
All functions are explicit in the slip direction β (in the law's axes) and accept
complex β, so that their derivatives can be taken by the complex step.
With ERRATA §1 items 1, 3, 4, 5, 6.
"""

import numpy as np

__all__ = [
    "face_force_ratios",
    "two_face_force_ratios",
    "friction_coefficients",
    "force_angle",
    "principal_coefficients",
    "principal_ratio",
    "ellipse_fit",
    "critical_mu",
]


def face_force_ratios(mu, phi, beta):
    """(H_x, H_y) = (R_x, R_y)/R_z for one wedge face of angle φ, eqn (7) (ERRATA §1.1).

    H_x = (sin φ S + μ cos β)/(cos φ S − μ tan φ cos β), H_y = μ sin β/(cos φ S − μ tan φ cos β),
    S = √(1 + tan²φ cos²β). A negative φ is the opposite face.
    """
    cb, sb = np.cos(beta), np.sin(beta)
    s = np.sqrt(1.0 + np.tan(phi) ** 2 * cb**2)
    den = np.cos(phi) * s - mu * np.tan(phi) * cb
    return (np.sin(phi) * s + mu * cb) / den, mu * sb / den


def two_face_force_ratios(mu, phi1, phi2, beta):
    """(T_x, T_y)/N of springs on both faces, eqns (8), (9) with λ = tan φ2 / tan φ1.

    The weights λ/(λ+1), 1/(λ+1) are the fractions s1/(s1+s2), s2/(s1+s2) of the
    asperity period covered by each face (ERRATA §1.4).
    """
    t1, t2 = np.tan(phi1), np.tan(phi2)
    w1 = 0.5 if t1 + t2 == 0.0 else t2 / (t1 + t2)
    hx1, hy1 = face_force_ratios(mu, phi1, beta)
    hx2, hy2 = face_force_ratios(mu, -phi2, beta)
    return w1 * hx1 + (1.0 - w1) * hx2, w1 * hy1 + (1.0 - w1) * hy2


def friction_coefficients(mu, phi, beta):
    """(μ_x, μ_y) of the symmetric model φ1 = φ2 = φ, eqn (11) (ERRATA §1.5)."""
    cb, sb = np.cos(beta), np.sin(beta)
    s = np.sqrt(1.0 + np.tan(phi) ** 2 * cb**2)
    den = 1.0 - np.sin(phi) ** 2 * sb**2 - mu**2 * np.tan(phi) ** 2 * cb**2
    return mu * cb / np.cos(phi) * s / den, mu * sb * np.cos(phi) * s / den


def force_angle(phi, beta):
    """α(β) of the symmetric model, eqn (12): tan α = cos²φ tan β (same quadrant as β)."""
    beta = np.asarray(beta, dtype=float)
    alpha = np.arctan2(np.cos(phi) ** 2 * np.sin(beta), np.cos(beta))
    return beta + ((alpha - beta + np.pi) % (2 * np.pi) - np.pi)


def principal_coefficients(mu, phi):
    """μ1 (α = β = 0) and μ2 (α = β = π/2), eqn (13)."""
    return mu / (1.0 - (1.0 + mu**2) * np.sin(phi) ** 2), mu / np.cos(phi)


def principal_ratio(mu, phi):
    """μ2/μ1 = (1 + μ²) cos φ − μ²/cos φ ≤ 1, eqn (14)."""
    return (1.0 + mu**2) * np.cos(phi) - mu**2 / np.cos(phi)


def ellipse_fit(mu, phi):
    """The fitted elliptic law of eqns (20)–(23): (c1, c2, p) = (μ1, μ2, p).

    p = ln cos φ / ln[(1 + μ²) cos φ − μ²/cos φ], eqn (23); its limit at φ → 0 is
    1/(1 + 2μ²) (ERRATA §3.10).

    >>> c1, c2, p = ellipse_fit(0.3, 0.0)
    >>> round(p, 12) == round(1 / (1 + 2 * 0.3**2), 12)
    True
    """
    mu1, mu2 = principal_coefficients(mu, phi)
    # both logarithms are log1p of small numbers for small φ: cos φ − 1 = −2 sin²(φ/2),
    # μ2/μ1 − 1 = (cos φ − 1) − μ² sin²φ / cos φ (no cancellation)
    cos_m1 = -2.0 * np.sin(0.5 * phi) ** 2
    ratio_m1 = cos_m1 - mu**2 * np.sin(phi) ** 2 / np.cos(phi)
    if abs(phi) < 1e-100:  # 0/0 at φ = 0 (and φ² underflows): the limit, error O(φ²)
        p = 1.0 / (1.0 + 2.0 * mu**2)
    else:
        p = np.log1p(cos_m1) / np.log1p(ratio_m1)
    return float(mu1), float(mu2), float(p)


def critical_mu(phi, beta=None):
    """μ_cr: eqn (5) for a given β, eqn (6) = cot φ for all β."""
    if beta is None:
        return np.inf if phi == 0 else 1.0 / np.tan(abs(phi))
    return np.cos(phi) ** 2 / np.sin(phi) * np.sqrt(1.0 / np.cos(beta) ** 2 + np.tan(phi) ** 2)
