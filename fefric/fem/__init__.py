"""Finite-element layer: block meshes with named boundaries and the element table, elastic
assembly, nodal areas, stress recovery and the reduced system of the loaded boundary's
load modes."""

from fefric.fem.areas import lumped_nodal_areas
from fefric.fem.constraints import MODES, ConstrainedSystem, LoadMode
from fefric.fem.elasticity import (
    StressRecovery,
    lame,
    nodal_stress,
    stiffness_matrix,
    von_mises,
)
from fefric.fem.mesh import (
    ELEMENTS,
    BlockMesh,
    box_mesh,
    check_facing,
    element_names,
    file_mesh,
)

__all__ = [
    "BlockMesh",
    "box_mesh",
    "file_mesh",
    "check_facing",
    "ELEMENTS",
    "element_names",
    "stiffness_matrix",
    "StressRecovery",
    "nodal_stress",
    "von_mises",
    "lame",
    "lumped_nodal_areas",
    "ConstrainedSystem",
    "MODES",
    "LoadMode",
]
