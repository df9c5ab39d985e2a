"""The scene file: schema, defaults and validation, before any work is done.

A scene is a TOML file (README, "Scene file reference") read into a frozen
:class:`Scene`. Every bad value raises :class:`fefric.errors.InputError` whose one-line
message names the file, the dotted key (``contact.penalty_normal``, ``load[2].steps``),
the value and what is allowed.

>>> s = scene_from_dict({"mesh": {"box": [2.0, 1.0], "cells": [8, 4]},
...                      "load": [{"steps": 4, "displacement": [0.1, -0.01]}]})
>>> s.dim, s.mesh.element, s.plane.normal, s.loads[0].modes
(2, 'quad1', (0.0, 1.0), ('displacement', 'displacement'))
"""

import copy
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from fefric.errors import InputError
from fefric.io.output import COMPRESSIONS
from fefric.io.validate import (
    Shown,
    check_keys,
    check_table,
    choice,
    integer,
    number,
    positive,
    string,
    vector,
)
from fefric.solve.factorization import BACKENDS, pardiso_available
from fefric.solve.paths import PATHS

__all__ = [
    "Scene",
    "MeshSpec",
    "Material",
    "Plane",
    "ContactSettings",
    "LoadSegment",
    "SolverSettings",
    "OutputSettings",
    "TomlSyntaxError",
    "DEFAULT_SCENE",
    "ELEMENTS",
    "load_scene",
    "read_toml",
    "scene_from_dict",
    "scene_to_dict",
    "default_scene",
]

#: Elements by dimension; the first is the default.
ELEMENTS = {2: ("quad1", "tri1", "quad2", "tri2"), 3: ("hex1", "tet1", "hex2", "tet2")}

#: Other names of elements (node counts, meshio names), for "did you mean" hints.
_ELEMENT_ALIASES = {
    "quad4": "quad1",
    "quad": "quad1",
    "quad8": "quad2",
    "quad9": "quad2",
    "tri3": "tri1",
    "triangle": "tri1",
    "tri6": "tri2",
    "triangle6": "tri2",
    "hex8": "hex1",
    "hexahedron": "hex1",
    "hex20": "hex2",
    "hex27": "hex2",
    "tet4": "tet1",
    "tetra": "tet1",
    "tet10": "tet2",
    "tetra10": "tet2",
}

#: meshio cell types of a mesh file → fefric element names (the body's cells).
_MESHIO_ELEMENTS = {
    "quad": (2, "quad1"),
    "triangle": (2, "tri1"),
    "quad9": (2, "quad2"),
    "triangle6": (2, "tri2"),
    "hexahedron": (3, "hex1"),
    "tetra": (3, "tet1"),
    "hexahedron27": (3, "hex2"),
    "tetra10": (3, "tet2"),
}

#: Load modes of a component of the loaded boundary.
MODES = ("displacement", "force", "free")

#: Mode changes allowed from one load segment to the next (besides keeping the mode):
#: a prescribed displacement may be released (the issue's example scene does this).
_MODE_CHANGES = {("displacement", "free")}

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
class MeshSpec:
    """The body's mesh: a generated box ``[0, Lx] x [0, Ly] (x [0, Lz])`` or a file.

    For a box the contact boundary is the face at the lowest coordinate of the last
    axis and the loaded boundary the face opposite; for a file they are the named
    boundaries ``contact`` and ``loaded``. ``file`` is an absolute path.
    """

    dim: int
    element: str | None
    box: tuple[float, ...] | None = None
    cells: tuple[int, ...] | None = None
    file: str | None = None
    contact: str | None = None
    loaded: str | None = None


@dataclass(frozen=True)
class Material:
    """Linear elastic, isotropic: Young's modulus ``E`` > 0, Poisson's ratio ``nu``."""

    E: float = 1.0
    nu: float = 0.3


@dataclass(frozen=True)
class Plane:
    """The rigid plane: a point, the unit normal (into the block), its velocity."""

    point: tuple[float, ...]
    normal: tuple[float, ...]
    velocity: tuple[float, ...]


@dataclass(frozen=True)
class ContactSettings:
    """Normal and tangential contact regularisation.

    Penalties are in units of E/h (h the element size at the contact boundary);
    ``tolerance`` is the augmented Lagrangian's admissible penetration relative to h.
    """

    method: str = "penalty"
    penalty_normal: float = 100.0
    penalty_tangential: float = 100.0
    tolerance: float = 1e-4
    max_augmentations: int = 20


