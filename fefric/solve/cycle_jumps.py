"""Cycle jumping with an error estimate: the wear over many cycles as an ODE in the cycle
count, integrated by an L-stable Rosenbrock method with an embedded error estimate.

The slow variable of a wear run is the wear profile y: the block's wear depth at its
contact nodes (and the counterface's on its grid). One cycle computed from a profile y
gives the wear of that cycle, F(y), with the exact physics of the cycle, and from the
pressure sensitivities of its steps (:mod:`fefric.solve.wear_sensitivity`) the Jacobian
A = ∂F/∂y = Σ_steps diag(Δw/p) ∂p/∂y. Over many cycles dy/dn = F(y), n the cycle count.
This equation is stiff: a depth that differs from node to node relaxes within about a
cycle (the pressure there answers with the contact stiffness, ~E/h), while the profile
as a whole evolves over hundreds of cycles. An explicit jump longer than 2/|λ| cycles,
λ the largest eigenvalue of A (:func:`explicit_limit`), makes the pressure oscillate from
node to node and grow; an explicit factor k on every step's wear (``cycles.accelerate``)
is held below its own bound by the step cuts of ``solver.max_wear_increment``.

ROS2 (Verwer, Spee, Blom & Hundsdorfer, SIAM J. Sci. Comput. 20 (1999)), γ = 1 + 1/√2,
is L-stable and of second order for any A (a W-method). A jump of h cycles from y_n takes
two computed cycles:

    (I − γ h A) k1 = F(y_n),
    (I − γ h A) k2 = F(y_n + h k1) − 2 k1,
    y_{n+1} = y_n + (3/2) h k1 + (1/2) h k2,

and the embedded first-order solution y_n + h k1 estimates its error, e = (h/2)(k1 + k2).
The estimate is filtered through (I − γ h A₂)⁻¹, A₂ the Jacobian of the second cycle
(Hairer & Wanner, Solving ODEs II, IV.8): a stiff component's error is relaxed by the wear
itself within a cycle and is not counted as if it lasted. The counterface's wear, whose
pressure feedback is spread over its track, is integrated explicitly (A = 0 on it: Heun's
rule). A jump is accepted when ‖e‖∞ ≤ tol · max|y_{n+1}|, and the next h follows from the
estimate's order (:func:`next_jump`). A jump shorter than :data:`SHORTEST_JUMP` cycles is
not worth its two computed cycles: the first of them is then kept as a computed cycle,
and jumping is tried again after 1, 2, 4, ... computed cycles. Jumps are whole cycles.

Where the contact spreads (a worn cylinder flattening), nodes enter it one ring at a time,
and the wear rate has a kink at each entry: the Jacobian of a cycle has no row for a node
that did not wear, so a jump across an entry leaves that node unworn while its
neighbours recede, and its second cycle loads it (the raw estimate rejects the jump).
Such entries are events, located as an ODE solver locates them: the least gap of each open
node over a cycle at y_n and at y_n + h k1 give its closing per cycle, and the next jump
ends :data:`ENTRY_PAST` past the first entry they predict, so that its second cycle wears
the entering node and the jump after it has the node's row; a jump rejected only at the
nodes that entered is retried ending at the predicted entry, once (a retry that fails
too means the prediction was wrong; the error chooses the next). These choose the jumps'
lengths only: every jump is still accepted by its error estimate.
"""

import numpy as np

__all__ = [
    "GAMMA",
    "SHORTEST_JUMP",
    "stage_one",
    "stage_two",
    "filtered_error",
    "next_jump",
    "explicit_limit",
    "entry_limit",
]

#: ROS2's γ: L-stable
GAMMA = 1.0 + 1.0 / np.sqrt(2.0)
#: the shortest jump, in cycles (a jump costs two computed cycles)
SHORTEST_JUMP = 2.0
#: the safety factor of the jump's size and the bounds of its change from jump to jump
SAFETY, SHRINK, GROW = 0.8, 0.2, 2.0
#: a jump predicted to cross a node's entry into the contact ends this fraction of the
#: time to it past it; retried after only its entering nodes erred, SHRINK_ENTRY shorter
ENTRY_PAST, SHRINK_ENTRY = 0.25, 0.9


