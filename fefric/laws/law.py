"""A friction law: a limit function f, a sliding potential g and the orientation θ.

Two kinds of law share one interface:

* :class:`PotentialLaw` — any limit function with a potential (associated, elliptic,
  power). The slip direction follows from the force direction explicitly,
  β = α − arctan(g′/g) (eqn 29); the force direction for a given slip is its inverse.
* :class:`AsperityLaw` — the asperity model with its own sliding rule, explicit in the
  slip direction (eqns 8–12).

Both expose the *limit curve* as a parametric curve ``curve(s)`` in the law's axes:
the force per unit N, t(s), the slip direction β(s) and their derivatives; the return
map and its consistent tangent are written once in terms of it (s = α for a
PotentialLaw, s = β for an AsperityLaw).
"""

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from . import asperity, closed_forms
from ._numerics import monotone_root, snap_to_axes, wrap_pi
from .limits import AsperityLimit, Coulomb, Elliptic, Superelliptic
from .potentials import Associated, EllipticPotential, PowerPotential

__all__ = ["PotentialLaw", "AsperityLaw", "CurvePoint", "convexity_margin"]


@dataclass(frozen=True)
class CurvePoint:
    """A point of the limit curve per unit N in the law's axes, with s-derivatives."""

    t: np.ndarray  # (..., 2) force per unit N
    dt: np.ndarray  # (..., 2) dt/ds
    beta: np.ndarray  # slip direction
    dbeta: np.ndarray  # dβ/ds


def convexity_margin(g, dg, d2g):
    """Curvature margin (g² + 2g′² − g g″)/g² of the polar curve r = g(α).

    The curve is convex where the margin is ≥ 0; then β(α) of eqn (29) is
    nondecreasing, since dβ/dα = (g² + 2g′² − g g″)/(g² + g′²).
    """
    with np.errstate(invalid="ignore"):
        margin = (g**2 + 2 * dg**2 - g * d2g) / g**2
    return np.where(np.isnan(margin), np.inf, margin)


class _LawBase:
    """Global-axis wrappers shared by both kinds of law (θ: ERRATA §4)."""

    theta: float

    # --- global axes -----------------------------------------------------------------
    def f(self, alpha):
        """Limit function f at global force angles α."""
        return self.f_local(np.asarray(alpha, dtype=float) - self.theta)

    def g(self, alpha):
        """Potential g at global force angles α."""
        return self.g_local(np.asarray(alpha, dtype=float) - self.theta)

    def force_direction(self, beta, method="auto"):
        """Force angle α for global slip directions β (inverse of eqn 29), same branch as β."""
        beta = np.asarray(beta, dtype=float)
        local, _ = snap_to_axes(beta - self.theta)
        alpha_local = self.force_angle_local(local, method)
        return beta + wrap_pi(alpha_local - local)

    def slip_direction(self, alpha):
        """Slip angle β for global force angles α (eqn 29), same branch as α."""
        alpha = np.asarray(alpha, dtype=float)
        local, _ = snap_to_axes(alpha - self.theta)
        beta_local = self.slip_angle_local(local)
        return alpha + wrap_pi(beta_local - local)

    def traction(self, beta, method="auto"):
        """Force per unit N, (T_x, T_y)/N in global axes, for slip directions β; shape (..., 2)."""
        beta = np.asarray(beta, dtype=float)
        local, _ = snap_to_axes(beta - self.theta)
        tx, ty = self.traction_local(local, method)
        c, s = np.cos(self.theta), np.sin(self.theta)
        return np.stack([c * tx - s * ty, s * tx + c * ty], axis=-1)

    def rule_local(self, beta, method="auto"):
        """(T_x/N, T_y/N, α) in the law's axes for slip directions β (law axes), computed
        once (``point_rule`` needs both)."""
        tx, ty = self.traction_local(beta, method)
        return tx, ty, self.force_angle_local(beta, method)

    def in_plane_coefficients(self):
        """(μ⁺, μ⁻): t_n for slip along +t1 and −t1 (2D plane strain uses these)."""
        t = self.traction(np.array([0.0, np.pi]))
        return float(t[0, 0]), float(-t[1, 0])


