"""Limit friction functions f(α): T = N f(α) on the limit surface, eqn (24).

Each function is evaluated in the law's own (orthotropy) axes: ``alpha`` is the angle
of the tangential force measured from orthotropy axis 1. ``f``, ``df`` and ``d2f``
are f, f′ and f″ on arrays of angles; ``f_df_d2f`` returns all three from one set of
shared intermediates (the return map needs them together at every Newton iterate), and
takes cos α and sin α when the caller has them already (limits that do not need them
ignore them).
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["Coulomb", "Elliptic", "Superelliptic", "Fourier", "AsperityLimit"]


class _OnePass:
    """f′ and f″ as parts of ``f_df_d2f``, for limits whose three share one computation."""

    def df(self, alpha):
        return self.f_df_d2f(alpha)[1]

    def d2f(self, alpha):
        return self.f_df_d2f(alpha)[2]


def _cos_sin(alpha, cos, sin):
    """cos α and sin α, unless the caller has them already."""
    if cos is None:
        a = np.asarray(alpha, dtype=float)
        return np.cos(a), np.sin(a)
    return cos, sin


@dataclass(frozen=True)
class Coulomb:
    """Isotropic Coulomb friction, f(α) = μ."""

    mu: float
    name = "coulomb"

    def f(self, alpha):
        return np.full(np.shape(alpha), self.mu, dtype=float)

    def df(self, alpha):
        return np.zeros(np.shape(alpha))

    def d2f(self, alpha):
        return np.zeros(np.shape(alpha))

    def f_df_d2f(self, alpha, cos=None, sin=None):
        return self.f(alpha), self.df(alpha), self.d2f(alpha)


@dataclass(frozen=True)
class Elliptic(_OnePass):
    """Elliptic limit surface, eqn (42)₁: [(T_x/c1)² + (T_y/c2)²]^½ = N.

    In polar form f(α) = [cos²α/c1² + sin²α/c2²]^(-½).

    >>> law = Elliptic(0.4, 0.2)
    >>> float(law.f(0.0)), float(law.f(np.pi / 2))
    (0.4, 0.2)
    """

    c1: float
    c2: float
    name = "elliptic"

    def _q(self, cos, sin):
        """q = f⁻², q′ and q″ from cos α and sin α (sin 2α = 2 sin α cos α)."""
        k2 = 2.0 * (1.0 / self.c2**2 - 1.0 / self.c1**2)
        x, y = cos / self.c1, sin / self.c2
        return x * x + y * y, k2 * cos * sin, k2 * (cos - sin) * (cos + sin)

    def f(self, alpha):
        a = np.asarray(alpha, dtype=float)
        x, y = np.cos(a) / self.c1, np.sin(a) / self.c2
        return 1.0 / np.sqrt(x * x + y * y)

    def f_df_d2f(self, alpha, cos=None, sin=None):
        # f = q^(-1/2): f′ = −½ f q′/q, f″ = (f/q)(¾ q′²/q − ½ q″)
        q, dq, d2q = self._q(*_cos_sin(alpha, cos, sin))
        f = 1.0 / np.sqrt(q)
        f_q = f / q
        return f, -0.5 * f_q * dq, f_q * (0.75 * dq * dq / q - 0.5 * d2q)


@dataclass(frozen=True)
class Superelliptic(_OnePass):
    """Superelliptic limit surface, eqns (58), (69): f = [|cos α/c1|ⁿ + |sin α/c2|ⁿ]^(-1/n).

    1 ≤ n < ∞; n = 2 is the ellipse (42)₁. Written with A = |cos α|, B = |sin α| so that
    every term stays finite for n ≥ 1 (f″ is −∞ at the tips of an n < 2 curve).

    >>> law = Superelliptic(0.4, 0.2, 2.0)
    >>> bool(np.isclose(law.f(0.7), Elliptic(0.4, 0.2).f(0.7)))
    True
    """

    c1: float
    c2: float
    n: float
    name = "superelliptic"

    def _s(self, cos, sin):
        n, w1, w2 = self.n, self.c1**-self.n, self.c2**-self.n
        A, B = np.abs(cos), np.abs(sin)
        # A^(n−1) is finite for n ≥ 1 (A^(n−2) is not): A^n = A^(n−1) A
        A1, B1 = A ** (n - 1), B ** (n - 1)
        An, Bn = A1 * A, B1 * B
        s = w1 * An + w2 * Bn
        # d/dα (A^n) = -n A^(n-1) sgn(cos) sin, d/dα (B^n) = n B^(n-1) sgn(sin) cos
        ds = n * (-w1 * A1 * np.sign(cos) * sin + w2 * B1 * np.sign(sin) * cos)
        t1, t2 = _tip_term(n, A, B), _tip_term(n, B, A)
        d2s = n * (w1 * (t1 - An) + w2 * (t2 - Bn))
        return s, ds, d2s

    def f(self, alpha):
        a = np.asarray(alpha, dtype=float)
        cos, sin = np.cos(a), np.sin(a)
        s = self.c1**-self.n * np.abs(cos) ** self.n + self.c2**-self.n * np.abs(sin) ** self.n
        return s ** (-1.0 / self.n)

    def f_df_d2f(self, alpha, cos=None, sin=None):
        # f = s^(−k), k = 1/n: f′ = −k (f/s) s′, f″ = k(k+1) (f/s²) s′² − k (f/s) s″
        s, ds, d2s = self._s(*_cos_sin(alpha, cos, sin))
        k = 1.0 / self.n
        f = s**-k
        f_s = f / s
        with np.errstate(invalid="ignore"):
            d2f = k * (k + 1.0) * f_s / s * ds * ds - k * f_s * d2s
        return f, -k * f_s * ds, np.where(np.isinf(d2s), -np.inf, d2f)


def _tip_term(n, x, y):
    """(n − 1) x^(n−2) y², which is +∞ where x = 0 and n < 2 (a tip of the curve)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        value = (n - 1) * x ** (n - 2) * y**2
    return np.where(x == 0.0, np.inf, value) if n < 2 else value


