"""The scene file: schema, defaults and validation, before any work is done.

A scene is a TOML file (README, "The scene file") read into a frozen :class:`Scene`.
Every bad value raises :class:`fefric.errors.InputError` whose one-line message names
the file, the dotted key (``contact.penalty_normal``, ``load[2].steps``), the value and
what is allowed. Defaults live on the dataclasses only; the ``[mesh]`` table is checked
in :mod:`fefric.io.scene_mesh`, the loads in :mod:`fefric.io.scene_loads`, the settings
tables (material, plane, contact, solver, output) in :mod:`fefric.io.scene_settings`, the
law tables by :mod:`fefric.laws`.

>>> s = scene_from_dict({"mesh": {"box": [2.0, 1.0], "cells": [8, 4]},
...                      "load": [{"steps": 4, "displacement": [0.1, -0.01]}]})
>>> s.dim, s.mesh.element, s.plane.normal, s.loads[0].modes
(2, 'quad1', (0.0, 1.0), ('displacement', 'displacement'))
"""

import copy
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from fefric.errors import InputError
from fefric.fem import check_facing
from fefric.io.scene_loads import (
    Cycles,
    LoadSegment,
    check_cycles,
    cycles_table,
    load_segments,
    loads_to_dict,
)
from fefric.io.scene_mesh import MeshSpec, mesh_spec, mesh_to_dict
from fefric.io.scene_settings import (
    ContactSettings,
    Material,
    OutputSettings,
    Plane,
    SolverSettings,
    contact_settings,
    material_settings,
    output_settings,
    plane_settings,
    solver_settings,
)
from fefric.laws import law_from_table, wear_from_table
from fefric.validate import (
    CONTACT_ANISOTROPY_MIN,
    CONTACT_SUPERELLIPSE_N_MIN,
    Shown,
    check_keys,
    check_table,
    read_toml,
)

__all__ = [
    "Scene",
    "MeshSpec",
    "Material",
    "Plane",
    "ContactSettings",
    "LoadSegment",
    "Cycles",
    "SolverSettings",
    "OutputSettings",
    "DEFAULT_SCENE",
    "load_scene",
    "scene_from_dict",
    "scene_to_dict",
    "default_scene",
    "saved_scene_matches",
]

#: The built-in scene of ``fefric run`` without a file (written out by --print-default):
#: a 3D block pressed onto the plane z = 0 by a prescribed displacement of its top face,
#: then slid at an angle to the orthotropy axes of an elliptic non-associated law.
DEFAULT_SCENE = {
    "mesh": {"box": [1.0, 1.0, 0.5], "cells": [12, 12, 6], "element": "hex1"},
    "material": {"E": 1.0, "nu": 0.3},
    "plane": {"point": [0.0, 0.0, 0.0], "normal": [0.0, 0.0, 1.0]},
    "contact": {"method": "penalty", "penalty_normal": 100.0, "penalty_tangential": 100.0},
    "friction": {
        "limit": "elliptic",
        "c1": 0.4,
        "c2": 0.2,
        "theta": 0.5,
        "potential": "elliptic",
        "p": 0.5,
    },
    "load": [
        {"steps": 5, "displacement": [0.0, 0.0, -0.01]},
        {"steps": 20, "displacement": [0.05, 0.02, -0.01]},
    ],
}

_TOP_KEYS = (
    "mesh",
    "material",
    "plane",
    "contact",
    "friction",
    "wear",
    "load",
    "cycles",
    "solver",
    "output",
)