@dataclass(frozen=True)
class LoadSegment:
    """One ``[[load]]`` table: values at its end, reached linearly in ``steps`` steps.

    ``modes[c]`` is ``"displacement"``, ``"force"`` or ``"free"`` for component c of the
    loaded boundary (global axes); ``values[c]`` the end value (None when free).
    """

    steps: int
    duration: float
    modes: tuple[str, ...]
    values: tuple[float | None, ...]
    arc: tuple | None = None  # ((cx, cy), turns): components 0, 1 turn about the centre


@dataclass(frozen=True)
class Cycles:
    """``[cycles]``: the segments ``first``..last (1-based) repeated ``count`` times; the
    wear of each computed cycle stands for ``accelerate`` cycles (cycle jumping)."""

    count: int = 1
    first: int = 1
    accelerate: float = 1.0


@dataclass(frozen=True)
class SolverSettings:
    """Newton: relative residual ``tolerance``, iteration cap, step cuts, the correction
    path (``linear``, ``fefric.solve.paths``) and the sparse factorization ``backend``."""

    tolerance: float = 1e-10
    max_iterations: int = 25
    max_cuts: int = 6
    linear: str = "auto"
    max_wear_increment: float = 0.5
    backend: str = "auto"


@dataclass(frozen=True)
class OutputSettings:
    """Write the mesh fields and a checkpoint every ``every``-th step and at the last
    (history.csv: every step); ``compression`` of the VTU files: "zlib" (meshio's
    default), "lzma" (15 % smaller, 7× slower to write) or "none" (10× faster to write,
    2.5× larger)."""

    every: int = 1
    compression: str = "zlib"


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
        """Steps over all load segments and their cycles."""
        if self.cycles is None:
            return sum(seg.steps for seg in self.loads)
        first = self.cycles.first - 1
        once = sum(seg.steps for seg in self.loads[:first])
        return once + self.cycles.count * sum(seg.steps for seg in self.loads[first:])


class TomlSyntaxError(InputError):
    """A TOML syntax error, one line with the file, line, column and the line's text."""

    def __init__(self, message, line_text=None, file=None):
        self.message, self.line_text = message, line_text
        super().__init__("(syntax)", Shown(line_text or ""), message, file=file)

    def _text(self):
        where = f"{self.file}: " if self.file else ""
        near = f": {self.line_text.strip()!r}" if self.line_text else ""
        return f"{where}TOML syntax error: {self.message}{near}"

    def in_file(self, file):
        """The same error, attributed to ``file``."""
        return TomlSyntaxError(self.message, self.line_text, file=file)


def read_toml(path):
    """Read a TOML file; a missing file or a syntax error raises InputError.

    The syntax error's message carries tomllib's ``(at line L, column C)``.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError("file", str(path), "no such file") from None
    except (OSError, UnicodeDecodeError) as err:
        raise InputError("file", str(path), f"cannot be read: {err}") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        match = re.search(r"at line (\d+)", str(err))
        lines = text.splitlines()
        line = None
        if match and 1 <= int(match.group(1)) <= len(lines):
            line = lines[int(match.group(1)) - 1]
        raise TomlSyntaxError(str(err), line, file=str(path)) from None


def load_scene(path):
    """Read and validate a scene file; mesh files are relative to the scene's folder."""
    data = read_toml(path)
    return scene_from_dict(data, file=str(path), base_dir=Path(path).parent)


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
    mesh = _mesh(check_table(d.get("mesh", {}), "mesh"), base_dir)
    dim = mesh.dim
    friction = d.get("friction")
    wear = d.get("wear")
    law = _build_law(friction, "friction", "law_from_table")
    wear_law = _build_law(wear, "wear", "wear_from_table")
    if wear is not None and friction is None:
        raise InputError(
            "wear",
            Shown("[wear]"),
            "wear is driven by the frictional dissipation: it needs a [friction] table",
        )
    loads = _loads(d.get("load"), dim)
    return Scene(
        mesh=mesh,
        material=_material(check_table(d.get("material", {}), "material")),
        plane=_plane(check_table(d.get("plane", {}), "plane"), dim),
        contact=_contact(check_table(d.get("contact", {}), "contact")),
        loads=loads,
        cycles=_cycles(d.get("cycles"), len(loads)),
        solver=_solver(check_table(d.get("solver", {}), "solver")),
        output=_output(check_table(d.get("output", {}), "output")),
        friction=friction,
        wear=wear,
        law=law,
        wear_law=wear_law,
        file=None if file is None else str(file),
    )


