"""Contact response at all contact nodes at once: normal law, return map, tangent.

Pure functions of arrays: trial values and the committed state in, pressures,
tractions, statuses, the consistent tangent and the state increments out. No FE
objects inside. All vectors are in the plane's local tangent basis (t1[, t2]).

Tangential law (elastic slip + slip on the limit surface, non-associated flow):

    T_trial = T_n + ε_T Δs,           F(T) = |T| − p f(α) ≤ 0,
    T = T_trial − ε_T Δγ m,           m = e_β normal to the potential G at T, Δγ ≥ 0.

With T = p t(s) on the limit curve (``law.curve``) the slip condition is the scalar
equation r(s) = (T_trial − p t(s))·m⊥(s) = 0 with ε_T Δγ = (T_trial − p t(s))·m(s) > 0,
solved by bracketing and safeguarded Newton. Its linearisation gives the consistent,
nonsymmetric tangent:

    dT/dT_trial = −p t′ ⊗ m⊥ / r_s,   dT/dp = t + p t′ (t·m⊥) / r_s,
    r_s = −p t′·m⊥ − β′ (T_trial − p t)·m.

T follows the paper's sign (T·v = D > 0): the friction traction on the block is −T.
"""

import functools
from dataclasses import dataclass

import numpy as np

__all__ = [
    "ContactResponse",
    "normal_pressure",
    "contact_response",
    "friction_response",
    "solve_slip",
    "solve_on_grid",
    "N_BRACKET",
    "COARSE_BANDS",
    "OPEN",
    "STICK",
    "SLIP",
]

OPEN, STICK, SLIP = 0, 1, 2
#: cells of the coarse grid of slip directions (:func:`solve_slip`)
N_BRACKET = 32
#: distances from the centre cell searched one after the other on the coarse grid: the
#: return of a sliding step is mostly within two cells of the radial return
COARSE_BANDS = ((0, 2), (3, N_BRACKET))


@dataclass(frozen=True)
class ContactResponse:
    """Per-node response, local plane basis; k = number of tangential components."""

    pressure: np.ndarray  # (nc,) p ≥ 0
    dp_dgap: np.ndarray  # (nc,)
    traction: np.ndarray  # (nc, k) T (the block feels −T)
    dT_dslip: np.ndarray | None  # (nc, k, k); None: not asked for (``tangent=False``)
    dT_dgap: np.ndarray | None  # (nc, k); None: not asked for
    status: np.ndarray  # (nc,) OPEN / STICK / SLIP
    slip_increment: np.ndarray  # (nc, k) irreversible slip Δγ m of this step


def normal_pressure(gap, penalty, multiplier=None):
    """Penalty p = ε ⟨−g⟩, or augmented Lagrangian p = ⟨λ + ε(−g)⟩.

    Returns (p, dp/dg, active); a node at exactly zero trial pressure counts as active
    (p = 0 with the penalty stiffness), so that a block resting on the plane is held
    from the first Newton iteration on.
    """
    trial = -penalty * gap if multiplier is None else multiplier - penalty * gap
    active = trial >= 0.0
    return np.where(active, trial, 0.0), np.where(active, -penalty, 0.0), active


