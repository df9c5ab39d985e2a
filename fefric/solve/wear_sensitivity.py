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
"""

import numpy as np

from .equilibrium import ContactAtStep

__all__ = ["pressure_sensitivity"]


def pressure_sensitivity(model, stepper, step, start, result):
    """S = ∂p/∂o (nc, nc) at the converged ``result`` of ``step`` (a
    :class:`~fefric.solve.stepping.StepResult`), whose last (sub-)step started from the
    committed contact state ``start``."""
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
    loaded = np.flatnonzero(dp_dgap)
    forces = np.zeros((nc, dim, len(loaded)))
    forces[loaded, :, np.arange(len(loaded))] = blocks[loaded] @ normal  # K_j n at node j
    sensitivity = np.zeros((nc, nc))
    if len(loaded):
        answer = path.contact_compliance(blocks, forces)  # J⁻¹ P K N for the loaded j
        moved = -np.einsum("idk,d->ik", answer, normal)  # −n·δu_i per unit offset at j
        moved[loaded, np.arange(len(loaded))] += 1.0
        sensitivity[:, loaded] = dp_dgap[:, None] * moved
    return sensitivity
