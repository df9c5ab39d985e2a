"""The paper's closed-form sliding rules, per unit normal force, in the law's axes.

Each returns the force components (T_x, T_y)/N for slip directions β
(v = (cos β, sin β)); the dissipation per unit N and unit speed is then
d̃(β) = T·v/N (eqns 30, 40). ERRATA §1.11–12 and §2 corrections are applied.
"""

import numpy as np

from ._numerics import cos_sin

__all__ = [
    "coulomb_traction",
    "elliptic_traction",
    "elliptic_tn_tt",
    "elliptic_force_angle",
    "elliptic_traction_matrix_form",
    "elliptic_dissipation",
    "superelliptic_associated_traction",
    "superelliptic_associated_force_angle",
    "superelliptic_associated_dissipation",
    "superelliptic_elliptic_traction",
    "superelliptic_elliptic_dissipation",
]


def _dir(beta):
    return cos_sin(beta)


def coulomb_traction(mu, beta):
    """Isotropic Coulomb: T/N = μ (cos β, sin β)."""
    vx, vy = _dir(beta)
    return mu * vx, mu * vy


def elliptic_traction(c1, c2, p, beta):
    """Eqn (45): T_x = c1 cos β / R, T_y = c1 m^(2p) sin β / R.

    R = [cos²β + (m^(2p−1) sin β)²]^½.
    """
    vx, vy = _dir(beta)
    m = c2 / c1
    r = np.sqrt(vx**2 + (m ** (2 * p - 1) * vy) ** 2)
    return c1 * vx / r, c1 * m ** (2 * p) * vy / r


def elliptic_tn_tt(c1, c2, p, beta):
    """Eqn (46) with the sign of t_t fixed by (31) (ERRATA §2): (t_n, t_t)."""
    vx, vy = _dir(beta)
    m = c2 / c1
    r = np.sqrt(vx**2 + (m ** (2 * p - 1) * vy) ** 2)
    t_n = c1 * (vx**2 + m ** (2 * p) * vy**2) / r
    t_t = -c1 * (1 - m ** (2 * p)) * vx * vy / r
    return t_n, t_t


def elliptic_force_angle(c1, c2, p, beta):
    """Eqn (47): tan β = m^(−2p) tan α, α in the quadrant of β (same 2π branch)."""
    beta = np.asarray(beta, dtype=float)
    m = c2 / c1
    alpha = np.arctan2(m ** (2 * p) * np.sin(beta), np.cos(beta))
    return beta + ((alpha - beta + np.pi) % (2 * np.pi) - np.pi)


def elliptic_traction_matrix_form(c1, c2, p, theta, v):
    """Eqn (51) in a frame rotated by θ from the orthotropy axes (eqns 48–50).

    T = N C M v / [vᵀ M² v]^½ with C = Q C⁰ Qᵀ, M = Q M⁰ Qᵀ, Q = Q(θ) (ERRATA §3.2).
    ``v`` has shape (..., 2) in the rotated frame; returns T/N of the same shape.
    """
    m = c2 / c1
    q = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
    c = q @ np.diag([c1, c2]) @ q.T
    mm = q @ np.diag([1.0, m ** (2 * p - 1)]) @ q.T
    v = np.asarray(v, dtype=float)
    num = v @ (c @ mm).T
    den = np.sqrt(np.einsum("...i,ij,...j->...", v, mm @ mm, v))
    return num / den[..., None]


def elliptic_dissipation(c1, c2, p, beta):
    """Eqn (55): d̃(β) = c1 (cos²β + m^(2p) sin²β) / [cos²β + (m^(2p−1) sin β)²]^½."""
    return elliptic_tn_tt(c1, c2, p, beta)[0]


def _power_ratio(a, b, e):
    """(a/M)^e, (b/M)^e with M = max(a, b), and the limit e → ∞ (n = 1)."""
    big = np.maximum(np.maximum(a, b), np.finfo(float).tiny)
    if np.isinf(e):
        return (a >= big).astype(float), (b >= big).astype(float)
    return (a / big) ** e, (b / big) ** e


def superelliptic_associated_traction(c1, c2, n, beta):
    """Eqn (63) with signs from (62): the associated rule of the superellipse (58).

    T_x = c1 sgn(v_x) |c1 v_x|^(1/(n−1)) / [|c1 v_x|^(n/(n−1)) + |c2 v_y|^(n/(n−1))]^(1/n).
    Evaluated scale-free (divided through by max(|c1 v_x|, |c2 v_y|)); n = 1 is the limit
    (the force sits in a corner of the rhombus).
    """
    vx, vy = _dir(beta)
    a, b = np.abs(c1 * vx), np.abs(c2 * vy)
    e = np.inf if n == 1 else 1.0 / (n - 1.0)
    ra, rb = _power_ratio(a, b, e)
    if np.isinf(e):
        den = np.maximum(ra, rb)
    else:
        den = (ra**n + rb**n) ** (1.0 / n)
    return c1 * np.sign(vx) * ra / den, c2 * np.sign(vy) * rb / den


def superelliptic_associated_force_angle(c1, c2, n, beta):
    """Eqn (64): |tan β| = (c1/c2)ⁿ |tan α|^(n−1), α in the quadrant of β."""
    tx, ty = superelliptic_associated_traction(c1, c2, n, beta)
    beta = np.asarray(beta, dtype=float)
    alpha = np.arctan2(ty, tx)
    return beta + ((alpha - beta + np.pi) % (2 * np.pi) - np.pi)


def superelliptic_associated_dissipation(c1, c2, n, beta):
    """Eqn (61): d̃ = [|c1 v_x|^(n/(n−1)) + |c2 v_y|^(n/(n−1))]^((n−1)/n)."""
    vx, vy = _dir(beta)
    a, b = np.abs(c1 * vx), np.abs(c2 * vy)
    if n == 1:
        return np.maximum(a, b)
    big = np.maximum(a, b)
    q = n / (n - 1.0)
    return big * ((a / big) ** q + (b / big) ** q) ** (1.0 / q)


def superelliptic_elliptic_traction(c1, c2, n, p, beta):
    """Eqn (65) as corrected (ERRATA §1.11): the superellipse (58) with the potential (42)₂.

    T_x = c1 v_x / R, T_y = c1 m^(2p) v_y / R, R = [|v_x|ⁿ + m^((2p−1)n) |v_y|ⁿ]^(1/n).
    """
    vx, vy = _dir(beta)
    m = c2 / c1
    r = (np.abs(vx) ** n + m ** ((2 * p - 1) * n) * np.abs(vy) ** n) ** (1.0 / n)
    return c1 * vx / r, c1 * m ** (2 * p) * vy / r


def superelliptic_elliptic_dissipation(c1, c2, n, p, beta):
    """Eqn (66) as corrected (ERRATA §1.12): d̃ = c1 (v_x² + m^(2p) v_y²) / R."""
    vx, vy = _dir(beta)
    m = c2 / c1
    r = (np.abs(vx) ** n + m ** ((2 * p - 1) * n) * np.abs(vy) ** n) ** (1.0 / n)
    return c1 * (vx**2 + m ** (2 * p) * vy**2) / r