def _build_law(table, key, builder):
    """Validate a law table with fefric.laws (skipped while that is not available)."""
    if table is None:
        return None
    check_table(table, key)
    try:
        import fefric.laws as laws

        build = getattr(laws, builder)
    except (ImportError, AttributeError):
        return None
    return build(table, key=key)


def _mesh(t, base_dir):
    check_keys(t, ("box", "cells", "element", "file", "contact", "loaded"), "mesh")
    if "file" in t:
        if "box" in t:
            raise InputError("mesh.file", t["file"], "give exactly one of mesh.box and mesh.file")
        for key in ("cells", "element"):
            if key in t:
                raise InputError(f"mesh.{key}", t[key], "only with mesh.box (a file sets it)")
        return _mesh_file(t, base_dir)
    for key in ("contact", "loaded"):
        if key in t:
            raise InputError(f"mesh.{key}", t[key], "only with mesh.file (a box names its faces)")
    if "box" in t:
        box = vector(t["box"], "mesh.box", lengths=(2, 3), item=positive, what="positive numbers")
        if "cells" not in t:
            raise InputError(
                "mesh.cells",
                Shown("missing"),
                f"required with mesh.box: {len(box)} positive integers",
            )
    else:
        box = (1.0, 1.0, 0.5)
    dim = len(box)
    cells = t.get("cells", [16, 16, 8])
    if not isinstance(cells, list) or len(cells) != dim:
        raise InputError(
            "mesh.cells", cells, f"must be a list of {dim} positive integers (as mesh.box)"
        )
    cells = vector(cells, "mesh.cells", length=dim, item=lambda v, k: integer(v, k, low=1))
    element = choice(
        t.get("element", ELEMENTS[dim][0]),
        "mesh.element",
        ELEMENTS[dim],
        aliases=_ELEMENT_ALIASES,
        context=f" for a {dim}D box",
    )
    return MeshSpec(dim=dim, element=element, box=box, cells=cells)


def _mesh_file(t, base_dir):
    name = string(t["file"], "mesh.file")
    path = (base_dir / name).resolve()
    if not path.is_file():
        raise InputError("mesh.file", name, f"no such file ({path})")
    contact = string(t.get("contact"), "mesh.contact") if "contact" in t else None
    loaded = string(t.get("loaded"), "mesh.loaded") if "loaded" in t else None
    for key, value in (("contact", contact), ("loaded", loaded)):
        if value is None:
            raise InputError(
                f"mesh.{key}",
                Shown("missing"),
                "required with mesh.file: the name of a boundary in the file",
            )
    dim, element, names = _mesh_file_info(path, name)
    for key, value in (("contact", contact), ("loaded", loaded)):
        if names and value not in names:
            raise InputError(
                f"mesh.{key}",
                value,
                "no such boundary in the mesh file; it has "
                + ", ".join(repr(n) for n in sorted(names)),
            )
    return MeshSpec(dim=dim, element=element, file=str(path), contact=contact, loaded=loaded)


def _mesh_file_info(path, name):
    """The dimension, element and named regions of a mesh file (meshio)."""
    import contextlib
    import io

    import meshio

    chatter = io.StringIO()
    try:
        with contextlib.redirect_stdout(chatter), contextlib.redirect_stderr(chatter):
            m = meshio.read(path)
    except (Exception, SystemExit) as err:  # meshio raises many kinds (even SystemExit)
        reason = str(err) if not isinstance(err, SystemExit) else chatter.getvalue().strip()
        reason = " ".join(reason.split()) or type(err).__name__
        raise InputError("mesh.file", name, f"cannot be read by meshio: {reason}") from None
    found = [_MESHIO_ELEMENTS[c.type] for c in m.cells if c.type in _MESHIO_ELEMENTS]
    if not found:
        raise InputError(
            "mesh.file",
            name,
            "has no body cells (quad, triangle, hexahedron, tetra or their quadratic variants)",
        )
    dim = max(d for d, _ in found)
    elements = {e for d, e in found if d == dim}
    element = elements.pop() if len(elements) == 1 else None
    names = set(m.field_data) | set(m.cell_sets) | set(m.point_sets)
    names = {n for n in names if not n.startswith("gmsh:")}
    return dim, element, names


