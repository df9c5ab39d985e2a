r"""The nodal contact laws as complementarity functions: a primal–dual active set.

Newton's method on the displacements alone (the return map eliminated, T = Π(T_trial(u)))
has a derivative that jumps where a node changes between open, stick and slip. With a
stiff elastic-slip penalty ε_T a node slipping forward is a small displacement away from
slipping backward, so a full Newton step can send it over to the other branch and the
next step back again (a cycle), and a line search on the residual cuts the step of the
whole mesh for one such node. Here the nodal pressures and tractions (p, T) are unknowns
of their own (Alart & Curnier 1991; Hüeber, Stadler & Wohlmuth 2008, for exact
constraints), with the complementarity functions

.. math::
    C_n = p - \langle B_n \rangle, \qquad B_n = (1 - \rho_N)\, p + \rho_N\, p_{trial}(u),

    C_T = T - \Pi(B_T;\, \langle B_n \rangle), \qquad
    B_T = (1 - \rho_T)\, T + \rho_T\, T_{trial}(u),

:math:`p_{trial} = \lambda - \varepsilon_N g(u)` (λ the augmented-Lagrangian multiplier,
0 for the penalty), :math:`T_{trial} = T_n + \varepsilon_T \Delta s(u)`, and Π the return map
at the pressure given after ``;`` (:func:`fefric.contact.return_map.friction_response`:
the limit surface scales with it). For any ρ ∈ (0, 1] the solutions are those of the
penalty laws, p = ⟨p_trial⟩ and T = Π(T_trial; p): inside the limit B_T = T gives
T = T_trial; on it, B_T − T = ρ (T_trial − T) is along the same flow direction.

ρ only decides the iterates. At ρ = 1 this is Newton on the eliminated equations. A small
ρ decides a node's branch from its traction iterate: a stick node's iterate is its trial
(the stick branch is linear), so it slips as soon as its trial leaves the limit surface,
as with ρ = 1; a slipping node's iterate is on the limit surface, so it sticks when its
trial comes back inside, but it cannot jump to the opposite slip direction in one step
(B_T moves by ρ times the trial's jump). Each blend has its own weight,
ρ_i = c k_i / (ε A_i), with k_i the elastic block's stiffness at node i (normal for ρ_N
with ε = ε_N, tangential for ρ_T with ε = ε_T) and c = :data:`COMPLEMENTARITY_FRACTION`:
the damping is relative to how far the block can move a node, so the iteration counts
do not depend on the penalties. (With one ρ for both, a stiff ε_N and a soft ε_T made
q = ⟨B_n⟩, the pressure the limit surface scales with, swing between iterates, and a
node at the edge of the contact zone cycled between open and closed.) A node that was
open (p = T = 0) compares ρ_T T_trial with the limit at ρ_N p_trial: at ρ_N = ρ_T that
is the decision of ρ = 1 (TRIED.md, the contact Newton's formulations).

Linearized at the iterate (p_k, T_k) and solved for (Δp, ΔT) node by node, the equations
give the predicted tractions at the current displacement and their derivatives in u::

    p = p̂ + (∂p/∂u) Δu,   T = T̂ + (∂T/∂u) Δu,

with, at an active node (B_n ≥ 0), p̂ = p_trial, ∂p/∂u = −ε_N nᵀ and, with
J = ∂Π/∂B_T, J_q = ∂Π/∂q, M = I − (1 − ρ) J,

    T̂ = T_k + M⁻¹ [Π − T_k + J_q (p_trial − q)],   q = ⟨B_n⟩,
    ∂T/∂u = M⁻¹ [ρ ε_T J R_T − ε_N J_q nᵀ];

at an open one p = T = 0. At ρ = 1 they are the return map and its consistent tangent.
"""

from dataclasses import dataclass

import numpy as np

from .return_map import friction_response

__all__ = ["COMPLEMENTARITY_FRACTION", "NodalTractions", "Linearization", "linearize"]

#: c in ρ_i = c k_i / (ε A_i) (ρ_N, ρ_T): chosen by measurement (BENCHMARKS.md)
COMPLEMENTARITY_FRACTION = 0.1
_TIE = 1.0 + 1e-12