@dataclass(frozen=True)
class PotentialLaw(_LawBase):
    """Limit function + sliding potential + orientation θ (sections 3 and 5).

    Parameters
    ----------
    limit : a limit function (``fefric.laws.limits``)
    potential : a potential (``fefric.laws.potentials``) built for ``limit``
    theta : angle from the plane's axis t1 to orthotropy axis 1, radians
    """

    limit: object
    potential: object
    theta: float = 0.0
    p: float | None = None
    parameter: str = field(default="alpha", init=False)

    # --- local primitives ------------------------------------------------------------
    def f_local(self, alpha):
        return self.limit.f(alpha)

    def g_local(self, alpha):
        return self.potential.g(alpha)

    def tan_delta(self, alpha):
        """h = g′/g = tan δ (eqn 29) and dh/dα."""
        return _tan_delta(*self.potential.g_dg_d2g(alpha))

    def slip_angle_local(self, alpha):
        """β = α − arctan(g′/g), eqn (29)."""
        h, _ = self.tan_delta(alpha)
        return np.asarray(alpha, dtype=float) - np.arctan(h)

    @property
    def closed_form(self):
        """Name of the paper's closed form for this law, or None."""
        lim, pot = self.limit, self.potential
        if isinstance(lim, Coulomb):
            return "coulomb"
        if isinstance(lim, Elliptic) and isinstance(pot, Associated | EllipticPotential):
            return "(45)"
        if isinstance(lim, Superelliptic) and isinstance(pot, Associated):
            return "(63)"
        if isinstance(lim, Superelliptic) and isinstance(pot, EllipticPotential):
            return "(65)"
        return None

    def _exponent_p(self):
        if isinstance(self.potential, Associated):
            return 1.0
        return float(self.p)

    def _resolve(self, method):
        if method not in ("auto", "closed", "general"):
            raise ValueError(f"method = {method!r}: must be 'auto', 'closed' or 'general'")
        if method == "closed" and self.closed_form is None:
            raise ValueError(f"no closed form for {self.limit.name} with {self.potential.name}")
        return "closed" if method == "auto" and self.closed_form else method

    def force_angle_local(self, beta, method="auto"):
        """α(β) in the law's axes: closed form where the paper has one, else the root of
        β(α) = β (monotone for a convex potential) by safeguarded Newton."""
        beta, on_axis = snap_to_axes(beta)
        if self._resolve(method) == "closed":
            tx, ty = self.traction_local(beta, "closed")
            alpha = beta + wrap_pi(np.arctan2(ty, tx) - beta)
        else:
            alpha = self._invert_slip_angle(beta)
        return np.where(on_axis, beta, alpha)

    @cached_property
    def _slip_table(self):
        """β(α) of eqn (29) tabulated on α ∈ [−3π/2, 3π/2] (covers α(β) for β ∈ [−π, π))."""
        alpha = np.linspace(-1.5 * np.pi, 1.5 * np.pi, 3 * 1024 + 1)
        beta = self.slip_angle_local(alpha)
        return alpha, np.maximum.accumulate(beta)

    def _invert_slip_angle(self, beta):
        beta = np.asarray(beta, dtype=float)
        flat = beta.reshape(-1)
        base = wrap_pi(flat)  # α(β + 2πk) = α(β) + 2πk

        def residual(a, idx):
            h, dh = self.tan_delta(a)
            return a - np.arctan(h) - base[idx], 1.0 - dh / (1.0 + h**2)

        # bracket from the table of the explicit, nondecreasing map β(α); the start is
        # its linear interpolation (a few Newton steps then reach rounding level)
        a_tab, b_tab = self._slip_table
        i = np.clip(np.searchsorted(b_tab, base, side="left"), 1, a_tab.size - 1)
        lo, hi = a_tab[i - 1], a_tab[i]
        b_lo, b_hi = b_tab[i - 1], b_tab[i]
        with np.errstate(divide="ignore", invalid="ignore"):
            w = np.clip((base - b_lo) / (b_hi - b_lo), 0.0, 1.0)
        x0 = np.where(np.isfinite(w), lo + w * (hi - lo), 0.5 * (lo + hi))
        alpha = monotone_root(residual, lo, hi, x0=x0)
        return (alpha + (flat - base)).reshape(beta.shape)

    def rule_local(self, beta, method="auto"):
        if self._resolve(method) == "closed":
            return super().rule_local(beta, method)
        alpha = self.force_angle_local(beta, "general")
        f = self.limit.f(alpha)
        return f * np.cos(alpha), f * np.sin(alpha), alpha

    def traction_local(self, beta, method="auto"):
        """(T_x, T_y)/N in the law's axes for slip directions β (law axes)."""
        beta = np.asarray(beta, dtype=float)
        if self._resolve(method) == "closed":
            return _closed_traction(self.limit, self.closed_form, self._exponent_p(), beta)
        alpha = self.force_angle_local(beta, "general")
        f = self.limit.f(alpha)
        return f * np.cos(alpha), f * np.sin(alpha)

    def curve(self, s):
        """Limit curve parametrised by the force angle s = α (law axes)."""
        s = np.asarray(s, dtype=float)
        c, sn = np.cos(s), np.sin(s)  # shared with f and g
        f, df, d2f = self.limit.f_df_d2f(s, c, sn)
        t = np.empty(s.shape + (2,))
        t[..., 0], t[..., 1] = f * c, f * sn
        dt = np.empty(s.shape + (2,))
        dt[..., 0], dt[..., 1] = df * c - f * sn, df * sn + f * c
        pot = self.potential
        if isinstance(pot, Associated | PowerPotential) and pot.limit is self.limit:
            g_dg_d2g = pot.g_dg_d2g_of_limit(f, df, d2f)  # g = f or f^p: f once
        else:
            g_dg_d2g = pot.g_dg_d2g(s, c, sn)
        h, dh = _tan_delta(*g_dg_d2g)
        dbeta = 1.0 - dh / (1.0 + h * h)
        dbeta = np.where(np.isfinite(dbeta), dbeta, 1e300)
        return CurvePoint(t, dt, s - np.arctan(h), dbeta)

    def potential_convexity_margin(self, alpha):
        pot = self.potential
        return convexity_margin(pot.g(alpha), pot.dg(alpha), pot.d2g(alpha))

    def limit_convexity_margin(self, alpha):
        lim = self.limit
        return convexity_margin(lim.f(alpha), lim.df(alpha), lim.d2f(alpha))