def _solve(jacobian, h, rhs):
    """(I − γ h A)⁻¹ rhs; A = None: the identity (an explicit component)."""
    if jacobian is None:
        return np.array(rhs, dtype=float)
    matrix = np.eye(len(rhs)) - GAMMA * h * jacobian
    return np.linalg.solve(matrix, rhs)


def stage_one(rate, jacobian, h):
    """k1 = (I − γ h A)⁻¹ F(y_n): the second cycle is computed from y_n + h k1.

    >>> k1 = stage_one(np.array([1.0]), np.array([[-1.0]]), 2.0)
    >>> bool(np.isclose(k1[0], 1.0 / (1.0 + 2.0 * GAMMA)))
    True
    """
    return _solve(jacobian, h, rate)


def stage_two(start, rate_one, rate_two, jacobian, h):
    """(y_{n+1}, the raw error estimate (h/2)(k1 + k2)) from y_n, F(y_n), F(y_n + h k1).

    A linear equation y' = λ y is integrated with ROS2's stability function R(hλ):

    >>> lam, h, y = -3.0, 0.5, np.array([1.0])
    >>> k1 = stage_one(lam * y, np.array([[lam]]), h)
    >>> y1, _ = stage_two(y, lam * y, lam * (y + h * k1), np.array([[lam]]), h)
    >>> z = h * lam
    >>> r = (1 + (1 - 2 * GAMMA) * z) / (1 - GAMMA * z) ** 2  # R(z) of ROS2
    >>> bool(np.isclose(y1[0], r))
    True
    """
    k1 = _solve(jacobian, h, rate_one)
    k2 = _solve(jacobian, h, rate_two - 2.0 * k1)
    return start + 1.5 * h * k1 + 0.5 * h * k2, 0.5 * h * (k1 + k2)


def filtered_error(raw, jacobian, h):
    """The error estimate with its stiff components relaxed: (I − γ h A)⁻¹ e."""
    return _solve(jacobian, h, raw)


def next_jump(h, error, tolerance, order=2, largest=None):
    """The jump after one of ``h`` cycles whose error (relative) was ``error``: h times
    SAFETY (tol / error)^(1/order), within SHRINK h and ``largest`` (default GROW h). The
    estimate is of the first-order solution, whose local error grows as h²: ``order`` 2.

    >>> next_jump(10.0, 0.04, 0.01)  # four times too large an error: half the jump, less
    4.0
    """
    largest = GROW * h if largest is None else largest
    if error <= 0.0:
        return largest
    factor = SAFETY * (tolerance / error) ** (1.0 / order)
    return float(np.clip(h * factor, SHRINK * h, largest))


def explicit_limit(jacobian):
    """The longest stable explicit (Euler) jump, 2/|λ|max over the eigenvalues λ of A, in
    cycles (∞ without wear). Past it the node-to-node modes grow by |1 + h λ| > 1 per jump.

    >>> explicit_limit(np.diag([-0.5, -4.0]))
    0.5
    """
    eigenvalues = np.linalg.eigvals(np.asarray(jacobian, dtype=float))
    largest = np.max(np.abs(eigenvalues), initial=0.0)
    return np.inf if largest == 0.0 else float(2.0 / largest)


def entry_limit(gap, closing, worn=None):
    """The cycles until the first open node that did not wear (not in ``worn``) is
    predicted to touch the plane, :data:`ENTRY_PAST` past it: its least gap over a cycle
    at y_n over that gap's closing per cycle (∞: no node closes in, or ``closing`` is
    None: not known).

    >>> entry_limit(np.array([0.3, 0.1, -0.01]), np.array([0.01, 0.02, 0.05])) / (1 + ENTRY_PAST)
    5.0
    """
    if gap is None or closing is None:
        return np.inf
    closing_in = (gap > 0.0) & (closing > 0.0)
    if worn is not None:
        closing_in &= ~worn
    if not closing_in.any():
        return np.inf
    return float(np.min(gap[closing_in] / closing[closing_in])) * (1.0 + ENTRY_PAST)
