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

from dataclasses import dataclass

import numpy as np

__all__ = ["ContactResponse", "normal_pressure", "contact_response", "OPEN", "STICK", "SLIP"]

OPEN, STICK, SLIP = 0, 1, 2
_N_BRACKET = 32


@dataclass(frozen=True)
class ContactResponse:
    """Per-node response, local plane basis; k = number of tangential components."""

    pressure: np.ndarray  # (nc,) p ≥ 0
    dp_dgap: np.ndarray  # (nc,)
    traction: np.ndarray  # (nc, k) T (the block feels −T)
    dT_dslip: np.ndarray  # (nc, k, k)
    dT_dgap: np.ndarray  # (nc, k)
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
    """r(s), r_s(s) and the curve quantities, for arrays s (nc, K), trial (nc, 2), p (nc,)."""
    cp = law.curve(s)
    m = np.stack([np.cos(cp.beta), np.sin(cp.beta)], -1)
    m_perp = np.stack([-m[..., 1], m[..., 0]], -1)
    extra = (1,) * (s.ndim - 1)
    pb = p.reshape(p.shape + extra)
    a = trial.reshape(trial.shape[:1] + extra + (2,)) - pb[..., None] * cp.t
    r = np.sum(a * m_perp, -1)
    am = np.sum(a * m, -1)
    r_s = -pb * np.sum(cp.dt * m_perp, -1) - cp.dbeta * am
    return r, r_s, am, cp, m, m_perp


def _solve_slip(law, trial, p):
    """Parameter s of the returned force for slipping nodes (law axes).

    r(s) has at least two roots on the circle: the return (ε_T Δγ = a·m > 0) and a
    spurious one behind the limit curve (a·m < 0); strongly anisotropic curves (thin
    ellipses, m = c2/c1 ≈ 0.05) have more, close together near their tips. Candidate
    brackets of a grid of cells are tried nearest to the radial return first, and a root
    is accepted when a·m ≥ 0 (to rounding). Nodes whose return the grid misses (two
    roots in one cell) are retried on finer grids.
    """
    s = np.full(len(p), np.nan)
    todo = np.ones(len(p), dtype=bool)
    for n_cells in (_N_BRACKET, 32 * _N_BRACKET, 512 * _N_BRACKET):
        i = np.nonzero(todo)[0]
        s[i], todo[i] = _solve_on_grid(law, trial[i], p[i], n_cells)
        if not todo.any():
            return s
    raise FloatingPointError("return map: no admissible slip direction bracketed")


def _solve_on_grid(law, trial, p, n_cells):
    """(s, todo) with brackets from ``n_cells`` cells around the circle."""
    alpha_trial = np.arctan2(trial[:, 1], trial[:, 0])
    # the radial return α = α_trial is often (Coulomb, axes) the root itself: keep it
    # mid-cell so that rounding cannot hide the change of sign
    offsets = np.linspace(0.0, 2 * np.pi, n_cells + 1) - np.pi / n_cells
    grid = alpha_trial[:, None] + offsets[None, :]
    r, _, _, _, _, _ = _slip_residual(law, grid, trial, p)
    change = r[:, :-1] * r[:, 1:] <= 0.0
    cells = np.arange(n_cells)
    distance = np.where(change, np.minimum(cells, n_cells - cells), n_cells + 1)
    order = np.argsort(distance, axis=1, kind="stable")
    s = np.full(len(p), np.nan)
    todo = np.ones(len(p), dtype=bool)
    rows = np.arange(len(p))
    scale = np.hypot(trial[:, 0], trial[:, 1])
    for attempt in range(n_cells):
        k = order[rows, attempt]
        valid = todo & (distance[rows, k] <= n_cells)
        if not valid.any():
            break
        i = rows[valid]
        s_i = _bracketed_root(law, grid[i, k[i]], grid[i, k[i] + 1], r[i, k[i]], trial[i], p[i])
        _, _, am, _, _, _ = _slip_residual(law, s_i, trial[i], p[i])
        ok = am >= -1e-12 * scale[i]
        s[i[ok]] = s_i[ok]
        todo[i[ok]] = False
        if not todo.any():
            break
    return s, todo


def _bracketed_root(law, lo, hi, r_lo, trial, p):
    """Safeguarded Newton for r(s) = 0 on [lo, hi] (a change of sign)."""
    sign = np.where(r_lo <= 0.0, 1.0, -1.0)  # orient r to increase on [lo, hi]
    s = 0.5 * (lo + hi)
    for _ in range(100):
        rv, rs, _, _, _, _ = _slip_residual(law, s, trial, p)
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
        step = np.abs(sn - s)
        s = sn
        if np.all((step <= 4 * np.spacing(np.abs(s) + 1.0)) | (hi - lo <= 4 * np.spacing(hi))):
            break
    return s


