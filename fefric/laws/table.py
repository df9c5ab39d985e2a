"""Build friction laws from the ``[friction]`` table of a law or scene file.

Every parameter is checked, and a non-convex potential is rejected with the admissible
range of p (ERRATA §2, §3.5). Errors are :class:`fefric.errors.InputError` naming the
key, the value and what is allowed.
"""

import math
from typing import NamedTuple

import numpy as np

from ..errors import InputError
from ..validate import (
    FRICTION_RANGE,
    MISSING,
    SUPERELLIPSE_N,
    SUPERELLIPSE_POWER,
    angle,
    check_keys,
    check_table,
    choice,
    number,
    read_toml,
    required,
    vector,
)
from . import asperity
from .law import AsperityLaw, PotentialLaw
from .limits import AsperityLimit, Coulomb, Elliptic, Fourier, Superelliptic
from .potentials import Associated, EllipticPotential, PowerPotential

__all__ = ["law_from_table", "load_law", "LawFile", "admissible_p", "LIMIT_KEYS"]

LIMIT_KEYS = {
    "coulomb": ("mu",),
    "elliptic": ("c1", "c2"),
    "superelliptic": ("c1", "c2", "n"),
    "fourier": ("a",),
    "asperity": ("mu", "phi", "phi1", "phi2"),
}
COMMON_KEYS = ("limit", "theta", "potential", "p")
POTENTIALS = ("associated", "elliptic", "power", "asperity")
_GRID = np.linspace(0.0, 2.0 * np.pi, 4097)[:-1]
#: Fourier terms a law table may have (cos 2kα on the grid: 8 points per period at k = 256)
_MAX_HARMONICS = 256
_MARGIN_TOL = -1e-9


def _parameter(table, key, prefix, **bounds):
    """The required number ``table[key]`` within ``bounds`` (see :func:`number`)."""
    return number(required(table, key, prefix), f"{prefix}.{key}", **bounds)


_COEFFICIENT = {"low": FRICTION_RANGE[0], "high": FRICTION_RANGE[1]}


def _limit(table, name, prefix):
    if name == "coulomb":
        return Coulomb(_parameter(table, "mu", prefix, **_COEFFICIENT))
    if name in ("elliptic", "superelliptic"):
        c1 = _parameter(table, "c1", prefix, **_COEFFICIENT)
        c2 = _parameter(table, "c2", prefix, **_COEFFICIENT)
        if name == "elliptic":
            return Elliptic(c1, c2)
        low, high = SUPERELLIPSE_N
        n = _parameter(table, "n", prefix, low=low, high=high)
        # the powers c^-n of eqn (58) must be doubles with room for their products
        largest = math.log10(SUPERELLIPSE_POWER) / max(abs(math.log10(c)) for c in (c1, c2))
        if n > largest:
            raise InputError(
                f"{prefix}.n",
                table["n"],
                f"must be <= {largest:.3g} with c1 = {c1:g}, c2 = {c2:g} (c^-n must stay "
                f"below {SUPERELLIPSE_POWER:g})",
            )
        return Superelliptic(c1, c2, n)
    if name == "fourier":
        a = table.get("a")
        if not isinstance(a, list) or not a:
            raise InputError(f"{prefix}.a", a, "must be a list of numbers [a0, a1, ...]")
        bound = FRICTION_RANGE[1]
        coefficients = vector(a, f"{prefix}.a", item=lambda v, k: number(v, k, -bound, bound))
        if len(coefficients) > _MAX_HARMONICS:
            raise InputError(f"{prefix}.a", a, f"must have at most {_MAX_HARMONICS} terms")
        lim = Fourier(coefficients)
        f = lim.f(_GRID)
        if f.min() < FRICTION_RANGE[0] or f.max() > FRICTION_RANGE[1]:
            low, high = FRICTION_RANGE
            raise InputError(
                f"{prefix}.a",
                a,
                f"f(α) = Σ a_k cos 2kα must be in [{low:g}, {high:g}] for every α (it is in "
                f"[{f.min():.4g}, {f.max():.4g}])",
            )
        return lim
    raise AssertionError(name)