@dataclass(frozen=True)
class Fourier:
    """Fourier-series limit function, eqn (70): f(α) = Σₖ a_k cos 2kα (sum up to K).

    Fig. 10 uses a = (2, 0, 0.5); eqn (71) is a = (a1, 0, a2).

    >>> float(Fourier((2.0, 0.0, 0.5)).f(np.pi / 4))
    1.5
    """

    a: tuple
    name = "fourier"

    @cached_property
    def _terms(self):
        """Wave numbers 2k and the coefficient vectors of f, f′ and f″."""
        k, a = 2.0 * np.arange(len(self.a)), np.asarray(self.a, dtype=float)
        return k, a, -k * a, -(k**2) * a

    def _angles(self, alpha):
        return np.multiply.outer(np.asarray(alpha, dtype=float), self._terms[0])

    def f(self, alpha):
        return np.cos(self._angles(alpha)) @ self._terms[1]

    def df(self, alpha):
        return np.sin(self._angles(alpha)) @ self._terms[2]

    def d2f(self, alpha):
        return np.cos(self._angles(alpha)) @ self._terms[3]

    def f_df_d2f(self, alpha, cos=None, sin=None):
        # the terms need cos 2kα, sin 2kα: cos α and sin α are of no use here
        angles = self._angles(alpha)
        cos_k = np.cos(angles)
        _, a, da, d2a = self._terms
        return cos_k @ a, np.sin(angles) @ da, cos_k @ d2a


@dataclass(frozen=True)
class AsperityLimit(_OnePass):
    """Limit function of the symmetric asperity model (φ1 = φ2 = φ), eqn (19).

    f(α) = μ/cos φ · √(cos²φ cos²α + sin²α) / (sin²α + [1 − (1+μ²) sin²φ] cos²α).
    Written as f = c √P / Q, so that f′/f = P′/2P − Q′/Q.
    """

    mu: float
    phi: float
    name = "asperity"

    def _parts(self, alpha):
        a = np.asarray(alpha, dtype=float)
        s2p = np.sin(self.phi) ** 2
        kq = 1.0 - (1.0 + self.mu**2) * s2p
        c2a, s2a = np.cos(2 * a), np.sin(2 * a)
        p = np.cos(self.phi) ** 2 * np.cos(a) ** 2 + np.sin(a) ** 2
        q = np.sin(a) ** 2 + kq * np.cos(a) ** 2
        dp, d2p = s2p * s2a, 2 * s2p * c2a
        dq, d2q = (1 - kq) * s2a, 2 * (1 - kq) * c2a
        f = self.mu / np.cos(self.phi) * np.sqrt(p) / q
        log_d = 0.5 * dp / p - dq / q
        dlog_d = 0.5 * (d2p / p - (dp / p) ** 2) - (d2q / q - (dq / q) ** 2)
        return f, log_d, dlog_d

    def f(self, alpha):
        return self._parts(alpha)[0]

    def f_df_d2f(self, alpha, cos=None, sin=None):
        f, ld, dld = self._parts(alpha)
        return f, f * ld, f * (ld**2 + dld)
