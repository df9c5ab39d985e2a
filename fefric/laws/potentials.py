"""Sliding potentials g(α), eqn (26): the slip is normal to the scaled curve T = κ g(α).

Only g′/g matters for the slip direction (ERRATA §3.1): tan δ = g′/g, eqn (29).
The scale of g is fixed as documented per class (it shows in the diagrams only).
Each potential is evaluated in the law's axes and is built for a given limit function.
``g_dg_d2g`` returns g, g′ and g″ together, from one evaluation of the limit function
(cos α and sin α may be passed when the caller has them already).
"""

from dataclasses import dataclass
from functools import cached_property

from .limits import Elliptic

__all__ = ["Associated", "EllipticPotential", "PowerPotential"]


class _CurvePotential:
    """A potential that is a limit function's curve (``_curve``): g, g′, g″ are its f, f′,
    f″."""

    def g(self, alpha):
        return self._curve.f(alpha)

    def dg(self, alpha):
        return self._curve.df(alpha)

    def d2g(self, alpha):
        return self._curve.d2f(alpha)

    def g_dg_d2g(self, alpha, cos=None, sin=None):
        return self._curve.f_df_d2f(alpha, cos, sin)


@dataclass(frozen=True)
class Associated(_CurvePotential):
    """Associated rule, g = f (normality)."""

    limit: object
    name = "associated"

    @property
    def _curve(self):
        return self.limit

    def g_dg_d2g_of_limit(self, f, df, d2f):
        """g, g′, g″ from f, f′, f″ of ``limit`` at the same angles."""
        return f, df, d2f


@dataclass(frozen=True)
class EllipticPotential(_CurvePotential):
    """Elliptic potential, eqn (42)₂: [(T_x/d1)² + (T_y/d2)²]^½ = N, d2/d1 = m^p.

    Scaled with d1 = c1, so g(0) = f(0); p = 1 with an elliptic f gives g = f, p = 0 a
    circle (α = β). Also the asperity model's own potential (15) with d2/d1 = cos φ.
    """

    d1: float
    d2: float
    name = "elliptic"

    @cached_property
    def _curve(self):
        return Elliptic(self.d1, self.d2)


@dataclass(frozen=True)
class PowerPotential:
    """Power potential, eqns (67), (68): g = f^p, g′ = p f^(p−1) f′."""

    limit: object
    p: float
    name = "power"

    def g(self, alpha):
        return self.limit.f(alpha) ** self.p

    def dg(self, alpha):
        f = self.limit.f(alpha)
        return self.p * f ** (self.p - 1.0) * self.limit.df(alpha)

    def d2g(self, alpha):
        return self.g_dg_d2g(alpha)[2]

    def g_dg_d2g(self, alpha, cos=None, sin=None):
        return self.g_dg_d2g_of_limit(*self.limit.f_df_d2f(alpha, cos, sin))

    def g_dg_d2g_of_limit(self, f, df, d2f):
        """g, g′, g″ from f, f′, f″ of ``limit`` at the same angles."""
        p = self.p
        fp1 = f ** (p - 1.0)  # f > 0: f^p = f^(p−1) f, f^(p−2) = f^(p−1)/f
        dg = p * fp1 * df
        return fp1 * f, dg, (p - 1.0) * dg / f * df + p * fp1 * d2f