def _asperity_angles(table, prefix):
    if "phi" in table and ("phi1" in table or "phi2" in table):
        raise InputError(f"{prefix}.phi", table["phi"], "give either phi or phi1 and phi2")
    keys = ("phi", "phi") if "phi" in table else ("phi1", "phi2")
    bounds = {"low": 0.0, "high": 0.5 * np.pi, "high_open": True}
    phi1, phi2 = (_parameter(table, key, prefix, **bounds) for key in keys)
    return phi1, phi2, keys


def admissible_p(limit, n_grid=201):
    """Intervals of p ∈ [0, 1] for which g = f^p is convex (ERRATA §2, §3.5).

    The curvature margin is scanned on a grid of p and each change of sign refined by
    bisection. Returns a list of (p_low, p_high).
    """
    from .law import convexity_margin

    on_grid = limit.f(_GRID), limit.df(_GRID), limit.d2f(_GRID)

    def margins(p, alpha=None):
        if alpha is None:
            f, df, d2f = on_grid
        else:
            f, df, d2f = limit.f(alpha), limit.df(alpha), limit.d2f(alpha)
        if p == 0.0:  # g = 1, the circle (p f^(p−1) f″ would be 0 · (−∞) at a tip)
            return convexity_margin(np.ones_like(f), np.zeros_like(f), np.zeros_like(f))
        g = f**p
        dg = p * f ** (p - 1) * df
        d2g = p * (p - 1) * f ** (p - 2) * df**2 + p * f ** (p - 1) * d2f
        return convexity_margin(g, dg, d2g)

    def worst(p):
        # the grid minimum, refined by zooming in around the lowest grid points (the
        # worst angle can be sharply located, e.g. at the flat sides of a thin ellipse)
        m = margins(p)
        value = float(np.min(m))
        step = _GRID[1] - _GRID[0]
        for i in np.argsort(m)[:2]:
            centre, half = _GRID[i], step
            for _ in range(3):
                alpha = centre + np.linspace(-half, half, 33)
                local = margins(p, alpha)
                j = int(np.argmin(local))
                value = min(value, float(local[j]))
                centre, half = alpha[j], half / 16
        return value

    ps = np.linspace(0.0, 1.0, n_grid)
    ok = np.array([worst(p) >= _MARGIN_TOL for p in ps])
    intervals, start = [], None
    for i, good in enumerate(ok):
        if good and start is None:
            start = ps[i] if i == 0 else _edge(worst, ps[i - 1], ps[i])
        if not good and start is not None:
            intervals.append((start, _edge(worst, ps[i], ps[i - 1])))
            start = None
    if start is not None:
        intervals.append((start, 1.0))
    return intervals


def _edge(worst, bad, good):
    for _ in range(50):
        mid = 0.5 * (bad + good)
        bad, good = (bad, mid) if worst(mid) >= _MARGIN_TOL else (mid, good)
    return good


def _format_intervals(intervals):
    if not intervals:
        return "none"
    return " ∪ ".join(f"[{lo:.6g}, {hi:.6g}]" for lo, hi in intervals)