def _rotation(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


def _slip_residual(law, s, trial, p):
    """r(s), r_s(s), a·m, the curve point and (cos β, sin β) = m, for arrays s (nc,) or
    (nc, K), trial (nc, 2), p (nc,); a = T_trial − p t, m⊥ = (−sin β, cos β)."""
    cp = law.curve(s)
    cos_b, sin_b = np.cos(cp.beta), np.sin(cp.beta)
    extra = (1,) * (s.ndim - 1)
    pb = p.reshape(p.shape + extra)
    ax = trial[:, 0].reshape(p.shape + extra) - pb * cp.t[..., 0]
    ay = trial[:, 1].reshape(p.shape + extra) - pb * cp.t[..., 1]
    am = ax * cos_b + ay * sin_b
    r = ay * cos_b - ax * sin_b
    r_s = -pb * (cp.dt[..., 1] * cos_b - cp.dt[..., 0] * sin_b) - cp.dbeta * am
    return r, r_s, am, cp, cos_b, sin_b


def _residual(law, s, trial, p):
    """r(s), r_s(s) and a·m: what the root search needs."""
    return _slip_residual(law, s, trial, p)[:3]


def _cell_offsets(n_cells):
    """Cell ends relative to α_trial; cell 0 is centred on it, so the radial return α =
    α_trial (often, as for Coulomb or on the axes, the root itself) is mid-cell, where
    rounding cannot hide the change of sign."""
    return np.linspace(0.0, 2 * np.pi, n_cells + 1) - np.pi / n_cells


def solve_slip(law, trial, p, nearest_cells_first=True):
    """Parameter s of the returned force for slipping nodes (law axes).

    r(s) has at least two roots on the circle: the return (ε_T Δγ = a·m > 0) and a
    spurious one behind the limit curve (a·m < 0); strongly anisotropic curves (thin
    ellipses, m = c2/c1 ≈ 0.05) have more, close together near their tips. Candidate
    brackets of a grid of cells are tried nearest to the radial return first, and a root
    is accepted when a·m ≥ 0 (to rounding). Nodes whose return the grid misses (two
    roots in one cell) are retried on finer grids.

    Since the cells are tried nearest first, the coarse grid can be searched in bands of
    distance from the centre cell (the one around α_trial), r evaluated only at the ends
    of the band's cells: a node whose return lies within two cells of α_trial (most, in
    a sliding step) needs r at 7 points instead of 33 before Newton, and the accepted
    root is the one the whole grid would give. ``nearest_cells_first=False`` searches
    the whole grid at once.
    """
    s = np.full(len(p), np.nan)
    todo = np.ones(len(p), dtype=bool)
    bands = COARSE_BANDS if nearest_cells_first else ((0, N_BRACKET),)
    grids = [(N_BRACKET, band) for band in bands]
    grids += [(n_cells, (0, n_cells)) for n_cells in (32 * N_BRACKET, 512 * N_BRACKET)]
    for n_cells, band in grids:
        i = np.nonzero(todo)[0]
        s[i], todo[i] = solve_on_grid(law, trial[i], p[i], n_cells, band)
        if not todo.any():
            return s
    raise FloatingPointError("return map: no admissible slip direction bracketed")


def _admissible(am, trial):
    """ε_T Δγ = a·m ≥ 0, to rounding."""
    return am >= -1e-12 * np.hypot(trial[:, 0], trial[:, 1])


@functools.cache
def _band(n_cells, band):
    """Cells of the grid at distances ``band`` from the centre cell, their distances,
    the offsets of their ends from α_trial, and the columns of their ends in those."""
    cells = np.arange(n_cells)
    cell_distance = np.minimum(cells, n_cells - cells)
    cells = cells[(cell_distance >= band[0]) & (cell_distance <= band[1])]
    ends = np.unique(np.concatenate([cells, cells + 1]))
    lo_end, hi_end = np.searchsorted(ends, cells), np.searchsorted(ends, cells + 1)
    arrays = cells, cell_distance[cells], _cell_offsets(n_cells)[ends], lo_end, hi_end
    for a in arrays:
        a.flags.writeable = False
    return arrays


def solve_on_grid(law, trial, p, n_cells, band):
    """(s, todo) with brackets from the cells of a grid of ``n_cells`` around the circle
    whose distance to the centre cell is in ``band`` = (nearest, farthest)."""
    alpha_trial = np.arctan2(trial[:, 1], trial[:, 0])
    cells, cell_distance, offsets, lo_end, hi_end = _band(n_cells, band)
    grid = alpha_trial[:, None] + offsets[None, :]
    r, _, _ = _residual(law, grid, trial, p)
    change = r[:, lo_end] * r[:, hi_end] <= 0.0
    distance = np.where(change, cell_distance, n_cells + 1)
    # stable: of two cells at one distance the one after α_trial first
    order = np.argsort(distance, axis=1, kind="stable")
    s = np.full(len(p), np.nan)
    todo = np.ones(len(p), dtype=bool)
    rows = np.arange(len(p))
    for attempt in range(len(cells)):
        k = order[rows, attempt]
        valid = todo & (distance[rows, k] <= n_cells)
        if not valid.any():
            break
        i, k = rows[valid], k[valid]
        lo, hi = grid[i, lo_end[k]], grid[i, hi_end[k]]
        s_i, am = _bracketed_root(law, lo, hi, r[i, lo_end[k]], trial[i], p[i], r[i, hi_end[k]])
        ok = _admissible(am, trial[i])
        s[i[ok]] = s_i[ok]
        todo[i[ok]] = False
        if not todo.any():
            break
    return s, todo


def _bracketed_root(law, lo, hi, r_lo, trial, p, r_hi=None):
    """Safeguarded Newton for r(s) = 0 on [lo, hi] (a change of sign): (s, a·m at s).
    It starts from the secant of the bracket (``r_hi`` given) or its midpoint.

    Each node iterates until its own step or bracket is below rounding; converged nodes
    leave the arrays, so late nodes do not cost a curve evaluation of all.
    """
    s_root = np.empty(len(lo))
    am_root = np.empty(len(lo))
    have_am = np.zeros(len(lo), dtype=bool)
    node = np.arange(len(lo))
    trial_all, p_all = trial, p
    sign = np.where(r_lo <= 0.0, 1.0, -1.0)  # orient r to increase on [lo, hi]
    s = 0.5 * (lo + hi)
    if r_hi is not None:  # the secant through the bracket's ends: one Newton step closer
        with np.errstate(divide="ignore", invalid="ignore"):
            secant = lo - r_lo * (hi - lo) / (r_hi - r_lo)
        s = np.where(np.isfinite(secant) & (secant > lo) & (secant < hi), secant, s)
    for _ in range(100):
        rv, rs, am = _residual(law, s, trial, p)
        rv, rs = sign * rv, sign * rs
        lo = np.where(rv <= 0.0, s, lo)
        hi = np.where(rv >= 0.0, s, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            sn = s - rv / rs
        # a Newton step below rounding is convergence, not a reason to bisect (the
        # iterate may equal a bracket end, and bisecting would throw it away)
        done = (rv == 0.0) | (np.abs(sn - s) <= 4 * np.spacing(np.abs(s) + 1.0))
        bad = ~np.isfinite(sn) | (sn <= lo) | (sn >= hi)
        sn = np.where(bad, 0.5 * (lo + hi), sn)
        sn = np.where(done, s, sn)
        converged = (np.abs(sn - s) <= 4 * np.spacing(np.abs(sn) + 1.0)) | (
            hi - lo <= 4 * np.spacing(hi)
        )
        s = sn
        if converged.any():
            # a·m is that of the previous iterate: of the root where it did not move (done)
            out = node[converged]
            s_root[out], am_root[out], have_am[out] = s[converged], am[converged], done[converged]
            if converged.all():
                break
            go_on = ~converged
            node, s, lo, hi, sign = node[go_on], s[go_on], lo[go_on], hi[go_on], sign[go_on]
            trial, p = trial[go_on], p[go_on]
    else:
        s_root[node] = s
    redo = np.nonzero(~have_am)[0]
    if redo.size:
        am_root[redo] = _residual(law, s_root[redo], trial_all[redo], p_all[redo])[2]
    return s_root, am_root


def contact_response(
    gap,
    slip_increment,
    traction_old,
    law,
    penalty_normal,
    penalty_tangential,
    multiplier=None,
    slipping_before=None,
    tangent=True,
    nearest_cells_first=True,
    free_sliding=False,
):
    """The contact response of all nodes (see module docstring).

    Parameters
    ----------
    gap : (nc,) normal gap (negative: penetration)
    slip_increment : (nc, k) tangential displacement relative to the plane since the
        last converged step, k = 1 (2D) or 2 (3D)
    traction_old : (nc, k) committed tangential traction T_n (zero where open)
    law : friction law (``fefric.laws``) or None for frictionless contact
    penalty_normal, penalty_tangential : penalties (pressure per unit length)
    multiplier : (nc,) augmented-Lagrangian pressures λ, or None for penalty
    slipping_before : (nc,) bool, nodes that slipped in the last converged step. A trial
        force on the limit surface (to rounding) is stick or slip with the same traction;
        such nodes are reported as slipping (with zero slip), the others as sticking, so
        that a node held exactly at its limit keeps its status.
    tangent : compute the consistent tangent (``dT_dslip``, ``dT_dgap``); without it
        they are None (a residual evaluation needs none)
    nearest_cells_first : the search of the return (:func:`solve_slip`)
    free_sliding : with ``law`` None, the pressed nodes slide without friction (a
        ``friction = false`` segment of a frictional scene): their status is SLIP and
        their slip the whole tangential increment, the μ → 0 limit of the return map
        (without it, a frictionless scene's closed nodes are STICK and slip nothing)
    """
    gap = np.asarray(gap, dtype=float)
    nc = gap.size
    k = np.shape(slip_increment)[1]
    p, dp_dg, active = normal_pressure(gap, penalty_normal, multiplier)
    dT_dslip = dT_dgap = None
    if law is None:
        traction, dslip = np.zeros((nc, k)), np.zeros((nc, k))
        if tangent:
            dT_dslip, dT_dp = np.zeros((nc, k, k)), np.zeros((nc, k))
        status = np.where(active, STICK, OPEN)
        if free_sliding:
            pressed = active & (p > 0.0)
            status[pressed] = SLIP
            dslip[pressed] = np.asarray(slip_increment, dtype=float)[pressed]
    else:
        friction = (law, penalty_tangential, slipping_before, tangent, nearest_cells_first)
        traction, dT_dslip, dT_dp, status, dslip = _tangential_response(
            slip_increment, traction_old, p, active, *friction
        )
    if tangent:
        dT_dgap = dT_dp * dp_dg[:, None]
    return ContactResponse(p, dp_dg, traction, dT_dslip, dT_dgap, status, dslip)


def _tangential_response(
    slip_increment, traction_old, p, active, law, penalty, slipping_before, tangent, nearest
):
    """(traction, dT/dslip, dT/dp, status, slip increment) of the frictional nodes: the
    return map of the trial traction T_n + k_t Δs at the pressures ``p``."""
    nc, k = np.shape(slip_increment)
    closed = active & (p > 0.0)
    trial = np.where(closed[:, None], traction_old + penalty * slip_increment, 0.0)
    traction, dT_dtrial, dT_dp, status = friction_response(
        trial, p, active, law, slipping_before, tangent=tangent, nearest_cells_first=nearest
    )
    dT_dslip = penalty * dT_dtrial if tangent else None
    slipping = status == SLIP
    dslip = np.zeros((nc, k))
    dslip[slipping] = (trial[slipping] - traction[slipping]) / penalty
    return traction, dT_dslip, dT_dp, status, dslip


def friction_response(
    trial, pressure, active, law, on_limit=None, above=1.0, tangent=True, nearest_cells_first=True
):
    """The return map of trial tractions at given pressures, with its derivatives.

    Parameters
    ----------
    trial : (nc, k) trial tractions T_trial (local plane basis)
    pressure : (nc,) pressures p ≥ 0; the limit surface is p F₁ (F₁ at unit pressure)
    active : (nc,) bool, nodes in contact. One at p = 0 carries no traction but takes the
        stick tangent: it is about to be pressed, and the slip tangent at p = 0 (dT/dp =
        t(s) in a direction set by rounding) is a poor predictor
    law : friction law
    on_limit : (nc,) bool or None, nodes whose trial on the limit surface (to rounding)
        counts as slip (see :func:`contact_response`)
    above : a trial slips where it exceeds ``above`` times the limit (1 + 1e-12 makes a
        trial on the limit surface stick whatever its rounding)
    tangent : compute the derivatives (else None)
    nearest_cells_first : the search of the return (:func:`solve_slip`)

    Returns
    -------
    traction : (nc, k) T, on or inside the limit surface
    dT_dtrial : (nc, k, k) ∂T/∂T_trial (the identity at stick)
    dT_dp : (nc, k) ∂T/∂p (zero at stick)
    status : (nc,) OPEN / STICK / SLIP
    """
    nc, k = np.shape(trial)
    closed = active & (pressure > 0.0)
    traction = np.where(closed[:, None], trial, 0.0)
    dT_dtrial = dT_dp = None
    if tangent:
        dT_dtrial = np.zeros((nc, k, k))
        dT_dtrial[active] = np.eye(k)
        dT_dp = np.zeros((nc, k))
    status = np.where(active, STICK, OPEN)
    on_limit = np.zeros(nc, dtype=bool) if on_limit is None else on_limit
    args = (law, traction.copy(), pressure * above, closed, on_limit, traction, dT_dtrial, dT_dp)
    if k == 1:
        _return_1d(*args, status, pressure)
    else:
        _return_2d(*args, status, pressure, nearest_cells_first)
    return traction, dT_dtrial, dT_dp, status


_ON_LIMIT = 1.0 - 1e-12


def _return_1d(law, trial, above, closed, on_limit, traction, dT_dtrial, dT_dp, status, p):
    """Plane strain: slip along ±t1 with t_n(β = 0) forward and t_n(β = π) backward;
    ``above`` is the pressure the trial is compared with (p, or p times a margin)."""
    mu_forward, mu_backward = law.in_plane_coefficients()
    tr = trial[:, 0]
    forward = closed & ((tr > mu_forward * above) | (on_limit & (tr >= _ON_LIMIT * mu_forward * p)))
    backward = closed & (
        (tr < -mu_backward * above) | (on_limit & (tr <= -_ON_LIMIT * mu_backward * p))
    )
    backward &= ~forward
    for mask, mu in ((forward, mu_forward), (backward, -mu_backward)):
        traction[mask, 0] = mu * p[mask]
        status[mask] = SLIP
        if dT_dtrial is not None:
            dT_dtrial[mask] = 0.0
            dT_dp[mask, 0] = mu


def _return_2d(
    law, trial, above, closed, on_limit, traction, dT_dtrial, dT_dp, status, p, nearest_first
):
    """The return of the slipping nodes in 3D (k = 2): their tractions, statuses and,
    where ``dT_dtrial`` is given, the consistent tangent (module docstring)."""
    rot = _rotation(law.theta)
    trial_law = trial @ rot  # components in the law's axes (Qᵀ T)
    alpha = np.arctan2(trial_law[:, 1], trial_law[:, 0])
    f = law.f_local(alpha)
    size = np.hypot(trial_law[:, 0], trial_law[:, 1])
    limit = p * f
    slip = closed & ((size > above * f) | (on_limit & (size >= _ON_LIMIT * limit) & (limit > 0.0)))
    if not slip.any():
        return
    tr, ps = trial_law[slip], p[slip]
    s = solve_slip(law, tr, ps, nearest_first)
    _, r_s, _, cp, cos_b, sin_b = _slip_residual(law, s, tr, ps)
    traction[slip] = (ps[:, None] * cp.t) @ rot.T
    status[slip] = SLIP
    if dT_dtrial is None:
        return
    m_perp = np.stack([-sin_b, cos_b], -1)
    # consistent tangent in law axes, then rotated: dT/dT_trial = Q (u ⊗ m⊥) Qᵀ
    # (u = −p t′/r_s) of rank one: Q (u ⊗ m⊥) Qᵀ = Qu ⊗ Qm⊥
    qu = (-ps / r_s)[:, None] * cp.dt @ rot.T
    qm_perp = m_perp @ rot.T
    t_m_perp = cp.t[:, 1] * cos_b - cp.t[:, 0] * sin_b
    dT_dp_law = cp.t + ps[:, None] * cp.dt * (t_m_perp / r_s)[:, None]
    dT_dtrial[slip] = qu[:, :, None] * qm_perp[:, None, :]
    dT_dp[slip] = dT_dp_law @ rot.T