def contact_response(
    gap,
    slip_increment,
    traction_old,
    law,
    penalty_normal,
    penalty_tangential,
    multiplier=None,
    slipping_before=None,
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
        such nodes take the slip branch's tangent, the others the stick tangent. At the
        start of a step every slipping node sits exactly there, so the first Newton
        iteration continues the slip of the last step instead of predicting stick.
    """
    gap = np.asarray(gap, dtype=float)
    nc = gap.size
    k = np.shape(slip_increment)[1]
    p, dp_dg, active = normal_pressure(gap, penalty_normal, multiplier)
    traction = np.zeros((nc, k))
    dT_dslip = np.zeros((nc, k, k))
    dT_dp = np.zeros((nc, k))
    status = np.where(active, STICK, OPEN)
    dslip = np.zeros((nc, k))
    if law is not None:
        # friction needs pressure; a node just touching (p = 0) carries no traction but
        # takes the stick tangent: it is about to be pressed, and the slip tangent at
        # p = 0 (dT/dp = t(s) in a direction set by rounding) is a poor predictor
        closed = active & (p > 0.0)
        trial = np.where(closed[:, None], traction_old + penalty_tangential * slip_increment, 0.0)
        traction[closed] = trial[closed]
        dT_dslip[active] = penalty_tangential * np.eye(k)
        on_limit = np.zeros(nc, dtype=bool) if slipping_before is None else slipping_before
        args = (law, trial, p, closed, on_limit, traction, dT_dslip, dT_dp, status)
        (_return_1d if k == 1 else _return_2d)(*args)
        slipping = status == SLIP
        dslip[slipping] = (trial[slipping] - traction[slipping]) / penalty_tangential
    return ContactResponse(
        pressure=p,
        dp_dgap=dp_dg,
        traction=traction,
        dT_dslip=dT_dslip,
        dT_dgap=dT_dp * dp_dg[:, None],
        status=status,
        slip_increment=dslip,
    )


_ON_LIMIT = 1.0 - 1e-12


def _return_1d(law, trial, p, closed, on_limit, traction, dT_dslip, dT_dp, status):
    """Plane strain: slip along ±t1 with t_n(β = 0) forward and t_n(β = π) backward."""
    mu_forward, mu_backward = law.in_plane_coefficients()
    tr = trial[:, 0]
    forward = closed & ((tr > mu_forward * p) | (on_limit & (tr >= _ON_LIMIT * mu_forward * p)))
    backward = closed & (
        (tr < -mu_backward * p) | (on_limit & (tr <= -_ON_LIMIT * mu_backward * p))
    )
    backward &= ~forward
    for mask, mu in ((forward, mu_forward), (backward, -mu_backward)):
        traction[mask, 0] = mu * p[mask]
        dT_dslip[mask] = 0.0
        dT_dp[mask, 0] = mu
        status[mask] = SLIP


def _return_2d(law, trial, p, closed, on_limit, traction, dT_dslip, dT_dp, status):
    rot = _rotation(law.theta)
    trial_law = trial @ rot  # components in the law's axes (Qᵀ T)
    alpha = np.arctan2(trial_law[:, 1], trial_law[:, 0])
    limit = p * law.f_local(alpha)
    size = np.hypot(trial_law[:, 0], trial_law[:, 1])
    slip = closed & ((size > limit) | (on_limit & (size >= _ON_LIMIT * limit) & (limit > 0.0)))
    if not slip.any():
        return
    tr, ps = trial_law[slip], p[slip]
    s = _solve_slip(law, tr, ps)
    r, r_s, am, cp, m, m_perp = _slip_residual(law, s, tr, ps)
    t_new = ps[:, None] * cp.t
    # consistent tangent in law axes, then rotated: dT/dΔs = Q (dT/dT_trial) Qᵀ ε
    dT_dtrial = -ps[:, None, None] * cp.dt[:, :, None] * m_perp[:, None, :] / r_s[:, None, None]
    dT_dp_law = cp.t + ps[:, None] * cp.dt * (np.sum(cp.t * m_perp, -1) / r_s)[:, None]
    traction[slip] = t_new @ rot.T
    dT_dslip[slip] = dT_dslip[slip] @ (rot @ dT_dtrial @ rot.T)
    dT_dp[slip] = dT_dp_law @ rot.T
    status[slip] = SLIP
