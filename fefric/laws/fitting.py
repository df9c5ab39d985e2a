"""Identification of friction and wear laws from measured t_n(β) and wear rates.

* :func:`fit_limit` — the coefficients of a limit function f(α) (Fourier (70)/(71),
  elliptic (42), superelliptic (58)) and the potential parameter p from measured
  t_n(β) = T_n/N, by least squares on the rule of eqns (29)–(31): the procedure of
  Fig. 11. A potential that is not convex (ERRATA §2, §3.5) is outside the model: such
  p are penalised during the search and never returned.
* :func:`fit_wear` — (a3, q) of rate = a3 t_n^q, eqn (37)₂ (eqn 36 with γ N v ≡ a3):
  linear in log space, then refined by least squares on the rates.
* :func:`fit_jacobs_model` — all four constants of Jacobs et al.'s eqn (37)
  (:func:`fefric.laws.wear.jacobs_model` evaluates it).

The command ``fefric fit`` (:mod:`fefric.cli.fit`) reads the data and writes the tables.
"""

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from ..errors import InputError
from ..validate import FRICTION_RANGE, SUPERELLIPSE_N, Shown
from .law import PotentialLaw
from .limits import Elliptic, Fourier, Superelliptic
from .potentials import Associated, EllipticPotential, PowerPotential
from .rule import point_rule
from .wear import jacobs_model

__all__ = [
    "LimitFit",
    "WearFit",
    "limit_law",
    "fit_limit",
    "equally_good",
    "fit_wear",
    "fit_jacobs_model",
    "distinct_directions",
    "LIMITS",
]

LIMITS = ("fourier", "elliptic", "superelliptic")
_ALPHA = np.linspace(0.0, 2.0 * np.pi, 1025)[:-1]
_PENALTY = 10.0
#: Two fits are equally good when the rms of the worse is within this fraction of the
#: better's, or below :data:`EXACT` times the mean t_n (both exact to rounding).
EQUAL_RMS = 0.1
EXACT = 1e-9


@dataclass(frozen=True)
class LimitFit:
    """Result of :func:`fit_limit`: the law table, its law and the fit quality."""

    table: dict
    law: object
    rms: float
    p_scan: list = field(default_factory=list)  # [(p, rms)] when p was searched


@dataclass(frozen=True)
class WearFit:
    """Result of :func:`fit_wear`: rate = a3 t_n^q, eqn (37)₂."""

    a3: float
    q: float
    rms: float

    @property
    def table(self):
        """The ``[wear]`` table: γ = a3 (per unit N v), q."""
        return {"gamma": self.a3, "q": self.q}


# --- the model -----------------------------------------------------------------------
def _harmonics(terms):
    if isinstance(terms, int | np.integer):
        if terms < 1:
            raise InputError("terms", terms, "must be >= 1")
        return tuple(range(int(terms)))
    ks = tuple(int(k) for k in terms)
    if not ks or len(set(ks)) != len(ks) or min(ks) < 0:
        raise InputError("terms", terms, "must be distinct harmonic indices k >= 0")
    return ks


def _limit_function(limit, coefficients, harmonics):
    if limit == "fourier":
        a = np.zeros(max(harmonics) + 1)
        a[list(harmonics)] = coefficients
        return Fourier(tuple(float(x) for x in a))
    if limit == "elliptic":
        return Elliptic(float(coefficients[0]), float(coefficients[1]))
    return Superelliptic(*(float(c) for c in coefficients[:3]))


def _potential(limit_fn, p):
    if p is None:
        return Associated(limit_fn)
    if isinstance(limit_fn, Elliptic | Superelliptic):
        return EllipticPotential(limit_fn.c1, limit_fn.c1 * (limit_fn.c2 / limit_fn.c1) ** p)
    return PowerPotential(limit_fn, p)


def limit_law(limit, coefficients, p=None, terms=None):
    """The :class:`PotentialLaw` of a family with given coefficients.

    fourier: coefficients a_k for the harmonics ``terms`` (default 0, 1, …), potential
    g = f^p (67); elliptic (c1, c2) and superelliptic (c1, c2, n): potential (42)₂ with
    d2/d1 = m^p. ``p=None`` is the associated rule.
    """
    harmonics = _harmonics(len(coefficients) if terms is None else terms)
    limit_fn = _limit_function(limit, np.asarray(coefficients, dtype=float), harmonics)
    return PotentialLaw(limit_fn, _potential(limit_fn, p), 0.0, p)


