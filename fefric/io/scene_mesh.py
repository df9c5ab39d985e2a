"""The ``[mesh]`` table of a scene: a generated box, a mesh file (read once) or a curved
body meshed with Gmsh (``shape``).

The element names come from the element table of :mod:`fefric.fem.mesh`; a mesh file is
read here, with :func:`fefric.fem.file_mesh`, into the :class:`~fefric.fem.BlockMesh`
that the model uses (so a file that cannot be used is rejected before a run starts). A
shape's lengths, element and estimated size are checked here, and Gmsh loaded; the body
is meshed when the model is built (:meth:`MeshSpec.block_mesh`).
"""

import hashlib
from dataclasses import dataclass, field
from typing import ClassVar

from fefric.errors import InputError
from fefric.fem import mesh_checks
from fefric.fem.mesh import (
    ELEMENT_ALIASES,
    UNSUPPORTED_ELEMENTS,
    BlockMesh,
    box_mesh,
    element_names,
    file_mesh,
)
from fefric.fem.shapes import Shape
from fefric.validate import MISSING, check_keys, choice, integer, scale, string, vector

from .scene_shape import SHAPE_KEYS, shape_spec, shape_to_dict

__all__ = ["MeshSpec", "mesh_spec", "mesh_to_dict"]

_KEYS = ("box", "cells", "element", "file", "contact", "loaded", "sha256", *SHAPE_KEYS)


@dataclass(frozen=True)
class MeshSpec:
    """The body's mesh: a generated box ``[0, Lx] x [0, Ly] (x [0, Lz])``, a file or a
    curved body (``shape``, :mod:`fefric.fem.shapes`).

    For a box the contact boundary is the face at the lowest coordinate of the last
    axis and the loaded boundary the face opposite; for a file and a shape they are the
    named boundaries ``contact`` and ``loaded``. ``file`` is an absolute path, ``sha256``
    the SHA-256 of its bytes (a run's saved scene pins its mesh: a resume or a sweep's
    finished variant on a file changed since is refused or rerun), and ``block`` the
    mesh read from it (None for a box and a shape: the model meshes them).
    """

    default_box: ClassVar[tuple] = (1.0, 1.0, 0.5)
    default_cells: ClassVar[tuple] = (16, 16, 8)

    dim: int
    element: str
    box: tuple[float, ...] | None = None
    cells: tuple[int, ...] | None = None
    file: str | None = None
    contact: str | None = None
    loaded: str | None = None
    shape: Shape | None = None
    sha256: str | None = None
    block: BlockMesh | None = field(default=None, compare=False, repr=False)

    def block_mesh(self, plane_normal):
        """The :class:`BlockMesh`: the file's, or the box or shape meshed now."""
        if self.block is not None:
            return self.block
        if self.shape is not None:
            from fefric.fem.shapes import shape_block

            return shape_block(self.shape)
        return box_mesh(self.box, self.cells, self.element, plane_normal)


def mesh_spec(t, base_dir):
    """The :class:`MeshSpec` of a ``[mesh]`` table; a relative file is taken from
    ``base_dir``."""
    check_keys(t, _KEYS, "mesh")
    if "shape" in t:
        for key in ("box", "cells", "file", "contact", "loaded", "sha256"):
            if key in t:
                raise InputError(f"mesh.{key}", t[key], "not with mesh.shape (a shape is meshed)")
        shape = shape_spec(t, _element)
        return MeshSpec(dim=shape.dim, element=shape.element, shape=shape)
    for key in SHAPE_KEYS:
        if key in t:
            raise InputError(f"mesh.{key}", t[key], "only with mesh.shape")
    if "file" in t:
        if "box" in t:
            raise InputError("mesh.file", t["file"], "give exactly one of mesh.box and mesh.file")
        for key in ("cells", "element"):
            if key in t:
                raise InputError(f"mesh.{key}", t[key], "only with mesh.box (a file sets it)")
        return _mesh_file(t, base_dir)
    for key in ("contact", "loaded", "sha256"):
        if key in t:
            raise InputError(f"mesh.{key}", t[key], "only with mesh.file (a box names its faces)")
    if "box" in t:
        box = vector(t["box"], "mesh.box", lengths=(2, 3), item=scale, what="positive numbers")
        if "cells" not in t:
            raise InputError(
                "mesh.cells", MISSING, f"required with mesh.box: {len(box)} positive integers"
            )
    else:
        box = MeshSpec.default_box
    dim = len(box)
    cells = t.get("cells", list(MeshSpec.default_cells))
    if not isinstance(cells, list) or len(cells) != dim:
        raise InputError(
            "mesh.cells", cells, f"must be a list of {dim} positive integers (as mesh.box)"
        )
    cells = vector(cells, "mesh.cells", length=dim, item=lambda v, k: integer(v, k, low=1))
    element = _element(t.get("element", element_names(dim)[0]), dim)
    return MeshSpec(dim=dim, element=element, box=box, cells=cells)


def _element(value, dim, what="box"):
    context = f" for a {dim}D {what}"
    if isinstance(value, str) and value in UNSUPPORTED_ELEMENTS:  # not a list: unhashable
        context += f" ({value}: {UNSUPPORTED_ELEMENTS[value]})"
    return choice(value, "mesh.element", element_names(dim), ELEMENT_ALIASES, context)


def _mesh_file(t, base_dir):
    name = string(t["file"], "mesh.file")
    names = {}
    for key in ("contact", "loaded"):
        if key not in t:
            raise InputError(
                f"mesh.{key}",
                MISSING,
                "required with mesh.file: the name of a boundary in the file",
            )
        names[key] = string(t[key], f"mesh.{key}")
    path = mesh_checks.file_path(base_dir, name)
    try:
        block = file_mesh(path, names["contact"], names["loaded"])
    except InputError as err:
        if err.key != "mesh.file":
            raise
        raise InputError("mesh.file", name, f"{err.allowed} ({path})") from None
    digest = hashlib.sha256(path.read_bytes()).hexdigest()
    if "sha256" in t and t["sha256"] != digest:
        raise InputError(
            "mesh.sha256",
            t["sha256"],
            f"the mesh file {path} has changed since (its SHA-256 is now {digest}): the "
            "run or scene that pinned it was made on another mesh",
        )
    return MeshSpec(
        dim=block.dim, element=block.element, file=str(path), block=block, sha256=digest, **names
    )


def mesh_to_dict(spec):
    """The ``[mesh]`` table of a :class:`MeshSpec`."""
    if spec.shape is not None:
        return shape_to_dict(spec.shape)
    if spec.file is None:
        return {"box": list(spec.box), "cells": list(spec.cells), "element": spec.element}
    return {
        "file": spec.file,
        "contact": spec.contact,
        "loaded": spec.loaded,
        "sha256": spec.sha256,
    }
