"""Sliding potentials g(α), eqn (26): the slip is normal to the scaled curve T = κ g(α).

Only g′/g matters for the slip direction (ERRATA §3.1): tan δ = g′/g, eqn (29).
The scale of g is fixed as documented per class (it shows in the diagrams only).
Each potential is evaluated in the law's axes and is built for a given limit function.
"""

from dataclasses import dataclass

from .limits import Elliptic

__all__ = ["Associated", "EllipticPotential", "PowerPotential"]


@dataclass(frozen=True)
class Associated:
    """Associated rule, g = f (normality)."""

    limit: object
    name = "associated"

    def g(self, alpha):
        return self.limit.f(alpha)

    def dg(self, alpha):
        return self.limit.df(alpha)

    def d2g(self, alpha):
        return self.limit.d2f(alpha)


@dataclass(frozen=True)
class EllipticPotential:
    """Elliptic potential, eqn (42)₂: [(T_x/d1)² + (T_y/d2)²]^½ = N, d2/d1 = m^p.

    Scaled with d1 = c1, so g(0) = f(0); p = 1 with an elliptic f gives g = f, p = 0 a
    circle (α = β). Also the asperity model's own potential (15) with d2/d1 = cos φ.
    """

    d1: float
    d2: float
    name = "elliptic"

    @property
    def _ellipse(self):
        return Elliptic(self.d1, self.d2)

    def g(self, alpha):
        return self._ellipse.f(alpha)

    def dg(self, alpha):
        return self._ellipse.df(alpha)

    def d2g(self, alpha):
        return self._ellipse.d2f(alpha)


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
        f, df, d2f = self.limit.f(alpha), self.limit.df(alpha), self.limit.d2f(alpha)
        p = self.p
        return p * (p - 1.0) * f ** (p - 2.0) * df**2 + p * f ** (p - 1.0) * d2f