def _law_table(limit, law, p):
    lim = law.limit
    if limit == "fourier":
        # a harmonic at the rounding of the largest is absent from the data: 0
        largest = max(abs(float(x)) for x in lim.a)
        table = {"limit": "fourier", "a": [_rounding_to_zero(float(x), largest) for x in lim.a]}
    elif limit == "elliptic":
        table = {"limit": "elliptic", "c1": lim.c1, "c2": lim.c2}
    else:
        table = {"limit": "superelliptic", "c1": lim.c1, "c2": lim.c2, "n": lim.n}
    if p is None:
        table["potential"] = "associated"
    else:
        table["potential"] = "power" if limit == "fourier" else "elliptic"
        table["p"] = float(p)
    return table


def _rounding_to_zero(value, largest):
    """0 for a coefficient below 1e-12 of the largest (the rounding of a fit).

    >>> _rounding_to_zero(-5.8e-18, 0.1), _rounding_to_zero(0.035, 0.1)
    (0.0, 0.035)
    """
    return 0.0 if abs(value) < 1e-12 * largest else value


def _convexity_deficit(law):
    """How far the potential (and f > 0) is from admissible; 0 when admissible."""
    f = law.limit.f(_ALPHA)
    if np.min(f) <= 0.0:
        return 1.0 - float(np.min(f))
    margin = law.potential_convexity_margin(_ALPHA)
    return max(0.0, -float(np.min(margin)))


def _tn_model(law, beta):
    return point_rule(law, beta, "general").t_n


def _check_data(beta, values, name):
    beta = np.asarray(beta, dtype=float).reshape(-1)
    values = np.asarray(values, dtype=float).reshape(-1)
    if beta.size != values.size:
        raise InputError(name, f"{values.size} values", f"must match the {beta.size} angles")
    if not (np.all(np.isfinite(beta)) and np.all(np.isfinite(values))):
        raise InputError(name, "non-finite", "all data must be finite numbers")
    return beta, values


def distinct_directions(beta):
    """The number of distinct slip directions, folded into [0, π/2] (f and t_n of an
    orthotropic law are even and π-periodic in β)."""
    folded = np.abs((beta + 0.5 * np.pi) % np.pi - 0.5 * np.pi)
    return np.unique(np.round(folded, 9)).size


def _check_identifiable(beta, t_n, n_parameters):
    """Enough distinct directions for the parameters, and t_n > 0 (eqn 31: |δ| < π/2)."""
    if np.any(t_n <= 0.0):
        raise InputError("t_n", float(t_n.min()), "must be > 0 (t_n = f(α) cos δ, |δ| < π/2)")
    distinct = distinct_directions(beta)
    if distinct < n_parameters:
        raise InputError(
            "beta",
            Shown(f"{distinct} distinct direction{'s' if distinct > 1 else ''}"),
            f"must have at least {n_parameters} distinct directions (folded into [0, π/2]) "
            f"to fit {n_parameters} parameters",
        )


def _initial(limit, beta, t_n, harmonics):
    """Starting coefficients: for p = 0 (α = β) t_n = f(β) exactly (eqn 29)."""
    if limit == "fourier":
        basis = np.cos(np.multiply.outer(beta, 2.0 * np.asarray(harmonics)))
        return np.linalg.lstsq(basis, t_n, rcond=None)[0]
    c1 = float(np.interp(0.0, *_near_axis(beta, t_n, 0.0)))
    c2 = float(np.interp(0.0, *_near_axis(beta, t_n, 0.5 * np.pi)))
    x0 = [max(c1, 1e-6), max(c2, 1e-6)]
    return np.array(x0 + ([2.0] if limit == "superelliptic" else []))


def _near_axis(beta, t_n, axis):
    dist = np.abs((beta - axis + 0.5 * np.pi) % np.pi - 0.5 * np.pi)
    i = np.argsort(dist)[:2]
    return dist[i], t_n[i]


def _penalised_residual(limit, x, p, harmonics, beta, t_n):
    """t_n residuals plus a penalty that grows continuously from 0 at the convexity limit.

    Outside the model (non-convex g, or f ≤ 0 somewhere) t_n is evaluated with f
    clipped positive; the penalty keeps the search inside and returns it to the edge.
    """
    law = limit_law(limit, x, p, harmonics)
    f = law.limit.f(_ALPHA)
    if np.min(f) <= 0.0:
        return np.append(law.limit.f(beta) - t_n, _PENALTY * (1.0 - np.min(f)))
    deficit = _convexity_deficit(law)
    # f may still dip below 0 between the grid's angles, where f^p is not a number: such
    # a trial law gets a residual larger than any admissible one's
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        residual = np.append(_tn_model(law, beta) - t_n, _PENALTY * deficit)
    if not np.all(np.isfinite(residual)):
        return np.full(residual.size, _PENALTY * (1.0 + float(np.max(np.abs(t_n)))))
    return residual


def _rms(law, beta, t_n):
    """The rms of t_n of an admissible law (inf where its rule is not finite)."""
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        error = _tn_model(law, beta) - t_n
    return float(np.sqrt(np.mean(error**2))) if np.all(np.isfinite(error)) else math.inf