def _material(t):
    check_keys(t, ("E", "nu"), "material")
    E = positive(t.get("E", 1.0), "material.E")
    nu = number(t.get("nu", 0.3), "material.nu")
    if not -1.0 < nu < 0.5:
        raise InputError("material.nu", t["nu"], "must be in (-1, 0.5)")
    return Material(E=E, nu=nu)


def _plane(t, dim):
    check_keys(t, ("point", "normal", "velocity"), "plane")
    zeros = [0.0] * dim
    point = vector(t.get("point", zeros), "plane.point", length=dim)
    normal = vector(t.get("normal", zeros[:-1] + [1.0]), "plane.normal", length=dim)
    length = math.sqrt(sum(x * x for x in normal))
    if not length > 0:
        raise InputError("plane.normal", t["normal"], "must be a non-zero vector")
    normal = tuple(x / length for x in normal)
    velocity = vector(t.get("velocity", zeros), "plane.velocity", length=dim)
    speed = math.sqrt(sum(v * v for v in velocity))
    along = sum(v * n for v, n in zip(velocity, normal, strict=True))
    if abs(along) > 1e-12 * max(1.0, speed):
        raise InputError(
            "plane.velocity",
            t["velocity"],
            f"must be tangential to the plane "
            f"(its component along the normal is {along:g}, must be 0)",
        )
    return Plane(point=point, normal=normal, velocity=velocity)


def _contact(t):
    keys = ("method", "penalty_normal", "penalty_tangential", "tolerance", "max_augmentations")
    check_keys(t, keys, "contact")
    d = ContactSettings()
    return ContactSettings(
        method=choice(t.get("method", d.method), "contact.method", ("penalty", "augmented")),
        penalty_normal=positive(
            t.get("penalty_normal", d.penalty_normal), "contact.penalty_normal"
        ),
        penalty_tangential=positive(
            t.get("penalty_tangential", d.penalty_tangential), "contact.penalty_tangential"
        ),
        tolerance=positive(t.get("tolerance", d.tolerance), "contact.tolerance"),
        max_augmentations=integer(
            t.get("max_augmentations", d.max_augmentations), "contact.max_augmentations", low=1
        ),
    )


def _load_value(v, key):
    if v == "free":
        return None
    if isinstance(v, str):
        raise InputError(key, v, "must be a number or 'free'")
    return number(v, key)


def _loads(value, dim):
    if value is None:
        raise InputError("load", Shown("missing"), "at least one [[load]] table is required")
    if not isinstance(value, list) or not value or not all(isinstance(x, dict) for x in value):
        raise InputError(
            "load",
            Shown("{...}" if isinstance(value, dict) else str(value)),
            "must be one or more [[load]] tables (an array of tables)",
        )
    segments = [_segment(t, f"load[{i}]", dim) for i, t in enumerate(value)]
    for i in range(1, len(segments)):
        for c in range(dim):
            before, now = segments[i - 1].modes[c], segments[i].modes[c]
            if now != before and (before, now) not in _MODE_CHANGES:
                key = f"load[{i}].{'force' if now == 'free' else now}[{c}]"
                shown = value[i].get(now, ["free"] * dim)[c] if now != "free" else "free"
                raise InputError(
                    key,
                    shown,
                    f"component {c} is in {before} mode in "
                    f"load[{i - 1}]; a component's mode must stay the same across "
                    "load segments (only a displacement may become 'free')",
                )
    return tuple(segments)


def _cycles(t, n_segments):
    if t is None:
        return None
    check_table(t, "cycles")
    check_keys(t, ("count", "first", "accelerate"), "cycles")
    count = integer(t.get("count", 1), "cycles.count", low=1)
    first = integer(t.get("first", 1), "cycles.first", low=1)
    if first > n_segments:
        raise InputError("cycles.first", first, f"must be a load segment, 1..{n_segments}")
    accelerate = number(t.get("accelerate", 1.0), "cycles.accelerate")
    if not accelerate >= 1.0:
        raise InputError("cycles.accelerate", accelerate, "must be >= 1")
    return Cycles(count=count, first=first, accelerate=accelerate)


def _arc(t, key, modes):
    if t is None:
        return None
    check_table(t, key)
    check_keys(t, ("center", "turns"), key)
    centre = vector(t.get("center", [0.0, 0.0]), f"{key}.center", length=2)
    turns = number(t.get("turns", 1.0), f"{key}.turns")
    if modes[0] != "displacement" or modes[1] != "displacement":
        raise InputError(
            key,
            Shown("{...}"),
            "needs components 0 and 1 in displacement mode (their values are then set by the arc)",
        )
    return (tuple(centre), turns)


