"""Small vectorised numerical helpers shared by the law modules."""

import numpy as np

__all__ = ["wrap_pi", "snap_to_axes", "cos_sin", "monotone_root"]

_AXIS_ULPS = 4.0


def wrap_pi(x):
    """Wrap angles into [-π, π)."""
    return (np.asarray(x, dtype=float) + np.pi) % (2.0 * np.pi) - np.pi


def snap_to_axes(angle):
    """Return (angle, on_axis): angles within 4 ulp of kπ/2 are set exactly to kπ/2.

    ERRATA §3.6: an input on a symmetry axis is treated as lying exactly on it, since the
    force–slip map can be singular there.
    """
    angle = np.asarray(angle, dtype=float)
    k = np.round(angle / (0.5 * np.pi))
    axis = k * (0.5 * np.pi)
    tol = _AXIS_ULPS * np.spacing(np.maximum(np.abs(angle), np.abs(axis)) + np.finfo(float).tiny)
    on_axis = np.abs(angle - axis) <= tol
    return np.where(on_axis, axis, angle), on_axis


def monotone_root(fun, lo, hi, x0=None, max_iter=200):
    """Root of a nondecreasing scalar function on [lo, hi], elementwise.

    Safeguarded Newton: a Newton step is taken when it stays inside the bracket,
    otherwise the bracket is bisected. ``fun(x)`` returns ``(r, dr)``. Requires
    r(lo) <= 0 <= r(hi). Converges to a few ulp of the root; where r is flat the
    result is any point of the (numerically) flat set.
    """
    lo = np.array(lo, dtype=float, copy=True)
    hi = np.array(hi, dtype=float, copy=True)
    x = 0.5 * (lo + hi) if x0 is None else np.clip(np.array(x0, dtype=float), lo, hi)
    active = np.ones(x.shape, dtype=bool)
    for _ in range(max_iter):
        idx = np.nonzero(active)
        xa = x[idx]
        r, dr = fun(xa, idx)
        lo_a = np.where(r <= 0.0, xa, lo[idx])
        hi_a = np.where(r >= 0.0, xa, hi[idx])
        with np.errstate(divide="ignore", invalid="ignore"):
            xn = xa - r / dr
        bad = ~np.isfinite(xn) | (xn <= lo_a) | (xn >= hi_a)
        xn = np.where(bad, 0.5 * (lo_a + hi_a), xn)
        xn = np.where(r == 0.0, xa, xn)
        lo[idx], hi[idx] = lo_a, hi_a
        tol = 2.0 * np.spacing(np.abs(xn) + 1.0)
        done = (np.abs(xn - xa) <= tol) | (hi_a - lo_a <= tol) | (r == 0.0)
        x[idx] = xn
        active[idx] = ~done
        if not active.any():
            break
    return x


def cos_sin(angle):
    """cos and sin, exact (0, ±1) for angles within 4 ulp of kπ/2.

    Closed forms with exponents 1/(n − 1) amplify cos(fl(π/2)) = 6e-17 (ERRATA §3.6).
    """
    snapped, on_axis = snap_to_axes(angle)
    k = np.mod(np.round(snapped / (0.5 * np.pi)), 4).astype(int)
    c = np.where(on_axis, np.array([1.0, 0.0, -1.0, 0.0])[k], np.cos(snapped))
    s = np.where(on_axis, np.array([0.0, 1.0, 0.0, -1.0])[k], np.sin(snapped))
    return c, s