def _bounds(limit, size=None):
    """The coefficients' bounds: those of a law file (:mod:`fefric.validate`)."""
    low, high = FRICTION_RANGE
    if limit == "fourier":
        return np.full(size, -high), np.full(size, high)
    if limit == "elliptic":
        return np.array([low, low]), np.array([high, high])
    return np.array([low, low, SUPERELLIPSE_N[0]]), np.array([high, high, SUPERELLIPSE_N[1]])


def _fit_fixed_p(limit, beta, t_n, harmonics, p, x0, max_nfev=None):
    def residual(x):
        return _penalised_residual(limit, x, p, harmonics, beta, t_n)

    bounds = _bounds(limit, len(x0))
    x0 = np.clip(x0, bounds[0] + 1e-12, bounds[1])
    sol = least_squares(
        residual, x0, bounds=bounds, xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=max_nfev
    )
    law = limit_law(limit, sol.x, p, harmonics)
    ok = _convexity_deficit(law) == 0.0
    return sol.x, law, _rms(law, beta, t_n) if ok else math.inf


def fit_limit(beta, t_n, limit="fourier", terms=2, p=None):
    """Fit f(α) (and p) to measured t_n(β) by least squares (Fig. 11, eqn 71).

    Parameters
    ----------
    beta, t_n : measured slip directions (rad, in the axes of the fitted law) and
        t_n = T_n / N along the slip, eqn (31).
    limit : "fourier" (eqn 70, potential g = f^p, eqn 67), "elliptic" or
        "superelliptic" (potential (42)₂, d2/d1 = m^p).
    terms : fourier only: number of harmonics (k = 0 … terms − 1) or the list of k,
        e.g. (0, 2) for eqn (71), f = a1 + a2 cos 4α.
    p : a number (fixed p), a sequence (grid: the best admissible p is kept), or
        None (p is searched on [0, 1] and refined).

    Returns a :class:`LimitFit`; only laws with a convex potential are returned.

    >>> beta = np.linspace(0, np.pi, 19)
    >>> true = limit_law("fourier", [0.1, 0.035], 0.05, (0, 2))
    >>> fit = fit_limit(beta, point_rule(true, beta).t_n, terms=(0, 2), p=0.05)
    >>> [round(x, 10) for x in fit.table["a"]]
    [0.1, 0.0, 0.035]
    """
    if limit not in LIMITS:
        raise InputError("limit", limit, f"must be one of {', '.join(LIMITS)}")
    beta, t_n = _check_data(beta, t_n, "t_n")
    harmonics = _harmonics(terms) if limit == "fourier" else None
    n_coefficients = {"fourier": len(harmonics or ()), "elliptic": 2, "superelliptic": 3}[limit]
    _check_identifiable(beta, t_n, n_coefficients + (0 if np.ndim(p) == 0 and p is not None else 1))
    x0 = _initial(limit, beta, t_n, harmonics)

    if p is not None and np.ndim(p) == 0:
        p = float(p)
        if not 0.0 <= p <= 1.0:
            raise InputError("p", p, "must be in [0, 1]")
        _, law, rms = _fit_fixed_p(limit, beta, t_n, harmonics, p, x0)
        if not math.isfinite(rms):
            raise InputError("p", p, "no admissible (convex) law fits the data with this p")
        return LimitFit(_law_table(limit, law, p), law, rms)

    grid = np.linspace(0.0, 1.0, 6) if p is None else np.asarray(p, dtype=float).reshape(-1)
    scan, best = [], None
    for pk in grid:
        nfev = 50 if p is None else None
        x, law, rms = _fit_fixed_p(limit, beta, t_n, harmonics, float(pk), x0, nfev)
        scan.append((float(pk), rms))
        if math.isfinite(rms) and (best is None or rms < best[2]):
            best = (float(pk), x, rms, law)
    if best is None:
        shown = Shown("[" + ", ".join(f"{x:g}" for x in grid) + "]")
        raise InputError("p", shown, "no admissible (convex) law fits the data")
    if p is None:  # refine p with the coefficients from the best grid value
        best = _refine_p(limit, beta, t_n, harmonics, best, grid)
    pk, _, rms, law = best
    return LimitFit(_law_table(limit, law, pk), law, rms, scan)


def equally_good(fits, t_n):
    """The fits of ``fits`` (sorted by rms, best first) that fit the data ``t_n`` as well
    as the best (:data:`EQUAL_RMS`, :data:`EXACT`), the best excluded.

    >>> fits = [LimitFit({}, None, 1e-17), LimitFit({}, None, 5e-17), LimitFit({}, None, 0.01)]
    >>> [fit.rms for fit in equally_good(fits, [0.3, 0.4])]
    [5e-17]
    """
    best = fits[0].rms
    exact = EXACT * float(np.mean(np.abs(t_n)))
    return [fit for fit in fits[1:] if fit.rms <= max((1.0 + EQUAL_RMS) * best, exact)]


