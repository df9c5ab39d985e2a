"""The discrete model of a scene: block mesh, stiffness, contact nodes, constraints.

The load modes of the loaded boundary (displacement / force / free per component) may
change from one load segment to the next (a displacement released to "free"); each
distinct set of modes has its own constrained system and Newton path, built on first
use and kept.
"""

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from ..contact.complementarity import COMPLEMENTARITY_FRACTION
from ..contact.nodes import NodeToPlane
from ..contact.plane import RigidPlane
from ..fem import (
    ConstrainedSystem,
    LoadMode,
    StressRecovery,
    check_facing,
    lumped_nodal_areas,
    stiffness_matrix,
)
from .paths import make_path

__all__ = ["Model", "ModeSystem", "build_model"]


@dataclass
class ModeSystem:
    """The constrained system and Newton path of one set of load modes."""

    modes: tuple
    system: ConstrainedSystem
    contact_index: np.ndarray  # (nc, dim) reduced indices of the contact-node DOFs
    path: object  # a fefric.solve.paths.CorrectionPath


@dataclass
class Model:
    """Everything of a scene that stays fixed during the run."""

    block: object  # BlockMesh
    E: float
    nu: float
    stiffness: object  # full K (sparse)
    node_to_plane: NodeToPlane
    solver_kind: str  # the Newton path (fefric.solve.paths.PATHS)
    backend: str = "auto"  # the sparse direct solver: "auto", "pardiso" or "superlu"
    _systems: dict = field(default_factory=dict)

    @property
    def dim(self):
        return self.block.dim

    @property
    def frictionless(self):
        return self.node_to_plane.law is None

    @cached_property
    def stress_recovery(self):
        """The nodal stress of a displacement (:class:`~fefric.fem.StressRecovery`),
        built at the first written step."""
        return StressRecovery(self.block, self.E, self.nu)

    @cached_property
    def loaded_areas(self):
        """Lumped nodal areas of the loaded face (the weights of its mean displacement)."""
        block = self.block
        return lumped_nodal_areas(block, block.loaded_facets, block.loaded_nodes)

    @property
    def contact_dofs(self):
        """(nc, dim) full DOFs of the contact nodes."""
        return self.dim * self.block.contact_nodes[:, None] + np.arange(self.dim)

    @property
    def paths(self):
        """The Newton paths built so far, by load modes."""
        return {modes: mode_system.path for modes, mode_system in self._systems.items()}

    def path_statistics(self):
        """The :class:`~fefric.solve.statistics.PathStatistics` of each path, by load
        modes."""
        return {modes: path.statistics() for modes, path in self.paths.items()}

    def system_for(self, modes):
        """The :class:`ModeSystem` of a set of load modes (built on first use)."""
        modes = tuple(LoadMode(m) for m in modes)
        if modes not in self._systems:
            system = ConstrainedSystem(self.stiffness, self.dim, self.block.loaded_nodes, modes)
            dofs = self.contact_dofs
            index = system.reduced_index(dofs.ravel()).reshape(dofs.shape)
            near_null = self._near_null(system) if self.solver_kind == "iterative" else None
            path = make_path(
                self.solver_kind,
                system.reduced_stiffness,
                index,
                symmetric=self.frictionless,
                backend=self.backend,
                near_null=near_null,
            )
            self._systems[modes] = ModeSystem(modes, system, index, path)
        return self._systems[modes]

    def solver_arrays(self):
        """The Newton paths' warm state (see ``warm_state``), for a checkpoint: keys
        ``solver__<modes joined by ->__<name>``."""
        arrays = {}
        for modes, mode_system in self._systems.items():
            for name, value in mode_system.path.warm_state().items():
                arrays[f"solver__{'-'.join(modes)}__{name}"] = value
        return arrays

    def restore_solvers(self, arrays):
        """Give each path the warm state of :meth:`solver_arrays` (building its system)."""
        states = {}
        for key, value in arrays.items():
            if key.startswith("solver__"):
                _, modes, name = key.split("__")
                modes = tuple(LoadMode(m) for m in modes.split("-"))
                states.setdefault(modes, {})[name] = value
        for modes, state in states.items():
            self.system_for(modes).path.restore(state)

    def _near_null(self, system):
        """Rigid-body modes in reduced coordinates (AMG coarse spaces): Tᵀ r over Tᵀ 1."""
        x = self.block.points - self.block.points.mean(axis=0)
        n, dim = x.shape
        modes = [np.zeros((n, dim)) for _ in range(dim)]
        for c in range(dim):
            modes[c][:, c] = 1.0
        rotations = [(0, 1)] if dim == 2 else [(0, 1), (1, 2), (2, 0)]
        for a, b in rotations:
            r = np.zeros((n, dim))
            r[:, a], r[:, b] = -x[:, b], x[:, a]
            modes.append(r)
        full = np.column_stack([m.ravel() for m in modes])
        T = system.T
        counts = np.asarray(T.T @ np.ones(T.shape[0])).ravel()
        return (T.T @ full) / np.maximum(counts, 1.0)[:, None]