@dataclass(frozen=True)
class Scene:
    """A validated scene with every default filled in.

    ``friction`` and ``wear`` are the raw tables (None if absent); ``law`` and
    ``wear_law`` the objects built from them by :mod:`fefric.laws` (None if absent).
    """

    mesh: MeshSpec
    material: Material
    plane: Plane
    contact: ContactSettings
    loads: tuple[LoadSegment, ...]
    solver: SolverSettings = field(default_factory=SolverSettings)
    output: OutputSettings = field(default_factory=OutputSettings)
    cycles: Cycles | None = None
    friction: dict | None = None
    wear: dict | None = None
    law: object = field(default=None, compare=False)
    wear_law: object = field(default=None, compare=False)
    file: str | None = field(default=None, compare=False)

    @property
    def dim(self):
        """2 (plane strain) or 3."""
        return self.mesh.dim

    @property
    def total_steps(self):
        """Steps over all load segments and their computed cycles (with a tolerance, those
        of two cycles: the jumps are chosen as the run goes)."""
        if self.cycles is None:
            return sum(segment.steps for segment in self.loads)
        first = self.cycles.first - 1
        once = sum(segment.steps for segment in self.loads[:first])
        repeated = sum(segment.steps for segment in self.loads[first:])
        if self.cycles.tolerance is not None:
            return once + min(self.cycles.count, 2) * repeated
        return once + math.ceil(self.cycles.count / self.cycles.accelerate) * repeated


def load_scene(path):
    """Read and validate a scene file; mesh files are relative to the scene's folder."""
    data = read_toml(path)
    return scene_from_dict(data, file=str(path), base_dir=Path(path).parent)


def saved_scene_matches(path, scene):
    """Whether the scene file ``path`` (a run's saved ``scene.toml``, or any scene file)
    describes ``scene``: the same tables, or the same scene once validated."""
    try:
        data = read_toml(path)
        if data == scene_to_dict(scene):
            return True
        return scene_from_dict(data, base_dir=Path(path).parent) == scene
    except InputError:
        return False


def default_scene():
    """The built-in scene (:data:`DEFAULT_SCENE`), validated."""
    return scene_from_dict(copy.deepcopy(DEFAULT_SCENE), file=None)


def scene_from_dict(d, file=None, base_dir="."):
    """Validate the scene table ``d`` and fill defaults; errors name ``file``.

    Parameters
    ----------
    d : dict
        The parsed TOML document.
    file : str, optional
        The scene file's name, for messages.
    base_dir : str or Path
        Folder that a relative ``mesh.file`` is taken from.

    Returns
    -------
    Scene
    """
    try:
        return _scene(d, file, Path(base_dir))
    except InputError as err:
        if err.file is None and file is not None:
            raise err.in_file(file) from None
        raise


def _scene(d, file, base_dir):
    check_table(d, "scene")
    check_keys(d, _TOP_KEYS, "")
    mesh = mesh_spec(check_table(d.get("mesh", {}), "mesh"), base_dir)
    friction, wear = d.get("friction"), d.get("wear")
    law = None if friction is None else law_from_table(friction, key="friction")
    if law is not None:
        _check_contact_law(friction, law)
    wear_law = None if wear is None else wear_from_table(wear, key="wear")
    if wear is not None and friction is None:
        raise InputError(
            "wear",
            Shown("[wear]"),
            "wear is driven by the frictional dissipation: it needs a [friction] table",
        )
    loads = load_segments(d.get("load"), mesh.dim)
    plane = plane_settings(check_table(d.get("plane", {}), "plane"), mesh.dim)
    if mesh.block is not None:
        check_facing(mesh.block, plane.normal)
    cycles = cycles_table(d.get("cycles"), loads, d.get("load"))
    solver = solver_settings(check_table(d.get("solver", {}), "solver"))
    check_cycles(cycles, solver.tolerance, wear_law, plane.velocity)
    _check_counterface_centres(loads, d.get("load"))
    _check_frictionless_segments(loads, law, wear_law)
    return Scene(
        mesh=mesh,
        material=material_settings(check_table(d.get("material", {}), "material")),
        plane=plane,
        contact=contact_settings(check_table(d.get("contact", {}), "contact")),
        loads=loads,
        cycles=cycles,
        solver=solver,
        output=output_settings(check_table(d.get("output", {}), "output")),
        friction=friction,
        wear=wear,
        law=law,
        wear_law=wear_law,
        file=None if file is None else str(file),
    )