def _tan_delta(g, dg, d2g):
    """h = g′/g = tan δ (eqn 29) and dh/dα from g and its two derivatives."""
    h = dg / g
    with np.errstate(invalid="ignore"):
        dh = d2g / g - h * h
    return h, dh


def _closed_traction(lim, form, p, beta):
    """(T_x, T_y)/N of the paper's closed form ``form`` (PotentialLaw.closed_form) of the
    limit ``lim`` with the potential's exponent ``p``, at slip directions β."""
    if form == "coulomb":
        return closed_forms.coulomb_traction(lim.mu, beta)
    if form == "(45)":
        return closed_forms.elliptic_traction(lim.c1, lim.c2, p, beta)
    if form == "(63)":
        return closed_forms.superelliptic_associated_traction(lim.c1, lim.c2, lim.n, beta)
    return closed_forms.superelliptic_elliptic_traction(lim.c1, lim.c2, lim.n, p, beta)


@dataclass(frozen=True)
class AsperityLaw(_LawBase):
    """The asperity model (section 2) with its own sliding rule (eqns 8–12, 15).

    φ1 = φ2 = φ: the symmetric model, closed form (11), α(β) from (12), f(α) from (19),
    potential the ellipse (15) with d1 = μ1, d2 = μ1 cos φ. φ1 ≠ φ2: the two-face sums
    (8), (9); f and g then follow numerically (g from ∫ tan δ dα, normalised g(0) = f(0)).
    """

    mu: float
    phi1: float
    phi2: float
    theta: float = 0.0
    parameter: str = field(default="beta", init=False)

    @property
    def symmetric(self):
        return self.phi1 == self.phi2

    @property
    def closed_form(self):
        return "(11)" if self.symmetric else "(8)-(9)"

    def general_law(self):
        """The symmetric model as f (19) with the elliptic potential (15), eqn (29) route."""
        if not self.symmetric:
            return None
        mu1, _ = asperity.principal_coefficients(self.mu, self.phi1)
        pot = EllipticPotential(mu1, mu1 * np.cos(self.phi1))
        return PotentialLaw(AsperityLimit(self.mu, self.phi1), pot, self.theta)

    def _t(self, beta):
        if self.symmetric:
            return asperity.friction_coefficients(self.mu, self.phi1, beta)
        return asperity.two_face_force_ratios(self.mu, self.phi1, self.phi2, beta)

    def _t_and_derivative(self, beta):
        """t(β) and dt/dβ by the complex step (exact to rounding)."""
        h = 1e-30
        tx, ty = self._t(np.asarray(beta, dtype=float) + 1j * h)
        return (tx.real, ty.real), (tx.imag / h, ty.imag / h)

    def traction_local(self, beta, method="auto"):
        if method == "general" and self.symmetric:
            return self.general_law().traction_local(beta, "general")
        return self._t(np.asarray(beta, dtype=float))

    def rule_local(self, beta, method="auto"):
        if method == "general" and self.symmetric:
            return self.general_law().rule_local(beta, "general")
        beta, on_axis = snap_to_axes(beta)
        tx, ty = self._t(beta)
        alpha = beta + wrap_pi(np.arctan2(ty, tx) - beta)
        return tx, ty, np.where(on_axis, beta, alpha)

    def curve(self, s):
        """Limit curve parametrised by the slip direction s = β (law axes)."""
        (tx, ty), (dtx, dty) = self._t_and_derivative(s)
        s = np.asarray(s, dtype=float)
        return CurvePoint(np.stack([tx, ty], -1), np.stack([dtx, dty], -1), s, np.ones_like(s))

    def force_angle_local(self, beta, method="auto"):
        beta, on_axis = snap_to_axes(beta)
        if method == "general" and self.symmetric:
            alpha = self.general_law().force_angle_local(beta, "general")
        else:
            tx, ty = self._t(beta)
            alpha = beta + wrap_pi(np.arctan2(ty, tx) - beta)
        return np.where(on_axis, beta, alpha)

    def _dalpha_dbeta(self, beta):
        (tx, ty), (dtx, dty) = self._t_and_derivative(beta)
        return (tx * dty - ty * dtx) / (tx**2 + ty**2)

    def slip_angle_local(self, alpha):
        """β(α): root of α(β) = α (monotone: checked at construction)."""
        alpha, on_axis = snap_to_axes(alpha)
        if self.symmetric:  # eqn (12) inverted
            b = np.arctan2(np.sin(alpha), np.cos(self.phi1) ** 2 * np.cos(alpha))
            return np.where(on_axis, alpha, alpha + wrap_pi(b - alpha))
        flat = np.asarray(alpha, dtype=float).reshape(-1)

        def residual(b, idx):
            return self.force_angle_local(b) - flat[idx], self._dalpha_dbeta(b)

        beta = monotone_root(residual, flat - 0.5 * np.pi, flat + 0.5 * np.pi, x0=flat)
        return np.where(on_axis, alpha, beta.reshape(np.shape(alpha)))

    def f_local(self, alpha):
        if self.symmetric:
            return AsperityLimit(self.mu, self.phi1).f(alpha)
        tx, ty = self._t(self.slip_angle_local(alpha))
        return np.hypot(tx, ty)

    def g_local(self, alpha):
        """g(α) = f(0) exp ∫₀^α tan δ dα′ (ERRATA §3.1: tan δ = g′/g), symmetric in α."""
        if self.symmetric:
            return self.general_law().potential.g(alpha)
        alpha = np.asarray(alpha, dtype=float)
        b_end = np.abs(self.slip_angle_local(wrap_pi(alpha)))
        x, w = np.polynomial.legendre.leggauss(48)
        b = 0.5 * b_end[..., None] * (x + 1.0)
        a = self.force_angle_local(b)
        integrand = np.tan(a - b) * self._dalpha_dbeta(b)
        integral = 0.5 * b_end * (integrand @ w)
        return float(self._t(0.0)[0]) * np.exp(integral)
