"""The sliding rule at a point for given slip directions β (eqns 29–32, 38–41)."""

from dataclasses import dataclass

import numpy as np

from ._numerics import snap_to_axes, wrap_pi

__all__ = ["PointRule", "point_rule", "inverse_rule"]


@dataclass(frozen=True)
class PointRule:
    """The fundamental quantities at slip directions β (global axes, radians).

    alpha : force direction, same 2π branch as β (ERRATA §3.4)
    f, g : limit function and potential at α (T = N f(α) on the limit surface)
    t_n, t_t : force per unit N along e_β and e_β⊥ = (−sin β, cos β), eqn (31)
    delta : α − β ∈ (−π/2, π/2), eqn (29)
    d : d̃(β) = D/(N v) = t_n, eqn (40); vbar = 1/d̃, eqn (41)
    """

    beta: np.ndarray
    alpha: np.ndarray
    f: np.ndarray
    g: np.ndarray
    t_n: np.ndarray
    t_t: np.ndarray
    delta: np.ndarray
    d: np.ndarray
    vbar: np.ndarray


def point_rule(law, beta, method="auto"):
    """Evaluate the rule of ``law`` at slip directions ``beta``.

    ``method``: "closed" (the paper's closed form; an error if it has none),
    "general" (f and g through the inverse of eqn 29) or "auto" (closed if available).

    >>> from fefric.laws import law_from_table
    >>> law = law_from_table({"limit": "elliptic", "c1": 0.4, "c2": 0.2,
    ...                       "potential": "elliptic", "p": 0.5})
    >>> r = point_rule(law, [0.0, np.pi / 2])
    >>> [round(float(x), 12) for x in r.t_n]
    [0.4, 0.2]
    """
    beta = np.asarray(beta, dtype=float)
    local, _ = snap_to_axes(beta - law.theta)
    tx, ty, alpha_local = law.rule_local(local, method)
    delta = wrap_pi(alpha_local - local)
    cb, sb = np.cos(local), np.sin(local)
    t_n = tx * cb + ty * sb
    t_t = -tx * sb + ty * cb
    return PointRule(
        beta=beta,
        alpha=beta + delta,
        f=np.hypot(tx, ty),
        g=law.g_local(alpha_local),
        t_n=t_n,
        t_t=t_t,
        delta=delta,
        d=t_n,
        vbar=1.0 / t_n,
    )


def inverse_rule(law, alpha):
    """Slip direction β for force directions α (eqn 29), same 2π branch as α."""
    return law.slip_direction(alpha)