def _segment(t, key, dim):
    check_keys(t, ("steps", "duration", "displacement", "force", "arc"), key)
    if "steps" not in t:
        raise InputError(f"{key}.steps", Shown("missing"), "required: an integer >= 1")
    steps = integer(t["steps"], f"{key}.steps", low=1)
    duration = positive(t.get("duration", 1.0), f"{key}.duration")
    free = ["free"] * dim
    disp = vector(t.get("displacement", free), f"{key}.displacement", length=dim, item=_load_value)
    force = vector(t.get("force", free), f"{key}.force", length=dim, item=_load_value)
    modes, values = [], []
    for c in range(dim):
        if disp[c] is not None and force[c] is not None:
            raise InputError(
                f"{key}.force[{c}]",
                force[c],
                f"component {c} is already "
                f"prescribed in {key}.displacement; each component may be in at "
                "most one of displacement and force (use 'free' in the other)",
            )
        if disp[c] is not None:
            modes.append("displacement")
            values.append(disp[c])
        elif force[c] is not None:
            modes.append("force")
            values.append(force[c])
        else:
            modes.append("free")
            values.append(None)
    arc = _arc(t.get("arc"), f"{key}.arc", modes)
    return LoadSegment(
        steps=steps, duration=duration, modes=tuple(modes), values=tuple(values), arc=arc
    )


def _solver(t):
    keys = ("tolerance", "max_iterations", "max_cuts", "linear", "max_wear_increment", "backend")
    check_keys(t, keys, "solver")
    d = SolverSettings()
    tol = positive(t.get("tolerance", d.tolerance), "solver.tolerance")
    if not tol < 1:
        raise InputError("solver.tolerance", t["tolerance"], "must be in (0, 1)")
    return SolverSettings(
        tolerance=tol,
        max_iterations=integer(
            t.get("max_iterations", d.max_iterations), "solver.max_iterations", low=1
        ),
        max_cuts=integer(t.get("max_cuts", d.max_cuts), "solver.max_cuts", low=0),
        linear=choice(t.get("linear", d.linear), "solver.linear", PATHS),
        max_wear_increment=positive(
            t.get("max_wear_increment", d.max_wear_increment), "solver.max_wear_increment"
        ),
        backend=_backend(t.get("backend", d.backend)),
    )


def _backend(value):
    backend = choice(value, "solver.backend", BACKENDS)
    if backend == "pardiso" and not pardiso_available():
        raise InputError("solver.backend", backend, "needs MKL (pip install mkl); or 'superlu'")
    return backend


def _output(t):
    check_keys(t, ("every", "compression"), "output")
    return OutputSettings(
        every=integer(t.get("every", 1), "output.every", low=1),
        compression=choice(t.get("compression", "zlib"), "output.compression", COMPRESSIONS),
    )


def scene_to_dict(scene):
    """A TOML-ready dict that :func:`scene_from_dict` turns back into ``scene``.

    >>> s = default_scene()
    >>> scene_from_dict(scene_to_dict(s)) == s
    True
    """
    m = scene.mesh
    if m.file is None:
        mesh = {"box": list(m.box), "cells": list(m.cells), "element": m.element}
    else:
        mesh = {"file": m.file, "contact": m.contact, "loaded": m.loaded}
    loads = []
    for seg in scene.loads:
        t = {"steps": seg.steps, "duration": seg.duration}
        for mode in ("displacement", "force"):
            if mode in seg.modes:
                t[mode] = [
                    v if m_ == mode else "free" for m_, v in zip(seg.modes, seg.values, strict=True)
                ]
        if seg.arc is not None:
            t["arc"] = {"center": list(seg.arc[0]), "turns": seg.arc[1]}
        loads.append(t)
    d = {
        "mesh": mesh,
        "material": {"E": scene.material.E, "nu": scene.material.nu},
        "plane": {k: list(getattr(scene.plane, k)) for k in ("point", "normal", "velocity")},
        "contact": dict(vars(scene.contact)),
        "load": loads,
        "solver": dict(vars(scene.solver)),
        "output": dict(vars(scene.output)),
    }
    if scene.friction is not None:
        d["friction"] = copy.deepcopy(scene.friction)
    if scene.wear is not None:
        d["wear"] = copy.deepcopy(scene.wear)
    if scene.cycles is not None:
        d["cycles"] = dict(vars(scene.cycles))
    return d
