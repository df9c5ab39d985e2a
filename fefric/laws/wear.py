"""Dissipation-driven anisotropic wear, section 4, eqns (33)–(37)."""

from dataclasses import dataclass, fields

import numpy as np

from ..validate import MAGNITUDE, WEAR_Q_MAX, check_keys, check_table, number, required

__all__ = ["WearLaw", "wear_from_table", "jacobs_model"]


@dataclass(frozen=True)
class WearLaw:
    """Wear rate φ̇_n = γ N v j(β), j = d̃(β)^q (eqns 35, 36); q = 1 is Archard's γ D (33).

    ``counterface_fraction`` is γ⁻/γ of eqn (33): the share of the joint wear parameter
    γ = γ⁺ + γ⁻ that wears the counterface; the block gets γ⁺ = (1 − fraction) γ.

    >>> law = WearLaw(gamma=1e-3, q=2.0)
    >>> float(law.rate(normal_force=2.0, speed=3.0, dissipation_factor=0.5))
    0.0015
    """

    gamma: float
    q: float = 1.0
    counterface_fraction: float = 0.0

    @property
    def gamma_counterface(self):
        """γ⁻, the counterface's share of γ."""
        return self.gamma * self.counterface_fraction

    def wear_function(self, dissipation_factor):
        """j = d̃^q, eqn (35)."""
        return np.asarray(dissipation_factor, dtype=float) ** self.q

    def rate(self, normal_force, speed, dissipation_factor):
        """Joint wear rate γ N v d̃^q, eqn (36) (per unit area when N is a pressure)."""
        return self.gamma * normal_force * speed * self.wear_function(dissipation_factor)


def wear_from_table(table, key="wear"):
    """A :class:`WearLaw` from a ``[wear]`` table.

    >>> wear_from_table({"gamma": 1e-4}).q
    1.0
    """
    check_table(table, key)
    check_keys(table, tuple(f.name for f in fields(WearLaw)), key)
    gamma = required(table, "gamma", key, "required (a number >= 0)")
    values = {"gamma": number(gamma, f"{key}.gamma", low=0.0, high=MAGNITUDE)}
    if "q" in table:
        values["q"] = number(table["q"], f"{key}.q", low=0.0, high=WEAR_Q_MAX, low_open=True)
    if "counterface_fraction" in table:
        share = table["counterface_fraction"]
        values["counterface_fraction"] = number(share, f"{key}.counterface_fraction", 0.0, 1.0)
    return WearLaw(**values)


def jacobs_model(beta, a1=0.111, a2=0.018, a3=6.72, q=2.78):
    """(t_n, wear rate) of Jacobs et al.'s model, eqn (37) (ERRATA §3.9):
    t_n = a1 + a2 (1 − cos β)³, rate = a3 t_n^q; the defaults are their fitted constants.
    :func:`fefric.laws.fitting.fit_jacobs_model` fits the four constants to data."""
    t_n = a1 + a2 * (1.0 - np.cos(np.asarray(beta, dtype=float))) ** 3
    return t_n, a3 * t_n**q
