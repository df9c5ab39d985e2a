"""Output fields and resultant forces of a converged step."""

import numpy as np

from ..contact.return_map import SLIP
from ..fem import von_mises

__all__ = [
    "point_fields",
    "resultants",
    "contact_measures",
    "dissipated_energy",
    "counterface_mesh",
    "STRESS_COMPONENTS",
    "symmetric_components",
]

#: the order of the six components of a symmetric tensor in the VTU files: VTK's, so that
#: ParaView names them (XX, YY, ZZ, XY, YZ, XZ) instead of numbering nine
STRESS_COMPONENTS = ("xx", "yy", "zz", "xy", "yz", "xz")
_INDEX = {"x": 0, "y": 1, "z": 2}


def _on_contact(model, values, width=None):
    n = model.block.nnodes
    shape = (n,) if width is None else (n, width)
    out = np.zeros(shape, dtype=np.asarray(values).dtype)
    out[model.block.contact_nodes] = values
    return out


def symmetric_components(tensor):
    """The six components of symmetric (..., 3, 3) tensors, in :data:`STRESS_COMPONENTS`
    order (shape (..., 6)).

    >>> symmetric_components(np.arange(9.0).reshape(3, 3) + np.arange(9.0).reshape(3, 3).T)
    array([ 0.,  8., 16.,  4., 12.,  8.])
    """
    tensor = np.asarray(tensor)
    rows = [_INDEX[c[0]] for c in STRESS_COMPONENTS]
    columns = [_INDEX[c[1]] for c in STRESS_COMPONENTS]
    return tensor[..., rows, columns]


def point_fields(model, step_result, contact=None, stress=True):
    """Point data of a step (arrays over all nodes); only what the scene has.

    A frictionless scene has no slip, dissipation or stick/slip state; wear fields
    appear only with wear. The Cauchy stress is symmetric: its six components, in the
    order of :data:`STRESS_COMPONENTS` (plane strain has σzz = ν(σxx + σyy)).
    ``contact``: the contact state whose slip, dissipation and wear are shown (default
    the step's; a cycle jump after the step changes them). ``stress=False``: without
    the stress and the von Mises stress, for the contact face of a step solved on the
    contact DOFs only (the displacement is then right at the contact nodes alone).
    """
    dim = model.dim
    u = step_result.displacement.reshape(-1, dim)
    resp = step_result.response
    state = step_result.state if contact is None else contact
    node_to_plane = model.node_to_plane
    pressure = resp.pressure
    traction = pressure[:, None] * node_to_plane.plane.normal - node_to_plane.global_vectors(
        resp.traction, state.angle
    )
    fields = {"displacement": u}
    if stress:
        sigma = model.stress_recovery(step_result.displacement)
        fields["stress"] = symmetric_components(sigma)
        fields["von_mises"] = von_mises(sigma)
    fields |= {
        "contact_pressure": _on_contact(model, pressure),
        "contact_traction": _on_contact(model, traction, dim),
        "contact_status": _on_contact(model, resp.status.astype(np.int32)),
    }
    if not model.frictionless:
        slip = node_to_plane.global_vectors(state.slip, state.angle)
        fields["slip"] = _on_contact(model, slip, dim)
        fields["dissipation"] = _on_contact(model, state.dissipation)
    if state.wear is not None:
        fields["wear_depth"] = _on_contact(model, state.wear)
    return fields


def counterface_mesh(model, state, time, spacing):
    """The counterface's wear field as a mesh: (points (m, 3), cells, type, depth).

    Grid points in global coordinates at ``time`` and the state's angle (the plane carries
    its track, and turns it); quads (3D) or lines (2D) between neighbouring grid points
    that all exist.
    """
    keys, depth = state.counterface_keys, state.counterface_depth
    plane = model.node_to_plane.plane
    points = plane.global_position(keys * spacing, time, state.angle)
    index = {tuple(k): i for i, k in enumerate(keys.tolist())}
    if keys.shape[1] == 1:
        steps = [(0,), (1,)]
        kind = "line"
    else:
        steps = [(0, 0), (1, 0), (1, 1), (0, 1)]
        kind = "quad"
    cells = []
    for key in keys.tolist():
        corner = [index.get(tuple(a + b for a, b in zip(key, s, strict=True))) for s in steps]
        if all(c is not None for c in corner):
            cells.append(corner)
    return points, np.array(cells, dtype=np.int64).reshape(-1, len(steps)), kind, depth


def _carrying(model, pressure):
    """The contact nodes whose pressure is above rounding: the rounding of the gap,
    amplified by the penalty, and 1e-10 of the largest pressure."""
    size = np.max(np.abs(model.node_to_plane.coordinates)) + model.block.h_contact
    noise = 10.0 * np.finfo(float).eps * model.node_to_plane.penalty_normal * size
    return pressure > max(noise, 1e-10 * np.max(pressure, initial=0.0))


def contact_measures(model, step_result):
    r"""History columns of a step for curved bodies and fretting loops.

    ``contact_area``: :math:`\sum A_i` over the contact nodes that carry pressure (the
    nodes ``n_contact`` counts; :math:`A_i` their lumped areas). ``approach``,
    ``delta1``, ``delta2``: the mean displacement of the loaded face
    :math:`\bar u = \sum_j A_j u_j / \sum_j A_j` (lumped areas of that face) along
    −n (towards the plane, positive when pressing) and along t1, t2 (the tangential
    displacement δ of a fretting loop; ``delta2`` is 0 in 2D). The step's displacement
    must be whole at the loaded face (the run solves the interior whenever a component
    there is a force or free).
    """
    resp = step_result.response
    carrying = _carrying(model, resp.pressure)
    areas = model.loaded_areas
    u = step_result.displacement.reshape(-1, model.dim)[model.block.loaded_nodes]
    mean = areas @ u / areas.sum()
    plane = model.node_to_plane.plane
    tangential = plane.tangents @ mean
    return {
        "contact_area": float(model.node_to_plane.areas[carrying].sum()),
        "approach": float(-mean @ plane.normal),
        "delta1": float(tangential[0]),
        "delta2": float(tangential[1]) if model.dim == 3 else 0.0,
    }


def dissipated_energy(model, state):
    r"""The frictional work dissipated since the start, :math:`\sum_i A_i D_i` with
    :math:`D_i` the dissipation per area accumulated at contact node i (with or without
    wear; a frictionless scene dissipates nothing)."""
    return float(state.dissipation @ model.node_to_plane.areas)


def resultants(model, step_result):
    """History columns of a step: the plane's resultant force on the block and counts."""
    plane = model.node_to_plane.plane
    total = step_result.forces.sum(axis=0)
    tangential = plane.tangents @ total
    force = np.zeros(3)
    force[: model.dim] = total
    resp = step_result.response
    carrying = _carrying(model, resp.pressure)
    return {
        "Fx": force[0],
        "Fy": force[1],
        "Fz": force[2],
        "Fn": float(total @ plane.normal),
        "Ft1": float(tangential[0]),
        "Ft2": float(tangential[1]) if model.dim == 3 else 0.0,
        # counted where the pressure is above rounding (_carrying): a node at the edge of
        # the contact zone (or a lifted block) otherwise counts or not by the last digit
        "n_contact": int(np.count_nonzero(carrying)),
        "n_slip": int(np.count_nonzero(carrying & (resp.status == SLIP))),
    }
