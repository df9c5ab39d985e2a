"""Node-to-plane contact: nodal displacements → gaps and slips → nodal forces and tangent.

The contact nodes of the block are tested against the rigid plane; lumped nodal areas
turn pressures and tractions into nodal forces:

    f_i = A_i (p_i n − R_Tᵀ T_i),      K_i = −∂f_i/∂u_i   (dim × dim per node),

with R_T the rows (t1[, t2]) of the plane's tangent basis. The gap is
g_i = n·(X_i + u_i − P(t)) + w_i, w_i a gap offset (the wear depth).
"""

from dataclasses import dataclass, replace

import numpy as np

from .complementarity import NodalTractions, linearize
from .counterface import empty_grid
from .return_map import SLIP, contact_response

__all__ = ["ContactState", "NodeToPlane"]


@dataclass(frozen=True)
class ContactState:
    """Committed contact history of the contact nodes (local plane basis)."""

    tangential_position: np.ndarray  # (nc, k) R_T (x − P(t)) at the last converged step
    traction: np.ndarray  # (nc, k) tangential traction T
    slip: np.ndarray  # (nc, k) accumulated irreversible slip
    dissipation: np.ndarray  # (nc,) accumulated dissipated energy per area
    status: np.ndarray  # (nc,) OPEN / STICK / SLIP of the last step
    displacement: np.ndarray  # (nc, dim) displacements at the last converged step
    multiplier: np.ndarray | None = None  # (nc,) augmented-Lagrangian pressures
    gap_offset: np.ndarray | None = None  # (nc,) wear of both bodies entering the gap
    offset_increment: np.ndarray | None = None  # (nc,) the gap offset's last increment
    wear: np.ndarray | None = None  # (nc,) the block's wear depth
    counterface_keys: np.ndarray | None = None  # (m, k) grid points of the plane's wear
    counterface_depth: np.ndarray | None = None  # (m,) the plane's wear depth there
    time: float = 0.0  # time of the last converged step
    angle: float = 0.0  # the counterface's angle about the plane normal at that step

    @classmethod
    def initial(cls, tangential_position, augmented=False, wear=False, counterface=False):
        nc, k = tangential_position.shape
        keys, depth = empty_grid(k) if counterface else (None, None)
        return cls(
            tangential_position=tangential_position.copy(),
            traction=np.zeros((nc, k)),
            slip=np.zeros((nc, k)),
            dissipation=np.zeros(nc),
            status=np.zeros(nc, dtype=int),
            multiplier=np.zeros(nc) if augmented else None,
            gap_offset=np.zeros(nc) if wear else None,
            offset_increment=np.zeros(nc) if wear else None,
            wear=np.zeros(nc) if wear else None,
            counterface_keys=keys,
            counterface_depth=depth,
            displacement=np.zeros((nc, k + 1)),
            time=0.0,
        )