def build_model(scene, solver_kind=None, backend=None):
    """Mesh (a mesh file was read by the scene check) and assemble the scene; the
    constrained systems follow on first use. ``solver_kind`` and ``backend`` override the
    scene's ``solver.linear`` and ``solver.backend``."""
    block = scene.mesh.block_mesh(scene.plane.normal)
    if scene.mesh.shape is not None:
        check_facing(block, scene.plane.normal)
    nodes = block.contact_nodes
    E, nu = scene.material.E, scene.material.nu
    turning = [s.counterface[0] for s in scene.loads if s.counterface is not None]
    plane = RigidPlane(
        np.array(scene.plane.point),
        np.array(scene.plane.normal),
        np.array(scene.plane.velocity),
        np.array(turning[0], dtype=float) if turning else None,
    )
    scale = E / block.h_contact
    K = stiffness_matrix(block, E, nu)
    areas = lumped_nodal_areas(block, block.contact_facets, nodes)
    penalty_normal = scene.contact.penalty_normal * scale
    penalty_tangential = scene.contact.penalty_tangential * scale
    weight_normal, weight_tangential = _trial_weights(
        K, block, plane, areas, penalty_normal, penalty_tangential
    )
    node_to_plane = NodeToPlane(
        plane=plane,
        coordinates=block.points[nodes],
        areas=areas,
        law=scene.law,
        penalty_normal=penalty_normal,
        penalty_tangential=penalty_tangential,
        trial_weight=weight_tangential,
        normal_weight=weight_normal,
    )
    kind = solver_kind or scene.solver.linear
    return Model(block, E, nu, K, node_to_plane, kind, backend=backend or scene.solver.backend)


def _trial_weights(stiffness, block, plane, areas, penalty_normal, penalty_tangential):
    """(ρ_N, ρ_T) of ``fefric.contact.complementarity``: ρ_i = c k_i / (ε A_i), at most 1,
    with k_i the block's stiffness at contact node i (its stiffness matrix's diagonal) in
    the plane's normal direction for ρ_N (ε = ε_N) and in its tangential directions for
    ρ_T (ε = ε_T): each blend moves its trial by c times what the block's stiffness does."""
    dim = block.dim
    dofs = dim * block.contact_nodes[:, None] + np.arange(dim)
    diagonal = stiffness.diagonal()[dofs]  # (nc, dim)
    k_normal = diagonal @ plane.normal**2
    k_tangential = (diagonal @ (plane.tangents**2).T).mean(axis=1)

    def weight(k, penalty):
        return np.minimum(1.0, COMPLEMENTARITY_FRACTION * k / (penalty * areas))

    return weight(k_normal, penalty_normal), weight(k_tangential, penalty_tangential)
