"""Cycle jumping with an error estimate: the wear over many cycles as an ODE in the cycle
count, each jump integrating the wear per cycle of a computed cycle linearized with its
contact's complementarity, corrected by the next computed cycle.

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

Where the contact spreads (a worn cylinder flattening), nodes enter it one ring at a
time and the wear rate has a kink at each entry, which no Jacobian of a cycle sees: a
node that did not wear has no row. So a jump of h cycles from y_n integrates instead
F̃, the cycle computed at y₀ (y_n, or the last jump's end) with each step linearized at
its converged state and its contact's complementarity kept, open nodes that close
taking pressure (:mod:`fefric.solve.wear_surrogate`; F̃ = F and ∂F̃/∂y = A at y₀):

    ỹ(h) = y_n + ∫₀ʰ F̃(y) dn      (ROS2 steps with the exact Jacobian of F̃),

within a share of the tolerance. A cycle computed from ỹ(h) gives the defect of F̃
there, d = F(ỹ(h)) − F̃(ỹ(h)). F̃ is F to first order at y₀, so d grows as n² along the
jump and its integral is (h/3) d, which corrects the jump,

    y_{n+1} = ỹ(h) + (I − γ h A₂)⁻¹ (h/3) d     (:func:`corrected_jump`),

the defect's stiff components relaxed (A₂ the Jacobian of that cycle, γ ROS2's: a
node-to-node error is worn away within a cycle and is not added as if it lasted). The
error estimate is the correction itself before that relaxation, (h/3) d: the error of
ỹ(h), which grows as h³ (y_{n+1}'s, one order more). A jump is accepted when
‖(h/3) d‖∞ ≤ tol · max|y_{n+1}|, the next h
follows from the estimate's order (:func:`next_jump`), and the cycle computed from ỹ(h)
is the next jump's F̃: a jump costs one computed cycle. A jump shorter than
:data:`SHORTEST_JUMP` cycles is not worth it: the cycle from y_n is then kept as a
computed cycle, and jumping is tried again after 1, 2, 4, ... computed cycles. Jumps are
whole cycles. The counterface's wear and the dissipation, whose pressure feedback is
spread over the track, follow Heun's rule from the two cycles' rates.

ROS2 (Verwer, Spee, Blom & Hundsdorfer, SIAM J. Sci. Comput. 20 (1999)), γ = 1 + 1/√2,
is L-stable and of second order for any A (a W-method); a step of dt from z:

    (I − γ dt A) k1 = f(z),
    (I − γ dt A) k2 = f(z + dt k1) − 2 k1,
    z + (3/2) dt k1 + (1/2) dt k2,

with the embedded first-order solution z + dt k1 and its error (dt/2)(k1 + k2), filtered
through (I − γ dt A)⁻¹ (Hairer & Wanner, Solving ODEs II, IV.8).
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
    "corrected_jump",
]

#: ROS2's γ: L-stable
GAMMA = 1.0 + 1.0 / np.sqrt(2.0)
#: the shortest jump, in cycles
SHORTEST_JUMP = 2.0
#: the safety factor of the jump's size and the bounds of its change from jump to jump
SAFETY, SHRINK, GROW = 0.8, 0.2, 2.0


def _solve(jacobian, h, rhs):
    """(I − γ h A)⁻¹ rhs; A = None: the identity (an explicit component)."""
    if jacobian is None:
        return np.array(rhs, dtype=float)
    matrix = np.eye(len(rhs)) - GAMMA * h * jacobian
    return np.linalg.solve(matrix, rhs)


def stage_one(rate, jacobian, h):
    """k1 = (I − γ h A)⁻¹ f(z): the second stage is evaluated at z + h k1.

    >>> k1 = stage_one(np.array([1.0]), np.array([[-1.0]]), 2.0)
    >>> bool(np.isclose(k1[0], 1.0 / (1.0 + 2.0 * GAMMA)))
    True
    """
    return _solve(jacobian, h, rate)


def stage_two(start, rate_one, rate_two, jacobian, h):
    """(z_{n+1}, the raw error estimate (h/2)(k1 + k2)) from z, f(z), f(z + h k1).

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


def next_jump(h, error, tolerance, order=3):
    """The jump after one of ``h`` cycles whose error (relative) was ``error``: h times
    SAFETY (tol / error)^(1/order), within SHRINK h and GROW h. The estimate is the error
    of ỹ(h), which grows as h³ (:func:`corrected_jump`): ``order`` 3.

    >>> next_jump(10.0, 0.08, 0.01)  # eight times too large an error: half the jump, less
    4.0
    """
    if error <= 0.0:
        return GROW * h
    factor = SAFETY * (tolerance / error) ** (1.0 / order)
    return float(np.clip(h * factor, SHRINK * h, GROW * h))


def explicit_limit(jacobian):
    """The longest stable explicit (Euler) jump, 2/|λ|max over the eigenvalues λ of A, in
    cycles (∞ without wear). Past it the node-to-node modes grow by |1 + h λ| > 1 per jump.

    >>> explicit_limit(np.diag([-0.5, -4.0]))
    0.5
    """
    eigenvalues = np.linalg.eigvals(np.asarray(jacobian, dtype=float))
    largest = np.max(np.abs(eigenvalues), initial=0.0)
    return np.inf if largest == 0.0 else float(2.0 / largest)


def corrected_jump(end, rate_end, predicted_end, jacobian_end, h):
    """(y_{n+1}, the error estimate (h/3) d) of a jump of ``h`` cycles that integrated F̃
    to ``end`` ỹ(h), where a computed cycle wore ``rate_end`` F(ỹ(h)) with the Jacobian
    ``jacobian_end`` A₂ and F̃ predicted ``predicted_end``: ỹ(h) + (I − γ h A₂)⁻¹ (h/3) d,
    d = F(ỹ(h)) − F̃(ỹ(h)). F̃ is F to first order at the jump's start, so the defect
    grows as n² along the jump and ∫₀ʰ d dn = (h/3) d(h) + O(h⁴).

    On y' = −y² from y₀ = 1, F̃ its linearization there (ỹ(h) in closed form), the
    estimate is the error of ỹ(h), and the corrected jump's error falls faster than h³:

    >>> def jump(h):
    ...     end = 1.0 + (np.exp(-2.0 * h) - 1.0) / 2.0  # y' = −1 − 2 (y − 1) integrated
    ...     new, estimate = corrected_jump(
    ...         np.array([end]), np.array([-end**2]), np.array([-1.0 - 2.0 * (end - 1.0)]),
    ...         np.array([[-2.0 * end]]), h)
    ...     exact = 1.0 / (1.0 + h)
    ...     return abs(new[0] - exact), abs(estimate[0]) / abs(end - exact)
    >>> bool(jump(0.1)[0] / jump(0.05)[0] > 8.0), bool(abs(jump(0.05)[1] - 1.0) < 0.01)
    (True, True)
    """
    raw = h / 3.0 * (np.asarray(rate_end) - np.asarray(predicted_end))
    return np.asarray(end) + filtered_error(raw, jacobian_end, h), raw
