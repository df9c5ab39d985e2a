"""The discrete model of a scene: block mesh, stiffness, constraints, contact nodes."""

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..contact.nodes import NodeToPlane
from ..contact.plane import RigidPlane
from ..errors import InputError
from ..fem import ConstrainedSystem, box_mesh, file_mesh, lumped_nodal_areas, stiffness_matrix

__all__ = ["Model", "build_model"]


@dataclass
class Model:
    """Everything of a scene that stays fixed during the run."""

    block: object  # BlockMesh
    E: float
    nu: float
    system: ConstrainedSystem
    contact: NodeToPlane
    contact_index: np.ndarray  # (nc, dim) reduced indices of the contact-node DOFs
    modes: tuple

    @property
    def dim(self):
        return self.block.dim

    @property
    def frictionless(self):
        return self.contact.law is None


def _mesh(scene):
    spec = scene.mesh
    if spec.file is not None:
        base = Path(scene.file).parent if scene.file else Path(".")
        path = Path(spec.file) if Path(spec.file).is_absolute() else base / spec.file
        return file_mesh(path, spec.contact, spec.loaded)
    return box_mesh(spec.box, spec.cells, spec.element, scene.plane.normal)


def build_model(scene):
    """Mesh, assemble and constrain the scene (no load applied yet)."""
    block = _mesh(scene)
    dim = block.dim
    E, nu = scene.material.E, scene.material.nu
    K = stiffness_matrix(block, E, nu)
    modes = tuple(scene.loads[0].modes)
    nodes = block.contact_nodes
    if np.intersect1d(nodes, block.loaded_nodes).size:
        raise InputError("mesh", "contact/loaded", "the contact and loaded boundaries share nodes")
    system = ConstrainedSystem(K, dim, block.loaded_nodes, modes)
    dofs = dim * nodes[:, None] + np.arange(dim)
    contact_index = system.reduced_index(dofs.ravel()).reshape(dofs.shape)
    plane = RigidPlane.from_arrays(scene.plane.point, scene.plane.normal, scene.plane.velocity)
    _check_facing(block, plane)
    areas = lumped_nodal_areas(block, block.contact_facets, nodes)
    scale = E / block.h_contact
    contact = NodeToPlane(
        plane=plane,
        coordinates=block.points[nodes],
        areas=areas,
        law=scene.law,
        penalty_normal=scene.contact.penalty_normal * scale,
        penalty_tangential=scene.contact.penalty_tangential * scale,
    )
    return Model(block, E, nu, system, contact, contact_index, modes)


def _check_facing(block, plane):
    """The contact boundary must face the plane: its outward normal against n."""
    centre = block.points.mean(axis=0)
    contact_centre = block.points[block.contact_nodes].mean(axis=0)
    if (contact_centre - centre) @ plane.normal >= 0.0:
        raise InputError(
            "plane.normal",
            plane.normal.tolist(),
            "the contact boundary faces away from the plane (the normal must point into the "
            "block, from the contact boundary towards the block's interior)",
        )
