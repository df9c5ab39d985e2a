"""Dissipation-driven wear at the contact nodes, section 4, eqns (33)–(36).

After a converged step every slipping node gains

    Δw = γ p |Δs| d̃(β)^q,

Δs its irreversible slip increment relative to the plane, β its direction in the plane
basis, p its pressure; the share γ⁺ = (1 − f) γ wears the block, γ⁻ = f γ the
counterface (f = ``counterface_fraction``). With q = 1 this is Archard's law in the
form of eqn (33): the worn volume is γ times the dissipated energy.
"""

import numpy as np

from ..laws.rule import point_rule

__all__ = ["wear_increment", "wear_stiffness"]


def wear_increment(law, wear_law, pressure, slip_increment, factor=1.0):
    """(Δw_block, Δw_counterface) per node; ``factor`` scales both (cycle jumping)."""
    slip_increment = np.asarray(slip_increment, dtype=float)
    size = np.linalg.norm(slip_increment, axis=1)
    if slip_increment.shape[1] == 1:
        beta = np.where(slip_increment[:, 0] >= 0.0, 0.0, np.pi)
    else:
        beta = np.arctan2(slip_increment[:, 1], slip_increment[:, 0])
    sliding = size > 0.0
    depth = np.zeros(len(size))
    if sliding.any():
        d = point_rule(law, beta[sliding]).d
        # the joint wear rate of eqn (36) over the slip: γ p |Δs| d̃^q (WearLaw.rate)
        depth[sliding] = factor * wear_law.rate(pressure[sliding], size[sliding], d)
    share = wear_law.counterface_fraction
    return (1.0 - share) * depth, share * depth


def wear_stiffness(penalty_normal, E, h):
    """Normal stiffness per area k of a contact node: the penalty in series with the
    block's local stiffness ~E/h. A wear increment Δw changes the pressure by about
    k Δw, so Δw k / p bounds the explicit update's relative pressure change.
    """
    return 1.0 / (1.0 / penalty_normal + h / E)
