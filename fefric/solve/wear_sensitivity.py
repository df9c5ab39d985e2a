"""How the contact pressures of a converged step answer a change of the wear depths: the
sensitivity S = ∂p/∂o of the pressures p to the gap offsets o (the wear of both bodies,
``ContactState.gap_offset``), which makes the Jacobian of the wear per cycle
(:mod:`fefric.solve.cycle_jumps`).

An offset enters the gap as a normal displacement of the node would, g = n·(X + u − P) + o,
so at fixed u it changes the contact forces by ∂f/∂o = −K n (K = −∂f/∂u, the node's
tangent block). The block answers with J δz = P K N δo (J the Newton Jacobian
K̄ + P K_c Pᵀ of the converged step, N = blockdiag(n)), and the pressures change by
δp = G (δo − Nᵀ Pᵀ δz) with G = diag(∂p/∂g):

    S = G (I − Nᵀ Pᵀ J⁻¹ P K N).

Nodes out of contact have G = 0 and K = 0: their rows and columns are zero. Under a dead
load a uniform offset only moves the block (S 1 = 0); under a held one it unloads it.
:func:`step_response` gives G and M = I − Nᵀ Pᵀ J⁻¹ P K N of a step (S = G M), with the
open nodes' answer to a pressure, the piecewise-linear wear of
:mod:`fefric.solve.wear_surrogate`.
"""

import numpy as np

from .equilibrium import ContactAtStep
from .wear_surrogate import StepResponse

__all__ = ["step_response"]


def step_response(model, stepper, step, start, result, worn):
    """The :class:`~fefric.solve.wear_surrogate.StepResponse` of the converged ``result``
    that wore ``worn`` (nc,): its pressures and gaps, G, the gaps' answer M to the offsets
    (S = G M) and Φ to a pressure at each open node, at the tangent of the step, and
    c = Δw/p. An open node that touches slides as the nearest loaded node does: its wear
    per pressure is that node's, and its force per pressure A_j (n − R_Tᵀ T/p) has that
    node's friction, T/p."""
    mode_system = model.system_for(step.modes)
    system, path = mode_system.system, mode_system.path
    displacement, _ = stepper.split(step.modes, step.values)
    prescribed = system.prescribed_displacement(displacement)[model.contact_dofs]
    node_to_plane = model.node_to_plane
    contact = ContactAtStep(node_to_plane, prescribed, step.time, start, step.angle)
    uc = result.displacement[model.contact_dofs] - prescribed
    _, blocks, linearization = contact.linearize(uc, contact.tractions(result.response))
    normal = node_to_plane.plane.normal
    dp_dgap = linearization.dpressure_du @ normal  # G
    nc, dim = uc.shape
    loaded = dp_dgap != 0.0
    held, opened = np.flatnonzero(loaded), np.flatnonzero(~loaded)
    pressure = result.response.pressure
    near = _nearest_pressed(node_to_plane.coordinates, pressure)
    scale, has = np.zeros(nc), near >= 0
    scale[has] = worn[near[has]] / pressure[near[has]]
    friction = np.zeros((nc, dim))  # R_Tᵀ T/p of the nearest pressed node
    pressed = near[opened] >= 0
    source = near[opened][pressed]
    tangents = node_to_plane.plane.tangents_at(step.angle)
    friction[opened[pressed]] = (
        result.response.traction[source] / pressure[source, None]
    ) @ tangents
    forces = np.zeros((nc, dim, nc))
    forces[held, :, np.arange(len(held))] = blocks[held] @ normal  # K_j n: an offset
    columns = len(held) + np.arange(len(opened))
    areas = node_to_plane.areas[opened, None]
    forces[opened, :, columns] = areas * (normal - friction[opened])  # A_j (n − R_Tᵀ T/p)
    answer = np.einsum("idk,d->ik", path.contact_compliance(blocks, forces), normal)
    moved = np.eye(nc)
    moved[:, held] -= answer[:, : len(held)]  # −n·δu_i per unit offset at a loaded j
    gap = node_to_plane.gap(result.displacement[model.contact_dofs], step.time, start)
    return StepResponse(
        pressure=pressure.copy(),
        gap=gap,
        dp_dgap=dp_dgap,
        moved=moved,
        entering=opened,
        push=answer[:, len(held) :],  # n·δu_i per unit pressure at an open j
        scale=scale,
        penalty=float(node_to_plane.penalty_normal),
    )


def _nearest_pressed(coordinates, pressure):
    """For each node, itself if it carries pressure, else the nearest node that does
    (−1 where none does)."""
    pressed = np.flatnonzero(pressure > 0.0)
    near = np.arange(len(pressure))
    if not len(pressed):
        return np.full(len(pressure), -1)
    free = np.flatnonzero(pressure <= 0.0)
    distance = np.linalg.norm(coordinates[free, None, :] - coordinates[pressed][None], axis=-1)
    near[free] = pressed[np.argmin(distance, axis=1)]
    return near