@dataclass(frozen=True)
class NodeToPlane:
    """The contact nodes of a block against a rigid plane."""

    plane: object  # RigidPlane
    coordinates: np.ndarray  # (nc, dim) reference positions
    areas: np.ndarray  # (nc,) lumped areas
    law: object | None  # friction law or None (frictionless)
    penalty_normal: float
    penalty_tangential: float
    # (nc,) ρ_T of the complementarity functions (fefric.contact.complementarity), None: 1;
    # ρ_N, None: the same as ρ_T
    trial_weight: np.ndarray | None = None
    normal_weight: np.ndarray | None = None
    # law None in a frictional scene (a ``friction = false`` segment): the pressed nodes
    # slide freely (fefric.contact.return_map.contact_response's ``free_sliding``)
    free_sliding: bool = False

    @property
    def dim(self):
        return self.coordinates.shape[1]

    def gap(self, displacement, time, state):
        """n·(X − P(0)) + n·u − n·v t + w: the reference part apart, so that a stiff
        penalty does not amplify the rounding of n·(X + u − P(t))."""
        n = self.plane.normal
        reference = (self.coordinates - self.plane.point) @ n
        g = reference + np.asarray(displacement) @ n - time * (self.plane.velocity @ n)
        return g if state.gap_offset is None else g + state.gap_offset

    def slip_increment(self, displacement, time, state, angle=0.0):
        """Tangential displacement relative to the counterface since the last converged
        step, in its axes at ``angle``: R_T(φ) (u − u_n − v (t − t_n)) + (R_T(φ) − R_T(φ_n))
        (x_n − C(t_n)), from differences of small numbers (a stiff tangential penalty would
        amplify the rounding of positions R_T (X + u − P)); the second term is the turn of
        the counterface under the node (a pin-on-disc), zero when it does not turn."""
        rt = self.plane.tangents_at(angle)
        du = np.asarray(displacement) - state.displacement
        slip = du @ rt.T - (time - state.time) * (rt @ self.plane.velocity)
        if angle != state.angle:
            turned = rt - self.plane.tangents_at(state.angle)
            axis = self.plane.axis_point + self.plane.velocity * state.time
            slip = slip + (self.coordinates + state.displacement - axis) @ turned.T
        return slip

    def response(self, displacement, time, state, angle=0.0, tangent=False):
        """Forces (nc, dim) on the block and the contact response (the return map), the
        counterface at ``angle``, with the return map's consistent tangent only if
        ``tangent`` (Newton's residual evaluations need none: it linearizes with
        :meth:`linearize`)."""
        n, rt = self.plane.normal, self.plane.tangents_at(angle)
        gap = self.gap(displacement, time, state)
        slip_increment = self.slip_increment(displacement, time, state, angle)
        resp = contact_response(
            gap,
            slip_increment,
            state.traction,
            self.law,
            self.penalty_normal,
            self.penalty_tangential,
            state.multiplier,
            slipping_before=state.status == SLIP,
            tangent=tangent,
            free_sliding=self.free_sliding,
        )
        forces = self.areas[:, None] * (resp.pressure[:, None] * n - resp.traction @ rt)
        return forces, resp

    def return_map_tangent(self, displacement, time, state, angle=0.0):
        """Forces (nc, dim), the return map's consistent tangent blocks K = −∂f/∂u
        (nc, dim, dim) and the response.

        Newton does not use this tangent (it linearizes the complementarity functions,
        :meth:`linearize`, which gives the same K at ``trial_weight`` 1); it is the
        derivative of the forces the tests check by finite differences."""
        n, rt = self.plane.normal, self.plane.tangents_at(angle)
        forces, resp = self.response(displacement, time, state, angle, tangent=True)
        stiffness = -resp.dp_dgap[:, None, None] * np.outer(n, n)
        if self.law is not None:
            # Rᵀ (dT/dΔs) R + Rᵀ (dT/dg) ⊗ n, by batched matmul (BLAS) rather than a
            # three-operand einsum
            stiffness = stiffness + rt.T @ resp.dT_dslip @ rt
            stiffness = stiffness + (resp.dT_dgap @ rt)[:, :, None] * n
        return forces, self.areas[:, None, None] * stiffness, resp

    def linearize(self, displacement, time, state, iterate, angle=0.0):
        """Predicted forces (nc, dim), tangent blocks K = −∂f/∂u (nc, dim, dim) and the
        :class:`fefric.contact.complementarity.Linearization` of the contact laws at the
        traction iterate ``iterate`` (:class:`NodalTractions`), for a Newton step.

        The forces are f = A (p n − R_Tᵀ T) with the predicted tractions (p̂, T̂); at
        ``trial_weight`` 1 they and K are those of :meth:`return_map_tangent`."""
        n, rt = self.plane.normal, self.plane.tangents_at(angle)
        gap = self.gap(displacement, time, state)
        p_trial = -self.penalty_normal * gap
        if state.multiplier is not None:
            p_trial = p_trial + state.multiplier
        slip = self.slip_increment(displacement, time, state, angle)
        trial = state.traction + self.penalty_tangential * slip
        rho = np.ones(gap.size) if self.trial_weight is None else self.trial_weight
        lin = linearize(
            p_trial,
            trial,
            iterate,
            rho,
            self.law,
            self.penalty_normal,
            self.penalty_tangential,
            n,
            rt,
            rho_normal=self.normal_weight,
        )
        a = self.areas
        forces = a[:, None] * (lin.pressure[:, None] * n - lin.traction @ rt)
        stiffness = -(lin.dpressure_du[:, None, :] * n[None, :, None]) + rt.T @ lin.dtraction_du
        return forces, a[:, None, None] * stiffness, lin

    @staticmethod
    def tractions(resp):
        """The traction iterate of a response (the start of a Newton solve)."""
        return NodalTractions(resp.pressure, resp.traction)

    def commit(self, displacement, time, state, resp, angle=0.0):
        """The state after a converged step (trial → committed)."""
        x = self.coordinates + displacement
        closed = resp.pressure > 0.0
        dissipation = np.sum(resp.traction * resp.slip_increment, axis=1)
        return replace(
            state,
            tangential_position=self.plane.tangential_position(x, time, angle),
            traction=np.where(closed[:, None], resp.traction, 0.0),
            slip=state.slip + resp.slip_increment,
            dissipation=state.dissipation + np.where(resp.status == SLIP, dissipation, 0.0),
            status=resp.status,
            displacement=np.array(displacement),
            time=time,
            angle=angle,
        )

    def global_vectors(self, local, angle=0.0):
        """Local tangential vectors (nc, k), in the counterface's axes at ``angle`` → global
        (nc, dim)."""
        return local @ self.plane.tangents_at(angle)
