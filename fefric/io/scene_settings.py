"""The settings tables of a scene: ``[material]``, ``[plane]``, ``[contact]``,
``[solver]`` and ``[output]``, each a frozen dataclass that holds its defaults and a
function that checks the table and fills them in (:mod:`fefric.io.scene` asks them).

>>> plane_settings({"normal": [0.0, 2.0]}, 2).normal
(0.0, 1.0)
"""

import math
from dataclasses import asdict, dataclass

from fefric.errors import InputError
from fefric.io.output import COMPRESSIONS
from fefric.solve.factorization import BACKENDS
from fefric.solve.paths import PATHS
from fefric.validate import (
    MAGNITUDE,
    MAX_AUGMENTATIONS,
    MAX_CUTS,
    MAX_ITERATIONS,
    PENALTY_RANGE,
    check_keys,
    choice,
    coordinate,
    integer,
    number,
    scale,
    vector,
)

__all__ = [
    "Material",
    "Plane",
    "ContactSettings",
    "SolverSettings",
    "OutputSettings",
    "material_settings",
    "plane_settings",
    "contact_settings",
    "solver_settings",
    "output_settings",
]


@dataclass(frozen=True)
class Material:
    """Linear elastic, isotropic: Young's modulus ``E`` > 0, Poisson's ratio ``nu``."""

    E: float = 1.0
    nu: float = 0.3


@dataclass(frozen=True)
class Plane:
    """The rigid plane: a point, the unit normal (into the block), its velocity.

    ``normal`` is normalised here, once; the contact layer takes it as given.
    """

    point: tuple[float, ...]
    normal: tuple[float, ...]
    velocity: tuple[float, ...]

    @classmethod
    def default(cls, dim):
        """The plane through the origin with normal +y (2D) or +z (3D), at rest."""
        zeros = (0.0,) * dim
        return cls(point=zeros, normal=zeros[:-1] + (1.0,), velocity=zeros)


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
class SolverSettings:
    """Newton: relative residual ``tolerance``, iteration cap, step cuts, the Newton path
    (``linear``), the sparse direct solver (``backend``) and the wear increment limit."""

    tolerance: float = 1e-10
    max_iterations: int = 25
    max_cuts: int = 6
    linear: str = "auto"
    backend: str = "auto"
    max_wear_increment: float = 0.5


@dataclass(frozen=True)
class OutputSettings:
    """Write the mesh fields and a checkpoint every ``every``-th step and at the last
    (history.csv: every step); the contact face's fields also every ``face_every``-th
    step (``None`` in the table: as ``every``), which costs no solve of the block's
    interior; ``compression`` of the VTU files (one of
    :data:`fefric.io.output.COMPRESSIONS`; sizes and write times in BENCHMARKS.md)."""

    every: int = 1
    face_every: int | None = None
    compression: str = "zlib"

    def __post_init__(self):
        if self.face_every is None:
            object.__setattr__(self, "face_every", self.every)


def material_settings(t):
    """The ``[material]`` table ``t`` checked: a :class:`Material`."""
    check_keys(t, ("E", "nu"), "material")
    d = Material()
    E = scale(t.get("E", d.E), "material.E")
    nu = number(t.get("nu", d.nu), "material.nu")
    if not -1.0 < nu < 0.5:
        raise InputError("material.nu", t["nu"], "must be in (-1, 0.5)")
    return Material(E=E, nu=nu)


def plane_settings(t, dim):
    """The ``[plane]`` table ``t`` checked: a :class:`Plane` with its normal normalised."""
    check_keys(t, ("point", "normal", "velocity"), "plane")
    d = Plane.default(dim)
    point = vector(t.get("point", list(d.point)), "plane.point", length=dim, item=coordinate)
    normal = vector(t.get("normal", list(d.normal)), "plane.normal", length=dim)
    largest = max(abs(x) for x in normal)
    if not largest > 0:
        raise InputError("plane.normal", t["normal"], "must be a non-zero vector")
    # scaled by its largest entry first: the squares of 1e200 or 1e-200 are not doubles
    normal = tuple(x / largest for x in normal)
    length = math.sqrt(sum(x * x for x in normal))
    normal = tuple(x / length for x in normal)
    velocity = vector(
        t.get("velocity", list(d.velocity)), "plane.velocity", length=dim, item=coordinate
    )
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


def _penalty(t, name, default):
    low, high = PENALTY_RANGE
    return number(t.get(name, default), f"contact.{name}", low=low, high=high)


def contact_settings(t):
    """The ``[contact]`` table ``t`` checked: a :class:`ContactSettings`."""
    d = ContactSettings()
    check_keys(t, tuple(asdict(d)), "contact")
    return ContactSettings(
        method=choice(t.get("method", d.method), "contact.method", ("penalty", "augmented")),
        penalty_normal=_penalty(t, "penalty_normal", d.penalty_normal),
        penalty_tangential=_penalty(t, "penalty_tangential", d.penalty_tangential),
        tolerance=number(t.get("tolerance", d.tolerance), "contact.tolerance", 1e-12, 1.0),
        max_augmentations=integer(
            t.get("max_augmentations", d.max_augmentations),
            "contact.max_augmentations",
            low=1,
            high=MAX_AUGMENTATIONS,
        ),
    )


def solver_settings(t):
    """The ``[solver]`` table ``t`` checked: a :class:`SolverSettings` (whether this
    machine has the backend or the path is :func:`fefric.preflight.preflight`'s)."""
    d = SolverSettings()
    check_keys(t, tuple(asdict(d)), "solver")
    # below 1e-15 the relative residual is under the rounding of the residual itself
    tol = number(t.get("tolerance", d.tolerance), "solver.tolerance", 1e-15, 1.0, high_open=True)
    backend = choice(t.get("backend", d.backend), "solver.backend", BACKENDS)
    linear = choice(t.get("linear", d.linear), "solver.linear", PATHS)
    return SolverSettings(
        tolerance=tol,
        max_iterations=integer(
            t.get("max_iterations", d.max_iterations),
            "solver.max_iterations",
            low=1,
            high=MAX_ITERATIONS,
        ),
        max_cuts=integer(t.get("max_cuts", d.max_cuts), "solver.max_cuts", low=0, high=MAX_CUTS),
        linear=linear,
        backend=backend,
        max_wear_increment=number(
            t.get("max_wear_increment", d.max_wear_increment),
            "solver.max_wear_increment",
            low=0.0,
            high=MAGNITUDE,
            low_open=True,
        ),
    )


def output_settings(t):
    """The ``[output]`` table ``t`` checked: an :class:`OutputSettings`."""
    d = OutputSettings()
    check_keys(t, tuple(asdict(d)), "output")
    every = integer(t.get("every", d.every), "output.every", low=1)
    return OutputSettings(
        every=every,
        face_every=integer(t.get("face_every", every), "output.face_every", low=1),
        compression=choice(t.get("compression", d.compression), "output.compression", COMPRESSIONS),
    )