def _check_counterface_centres(loads, tables):
    """The counterface turns about one axis: every segment that turns it names the same
    centre."""
    turning = [i for i, segment in enumerate(loads) if segment.counterface is not None]
    for i in turning[1:]:
        if loads[i].counterface[0] != loads[turning[0]].counterface[0]:
            raise InputError(
                f"load[{i}].counterface.center",
                list(loads[i].counterface[0]),
                f"must be load[{turning[0]}]'s, {list(loads[turning[0]].counterface[0])}: "
                "the counterface turns about one axis",
            )


def _check_frictionless_segments(loads, law, wear_law):
    """``[[load]] friction = false`` turns off a [friction] table that the scene has, and
    not in a scene that wears (its wear is driven by the frictional dissipation)."""
    for i, segment in enumerate(loads):
        if segment.friction:
            continue
        if law is None:
            raise InputError(
                f"load[{i}].friction",
                Shown("false"),
                "turns off the friction of a segment: the scene has no [friction] table "
                "(its contact is frictionless already)",
            )
        if wear_law is not None:
            raise InputError(
                f"load[{i}].friction",
                Shown("false"),
                "is not allowed in a scene with [wear]: the wear is driven by the frictional "
                "dissipation of every step",
            )


def _check_contact_law(table, law):
    """The laws the contact return map converges on (validate.CONTACT_*): a limit curve
    that is not too thin, and a superellipse whose corners are not too sharp where the
    slip direction is the normal of f or of f^p (the associated potential: near a corner
    it turns by 45° within an arc of 2^(−1/(n − 1)), 1e-6 at n = 1.05 and 1e-30 at
    n = 1.01, where the return map's brackets miss it; the power potential is the same
    law at p = 1, and is bounded for every p). The elliptic potential's normal is smooth,
    and its return map converges on any n ≥ 1 (benchmarks/return_map_edges.py)."""
    if (
        table.get("limit") == "superelliptic"
        and law.potential.name != "elliptic"
        and law.limit.n < CONTACT_SUPERELLIPSE_N_MIN
    ):
        raise InputError(
            "friction.n",
            table["n"],
            f"must be >= {CONTACT_SUPERELLIPSE_N_MIN:g} in a scene with the "
            f"{law.potential.name} potential (the contact return map does not converge at "
            "the sharp corners of n closer to 1; the elliptic potential takes any n >= 1)",
        )
    f = law.f_local(np.linspace(0.0, np.pi, 721))  # the law's axes: its extremes on the grid
    if f.min() < CONTACT_ANISOTROPY_MIN * f.max():
        name = {"fourier": "a", "asperity": "mu"}.get(table["limit"])
        if name is None:  # elliptic, superelliptic: the smaller coefficient
            name = "c1" if table["c1"] < table["c2"] else "c2"
        raise InputError(
            f"friction.{name}",
            table[name],
            f"the limit curve is too thin for the contact return map: min f(α) / max f(α) = "
            f"{f.min() / f.max():.3g} must be >= {CONTACT_ANISOTROPY_MIN:g} in a scene",
        )


def scene_to_dict(scene):
    """A TOML-ready dict that :func:`scene_from_dict` turns back into ``scene``.

    >>> s = default_scene()
    >>> scene_from_dict(scene_to_dict(s)) == s
    True
    """
    d = {
        "mesh": mesh_to_dict(scene.mesh),
        "material": asdict(scene.material),
        "plane": {k: list(v) for k, v in asdict(scene.plane).items()},
        "contact": asdict(scene.contact),
        "load": loads_to_dict(scene.loads),
        "solver": asdict(scene.solver),
        "output": asdict(scene.output),
    }
    if scene.friction is not None:
        d["friction"] = copy.deepcopy(scene.friction)
    if scene.wear is not None:
        d["wear"] = copy.deepcopy(scene.wear)
    if scene.cycles is not None:
        d["cycles"] = {k: v for k, v in asdict(scene.cycles).items() if v is not None}
    return d