def law_from_table(table, key="friction"):
    """A friction law from a ``[friction]`` table (a dict).

    >>> law = law_from_table({"limit": "coulomb", "mu": 0.3})
    >>> law.in_plane_coefficients()
    (0.3, 0.3)
    >>> law_from_table({"limit": "elliptic", "c1": 0.4, "c2": -0.2})
    Traceback (most recent call last):
    ...
    fefric.errors.InputError: friction.c2 = -0.2: must be in [1e-12, 1000]
    """
    prefix = key
    check_table(table, prefix)
    name = choice(table.get("limit"), f"{prefix}.limit", tuple(LIMIT_KEYS))
    check_keys(table, COMMON_KEYS + LIMIT_KEYS[name], prefix)
    theta = angle(table.get("theta", PotentialLaw.theta), f"{prefix}.theta")
    pot_name, p = _potential_choice(table, name, prefix)
    if name == "asperity":
        mu = _parameter(table, "mu", prefix, **_COEFFICIENT)
        phi1, phi2, keys = _asperity_angles(table, prefix)
        for k, phi in zip(keys, (phi1, phi2), strict=True):
            mu_cr = asperity.critical_mu(phi)
            if mu >= mu_cr:
                raise InputError(
                    f"{prefix}.mu", mu, f"must be < mu_cr = cot({k}) = {mu_cr:.6g} (eqn 6)"
                )
        if pot_name == "asperity":
            law = AsperityLaw(mu, phi1, phi2, theta)
            if not law.symmetric:
                _check_monotone(law, prefix)
            return law
        if phi1 != phi2:
            raise InputError(
                f"{prefix}.potential",
                pot_name,
                "the asymmetric asperity surface (phi1 != phi2) has only its own rule; "
                "omit potential",
            )
        limit = AsperityLimit(mu, phi1)
    else:
        limit = _limit(table, name, prefix)

    if pot_name == "associated":
        potential = Associated(limit)
    elif pot_name == "elliptic":
        m = limit.c2 / limit.c1
        potential = EllipticPotential(limit.c1, limit.c1 * m**p)
    else:
        potential = PowerPotential(limit, p)
    law = PotentialLaw(limit, potential, theta, p)
    _check_convex(law, pot_name, prefix)
    return law


def _potential_choice(table, limit_name, prefix):
    """The potential's name and its exponent p (None where it has none), checked against
    the limit surface's name."""
    default = "asperity" if limit_name == "asperity" else "associated"
    name = choice(table.get("potential", default), f"{prefix}.potential", POTENTIALS)
    if name == "asperity" and limit_name != "asperity":
        raise InputError(f"{prefix}.potential", name, "only for limit = 'asperity'")
    if name == "elliptic" and limit_name not in ("elliptic", "superelliptic"):
        raise InputError(
            f"{prefix}.potential", name, "only for limit = 'elliptic' or 'superelliptic'"
        )
    if name in ("elliptic", "power"):
        return name, _parameter(table, "p", prefix, low=0.0, high=1.0)
    if "p" in table:
        raise InputError(f"{prefix}.p", table["p"], f"not used with potential = '{name}'")
    return name, None


def _check_convex(law, pot_name, prefix):
    """An InputError where the law's potential is not convex on the grid of directions."""
    worst = float(np.min(law.potential_convexity_margin(_GRID)))
    if worst >= _MARGIN_TOL:
        return
    if pot_name == "power":
        allowed_p = _format_intervals(admissible_p(law.limit))
        raise InputError(
            f"{prefix}.p", law.p, f"g = f^p is not convex for this limit; admissible p: {allowed_p}"
        )
    raise InputError(
        f"{prefix}.potential",
        pot_name,
        f"the potential (g = f) is not convex (curvature margin {worst:.3g}); "
        "use potential = 'power' with an admissible p",
    )


def _check_monotone(law, prefix):
    beta = _GRID
    if np.min(law._dalpha_dbeta(beta)) <= 0.0:
        raise InputError(
            f"{prefix}.phi1",
            law.phi1,
            "the asperity rule is not monotone (non-convex potential) for these angles",
        )


class LawFile(NamedTuple):
    """The laws of a law file: ``friction`` (as :func:`law_from_table` builds it from
    the ``[friction]`` table) and ``wear`` (a :class:`~fefric.laws.wear.WearLaw`, or None
    without a ``[wear]`` table). A tuple: ``law, wear = load_law(path)``."""

    friction: object
    wear: object


def load_law(path):
    """Read a law file (TOML with a ``[friction]`` and an optional ``[wear]`` table).

    :func:`law_from_table` builds the friction law of one table; a file may hold a
    wear law as well, so this returns both, as a :class:`LawFile`
    ``(friction, wear)``.
    """
    from .wear import wear_from_table

    data = read_toml(path)
    try:
        check_keys(data, ("friction", "wear"), "")
        if "friction" not in data:
            raise InputError("friction", MISSING, "a [friction] table is required")
        law = law_from_table(data["friction"])
        wear = wear_from_table(data["wear"]) if "wear" in data else None
    except InputError as err:
        raise err.in_file(str(path)) from None
    return LawFile(law, wear)