@dataclass(frozen=True)
class NodalTractions:
    """The traction unknowns of the iteration (local plane basis): the dual iterate."""

    pressure: np.ndarray  # (nc,)
    traction: np.ndarray  # (nc, k)

    def toward(self, target, length):
        """The iterate moved by ``length`` (in [0, 1]) of the way to ``target``."""
        if length == 1.0:
            return target
        return NodalTractions(
            self.pressure + length * (target.pressure - self.pressure),
            self.traction + length * (target.traction - self.traction),
        )


@dataclass(frozen=True)
class Linearization:
    """The nodal tractions as affine functions of the displacement increment Δu."""

    pressure: np.ndarray  # (nc,) p̂
    traction: np.ndarray  # (nc, k) T̂
    dpressure_du: np.ndarray  # (nc, dim)
    dtraction_du: np.ndarray  # (nc, k, dim)
    active: np.ndarray  # (nc,) bool, B_n ≥ 0

    def after(self, du):
        """The nodal tractions after the displacement increment ``du`` (nc, dim)."""
        pressure = self.pressure + np.einsum("nj,nj->n", self.dpressure_du, du)
        traction = self.traction + np.einsum("nij,nj->ni", self.dtraction_du, du)
        return NodalTractions(np.where(self.active, pressure, 0.0), traction)


def linearize(
    p_trial,
    traction_trial,
    iterate,
    rho,
    law,
    penalty_normal,
    penalty_tangential,
    normal,
    tangents,
    rho_normal=None,
):
    """The linearized complementarity functions at ``iterate`` (see the module docstring).

    Parameters
    ----------
    p_trial : (nc,) λ − ε_N g at the current displacement
    traction_trial : (nc, k) T_n + ε_T Δs at the current displacement
    iterate : NodalTractions (p_k, T_k)
    rho : (nc,) weights ρ_T in (0, 1] of the tangential blend B_T
    law : friction law or None (frictionless)
    penalty_normal, penalty_tangential : ε_N, ε_T
    normal : (dim,) the plane's unit normal n
    tangents : (k, dim) its tangent basis R_T
    rho_normal : (nc,) weights ρ_N in (0, 1] of the normal blend B_n; None: ``rho``

    Returns
    -------
    Linearization
    """
    nc = p_trial.size
    k, dim = tangents.shape
    rho_n = rho if rho_normal is None else rho_normal
    blend = (1.0 - rho_n) * iterate.pressure + rho_n * p_trial
    active = blend >= 0.0  # as the penalty law: a node just touching (p = 0) is active
    pressure = np.where(active, p_trial, 0.0)
    dpressure_du = np.where(active[:, None], -penalty_normal * normal, 0.0)
    traction = np.zeros((nc, k))
    dtraction_du = np.zeros((nc, k, dim))
    if law is not None:
        q = np.where(active, blend, 0.0)
        trial = (1.0 - rho)[:, None] * iterate.traction + rho[:, None] * traction_trial
        # a trial on the limit surface (a node that slipped, at a zero increment) sticks,
        # whatever its rounding: the paths' iterates differ by rounding only
        projected, d_trial, d_q, _ = friction_response(trial, q, active, law, above=_TIE)
        closed = active & (q > 0.0)
        m = np.eye(k) - (1.0 - rho)[:, None, None] * d_trial
        m_inv = np.linalg.inv(np.where(closed[:, None, None], m, np.eye(k)))
        # q moves to (1 − ρ) p̂ + ρ p_trial = p_trial: by p_trial − q before Δu acts
        shift = projected - iterate.traction + d_q * (p_trial - q)[:, None]
        predicted = iterate.traction + np.einsum("nij,nj->ni", m_inv, shift)
        slope = rho[:, None, None] * penalty_tangential * d_trial @ tangents
        slope = m_inv @ (slope - penalty_normal * d_q[:, :, None] * normal)
        traction = np.where(closed[:, None], predicted, 0.0)
        # a node just touching takes the stick tangent (as the penalty law's)
        stick = penalty_tangential * np.broadcast_to(tangents, (nc, k, dim))
        dtraction_du = np.where(
            closed[:, None, None], slope, np.where(active[:, None, None], stick, 0.0)
        )
    return Linearization(pressure, traction, dpressure_du, dtraction_du, active)