def _refine_p(limit, beta, t_n, harmonics, best, grid):
    """Refine the coefficients and p together from the best grid point."""
    p0, x0 = best[0], best[1]
    lower, upper = _bounds(limit, len(x0))
    lower, upper = np.append(lower, 0.0), np.append(upper, 1.0)

    def residual(y):
        return _penalised_residual(limit, y[:-1], float(y[-1]), harmonics, beta, t_n)

    y0 = np.clip(np.append(x0, p0), lower + 1e-12, upper)
    sol = least_squares(residual, y0, bounds=(lower, upper), xtol=1e-15, ftol=1e-15, gtol=1e-15)
    pk = float(sol.x[-1])
    law = limit_law(limit, sol.x[:-1], pk, harmonics)
    if _convexity_deficit(law) > 0.0:
        return best
    rms = _rms(law, beta, t_n)
    return (pk, sol.x[:-1], rms, law) if rms < best[2] else best


def _tn_values(beta, t_n_model):
    if callable(t_n_model):
        return np.asarray(t_n_model(beta), dtype=float).reshape(-1)
    if hasattr(t_n_model, "traction_local"):
        return point_rule(t_n_model, beta).t_n
    return np.asarray(t_n_model, dtype=float).reshape(-1)


def fit_wear(beta, wear_rate, t_n_model):
    """Fit rate = a3 t_n(β)^q, eqn (37)₂ (eqn 36 with γ N v ≡ a3).

    ``t_n_model``: the t_n values at ``beta``, a function of β, or a friction law.
    The log-linear fit log rate = log a3 + q log t_n starts a least-squares refinement
    on the rates relative to their size.

    >>> beta = np.linspace(0, np.pi, 10)
    >>> t_n = 0.111 + 0.018 * (1 - np.cos(beta)) ** 3
    >>> fit = fit_wear(beta, 6.72 * t_n**2.78, t_n)
    >>> round(fit.a3, 10), round(fit.q, 10)
    (6.72, 2.78)
    """
    beta, rate = _check_data(beta, wear_rate, "wear_rate")
    t_n = _tn_values(beta, t_n_model)
    if t_n.size != rate.size:
        raise InputError("t_n", f"{t_n.size} values", f"must match the {rate.size} rates")
    if np.any(t_n <= 0.0) or np.any(rate <= 0.0):
        raise InputError("wear_rate", "<= 0", "t_n and wear rates must be > 0 (eqn 37)")
    log_t = np.log(t_n)
    if np.ptp(log_t) == 0.0:
        raise InputError("t_n", float(t_n[0]), "must vary with β to identify q")
    q0, log_a3 = np.polyfit(log_t, np.log(rate), 1)

    def residual(x):
        return (np.exp(x[0] + x[1] * log_t) - rate) / rate

    sol = least_squares(residual, [log_a3, q0], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    a3, q = float(np.exp(sol.x[0])), float(sol.x[1])
    rms = float(np.sqrt(np.mean((a3 * t_n**q - rate) ** 2)))
    return WearFit(a3, q, rms)


def fit_jacobs_model(beta, t_n, rate):
    """All four constants (a1, a2, a3, q) of eqn (37) from t_n(β) and wear rates.

    (a1, a2) by linear least squares on t_n; (a3, q) by :func:`fit_wear` on the fitted
    t_n; then both equations are refined together (residuals relative to the data).

    >>> beta = np.linspace(0, np.pi, 12)
    >>> t_n, rate = jacobs_model(beta)
    >>> [round(x, 9) for x in fit_jacobs_model(beta, t_n, rate)]
    [0.111, 0.018, 6.72, 2.78]
    """
    beta, t_n = _check_data(beta, t_n, "t_n")
    beta, rate = _check_data(beta, rate, "wear_rate")
    basis = np.stack([np.ones_like(beta), (1.0 - np.cos(beta)) ** 3], axis=-1)
    a1, a2 = np.linalg.lstsq(basis, t_n, rcond=None)[0]
    wear = fit_wear(beta, rate, jacobs_model(beta, a1, a2)[0])
    scale_t = float(np.sqrt(np.mean(t_n**2)))

    def residual(x):
        model_t = np.maximum(jacobs_model(beta, x[0], x[1])[0], 1e-300)
        model_r = np.exp(x[2] + x[3] * np.log(model_t))
        return np.concatenate([(model_t - t_n) / scale_t, (model_r - rate) / rate])

    x0 = [a1, a2, math.log(wear.a3), wear.q]
    sol = least_squares(residual, x0, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    a1, a2, log_a3, q = sol.x
    return float(a1), float(a2), float(math.exp(log_a3)), float(q)
