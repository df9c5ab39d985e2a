"""The ``[[load]]`` segments and the ``[cycles]`` table of a scene.

A segment gives each component of the loaded boundary a mode (a
:class:`fefric.fem.LoadMode`, the load modes the constrained system knows) and an end
value.
"""

import math
from dataclasses import dataclass

from fefric.errors import InputError
from fefric.fem.constraints import LoadMode
from fefric.validate import (
    CYCLE_TOLERANCE_FACTOR,
    MAGNITUDE,
    MAX_ACCELERATE,
    MAX_CYCLES,
    MAX_STEPS,
    MAX_TURNS,
    MIN_CYCLE_TOLERANCE,
    MISSING,
    Shown,
    check_keys,
    check_table,
    choice,
    coordinate,
    integer,
    number,
    scale,
    vector,
)

__all__ = [
    "LoadSegment",
    "Cycles",
    "UNTIL",
    "load_segments",
    "cycles_table",
    "check_cycles",
    "loads_to_dict",
]

DISPLACEMENT, FORCE, FREE = LoadMode.DISPLACEMENT, LoadMode.FORCE, LoadMode.FREE

#: Mode changes allowed from one load segment to the next (besides keeping the mode):
#: a prescribed displacement may be released.
_MODE_CHANGES = {(DISPLACEMENT, FREE)}


@dataclass(frozen=True)
class LoadSegment:
    """One ``[[load]]`` table: values at its end, reached linearly in ``steps`` steps
    over ``duration``.

    ``modes[c]`` is the :class:`~fefric.fem.LoadMode` of component c of the loaded
    boundary (global axes); ``values[c]`` the end value (None when free).
    ``arc = ((cx, cy), turns)``: components 0, 1 turn about the centre.
    ``counterface = ((cx, cy, cz), turns)``: the plane turns by ``turns`` turns about the
    axis through the centre along its normal (3D; a pin-on-disc's disc).
    ``friction = False``: the contact is frictionless during the segment (a frictionless
    press, as Hertz and Mindlin assume: no tangential traction locked in before a shear).
    """

    steps: int
    modes: tuple[LoadMode, ...]
    values: tuple[float | None, ...]
    duration: float = 1.0
    arc: tuple | None = None
    counterface: tuple | None = None
    friction: bool = True


#: ``[cycles] until``: run ``count`` cycles, or stop at the steady state of the wear
UNTIL = ("count", "steady")


@dataclass(frozen=True)
class Cycles:
    """``[cycles]``: the segments ``first``..last (1-based) form a cycle, and the run
    represents ``count`` cycles of them.

    ``accelerate`` = k: each computed cycle's wear stands for k cycles (a fixed factor:
    ⌈count / k⌉ cycles are computed). ``tolerance``: the cycles computed and the jumps
    between them are chosen so that the wear depth's error stays within ``tolerance``
    of the largest depth (:mod:`fefric.solve.cycle_jumps`). ``until = "steady"``: the
    run stops once the wear added per cycle is the same at every node that carries load,
    within ``steady_tolerance`` of its mean (at most ``count`` cycles).
    """

    count: int = 1
    first: int = 1
    accelerate: float = 1.0
    tolerance: float | None = None
    until: str = "count"
    steady_tolerance: float = 1e-2


@dataclass(frozen=True)
class _Arc:
    """The defaults of an ``arc`` table."""

    center: tuple = (0.0, 0.0)
    turns: float = 1.0


def _load_value(v, key):
    if v == FREE:
        return None
    if isinstance(v, str):
        raise InputError(key, v, "must be a number or 'free'")
    return coordinate(v, key)


def load_segments(value, dim):
    """The :class:`LoadSegment` tuple of the ``load`` array of tables."""
    if value is None:
        raise InputError("load", MISSING, "at least one [[load]] table is required")
    if not isinstance(value, list) or not value or not all(isinstance(x, dict) for x in value):
        raise InputError(
            "load",
            Shown("{...}" if isinstance(value, dict) else str(value)),
            "must be one or more [[load]] tables (an array of tables)",
        )
    segments = [_segment(t, f"load[{i}]", dim) for i, t in enumerate(value)]
    for i in range(1, len(segments)):
        _check_mode_change(segments, value, i - 1, i, dim)
    _check_total_steps(sum(segment.steps for segment in segments), segments)
    return tuple(segments)


def _check_mode_change(segments, tables, before_index, index, dim, after=""):
    """Segment ``index`` may follow segment ``before_index``: each component keeps its
    mode, or a displacement becomes free."""
    for c in range(dim):
        before, now = segments[before_index].modes[c], segments[index].modes[c]
        if now != before and (before, now) not in _MODE_CHANGES:
            key = f"load[{index}].{FORCE if now == FREE else now}[{c}]"
            shown = tables[index].get(now, [FREE] * dim)[c] if now != FREE else FREE
            raise InputError(
                key,
                shown,
                f"component {c} is in {before} mode in load[{before_index}]{after}; a "
                "component's mode must stay the same across load segments (only a "
                "displacement may become 'free')",
            )


def _check_total_steps(total, segments, key=None, value=None):
    """At most :data:`fefric.validate.MAX_STEPS` steps in a run: InputError naming ``key``
    (default: the ``steps`` of the largest segment)."""
    if total <= MAX_STEPS:
        return
    if key is None:
        i = max(range(len(segments)), key=lambda k: segments[k].steps)
        key, value = f"load[{i}].steps", segments[i].steps
    raise InputError(
        key,
        value,
        f"the run would have {total:,} steps; at most {MAX_STEPS:,} are allowed (use fewer, "
        "longer steps, or cycles.tolerance to jump over cycles, or cycles.accelerate to let each "
        "computed cycle count for several)",
    )


def cycles_table(t, segments, tables=None):
    """The :class:`Cycles` of a ``[cycles]`` table (None if absent), for the load
    ``segments`` (their ``[[load]]`` tables for messages). :func:`check_cycles` then
    checks it against the rest of the scene."""
    if t is None:
        return None
    n_segments = len(segments)
    check_table(t, "cycles")
    keys = ("count", "first", "accelerate", "tolerance", "until", "steady_tolerance")
    check_keys(t, keys, "cycles")
    d = Cycles()
    count = integer(t.get("count", d.count), "cycles.count", low=1, high=MAX_CYCLES)
    first = integer(t.get("first", d.first), "cycles.first", low=1)
    if first > n_segments:
        raise InputError("cycles.first", first, f"must be a load segment, 1..{n_segments}")
    accelerate = number(
        t.get("accelerate", d.accelerate), "cycles.accelerate", low=1.0, high=MAX_ACCELERATE
    )
    tolerance = None
    if "tolerance" in t:
        tolerance = number(t["tolerance"], "cycles.tolerance", low=0.0, high=0.5, low_open=True)
        if "accelerate" in t:
            raise InputError(
                "cycles.accelerate",
                t["accelerate"],
                "cycles.tolerance chooses the jumps itself: give either accelerate (a fixed "
                "factor) or tolerance, not both",
            )
    until = choice(t.get("until", d.until), "cycles.until", UNTIL)
    steady = number(
        t.get("steady_tolerance", d.steady_tolerance),
        "cycles.steady_tolerance",
        low=0.0,
        high=1.0,
        low_open=True,
    )
    once = sum(segment.steps for segment in segments[: first - 1])
    repeated = sum(segment.steps for segment in segments[first - 1 :])
    if tolerance is None:  # the steps of the computed cycles are known in advance
        computed = math.ceil(count / accelerate)
        _check_total_steps(once + computed * repeated, segments, "cycles.count", count)
    if count > 1:  # the repeated block starts again after its last segment
        dim = len(segments[0].modes)
        tables = tables if tables is not None else [{} for _ in segments]
        wrap = f" (the last segment, before [cycles] repeats load[{first - 1}])"
        _check_mode_change(segments, tables, n_segments - 1, first - 1, dim, wrap)
    return Cycles(count, first, accelerate, tolerance, until, steady)


def check_cycles(cycles, solver_tolerance, wear_law, plane_velocity):
    """``[cycles]`` against the rest of the scene: a tolerance the Newton's can resolve,
    a steady state of something that wears, cycles that repeat."""
    if cycles is None:
        return
    if cycles.tolerance is not None:
        smallest = max(MIN_CYCLE_TOLERANCE, CYCLE_TOLERANCE_FACTOR * solver_tolerance)
        if cycles.tolerance < smallest:
            raise InputError(
                "cycles.tolerance",
                cycles.tolerance,
                f"must be at least {smallest:.3g} ({CYCLE_TOLERANCE_FACTOR:.0e} × "
                f"solver.tolerance = {solver_tolerance:.3g}, and {MIN_CYCLE_TOLERANCE:g}): "
                "the wear added per cycle is only known to the Newton's accuracy",
            )
        if wear_law is None:
            raise InputError(
                "cycles.tolerance",
                cycles.tolerance,
                "bounds the error of the wear: it needs [wear]",
            )
        if any(v != 0.0 for v in plane_velocity):
            raise InputError(
                "cycles.tolerance",
                cycles.tolerance,
                "jumps over cycles that repeat: a plane moving with plane.velocity makes every "
                "cycle different (slide the block with [[load]] displacements, or turn the "
                "counterface)",
            )
    if cycles.until == "steady" and wear_law is None:
        raise InputError(
            "cycles.until", "steady", "is the steady state of the wear: it needs a [wear] table"
        )


def _counterface(t, key, dim):
    """``((cx, cy, cz), turns)`` of a segment's ``counterface`` table (None if absent)."""
    if t is None:
        return None
    if dim != 3:
        raise InputError(
            key,
            Shown("{...}"),
            "turns the plane about its normal, which needs a 3D block (in 2D the plane has "
            "no axis to turn about)",
        )
    check_table(t, key)
    check_keys(t, ("center", "turns"), key)
    centre = vector(t.get("center", [0.0, 0.0, 0.0]), f"{key}.center", length=3, item=coordinate)
    if "turns" not in t:
        raise InputError(f"{key}.turns", MISSING, "required: the turns of the plane, not 0")
    turns = number(t["turns"], f"{key}.turns", low=-MAX_TURNS, high=MAX_TURNS)
    if turns == 0.0:
        raise InputError(f"{key}.turns", turns, "must not be 0 (a number of turns, ±)")
    return (tuple(centre), turns)


def _check_radius(centre, key):
    """An arc's centre within MAGNITUDE / 2 of the origin: the displacements along the arc
    reach twice its radius, and stay within the displacement bound (a centre of
    coordinates each within the bound, [1e30, 1e30], carried the block 1e30 away)."""
    distance = math.hypot(*centre)
    if distance > MAGNITUDE / 2:
        raise InputError(
            key,
            [float(c) for c in centre],
            f"is {distance:.3g} from the origin: at most {MAGNITUDE / 2:g} (the displacements "
            f"along the arc reach twice its radius, and at most {MAGNITUDE:g})",
        )


def _arc(t, key, modes):
    if t is None:
        return None
    check_table(t, key)
    check_keys(t, ("center", "turns"), key)
    d = _Arc()
    centre = vector(t.get("center", list(d.center)), f"{key}.center", length=2, item=coordinate)
    _check_radius(centre, f"{key}.center")
    turns = number(t.get("turns", d.turns), f"{key}.turns", low=-MAX_TURNS, high=MAX_TURNS)
    if modes[0] != DISPLACEMENT or modes[1] != DISPLACEMENT:
        raise InputError(
            key,
            Shown("{...}"),
            "needs components 0 and 1 in displacement mode (their values are then set by the arc)",
        )
    return (tuple(centre), turns)


def _segment(t, key, dim):
    check_keys(t, ("steps", "duration", DISPLACEMENT, FORCE, "arc", "counterface", "friction"), key)
    if "steps" not in t:
        raise InputError(f"{key}.steps", MISSING, "required: an integer >= 1")
    steps = integer(t["steps"], f"{key}.steps", low=1)
    duration = scale(t.get("duration", LoadSegment.duration), f"{key}.duration")
    free = [FREE] * dim
    disp = vector(t.get(DISPLACEMENT, free), f"{key}.displacement", length=dim, item=_load_value)
    force = vector(t.get(FORCE, free), f"{key}.force", length=dim, item=_load_value)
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
            modes.append(DISPLACEMENT)
            values.append(disp[c])
        elif force[c] is not None:
            modes.append(FORCE)
            values.append(force[c])
        else:
            modes.append(FREE)
            values.append(None)
    arc = _arc(t.get("arc"), f"{key}.arc", modes)
    counterface = _counterface(t.get("counterface"), f"{key}.counterface", dim)
    friction = t.get("friction", True)
    if not isinstance(friction, bool):
        raise InputError(
            f"{key}.friction", friction, "must be true or false (false: frictionless segment)"
        )
    return LoadSegment(
        steps=steps,
        modes=tuple(modes),
        values=tuple(values),
        duration=duration,
        arc=arc,
        counterface=counterface,
        friction=friction,
    )


def loads_to_dict(loads):
    """The ``load`` array of tables of :class:`LoadSegment` s."""
    tables = []
    for segment in loads:
        t = {"steps": segment.steps, "duration": segment.duration}
        for mode in (DISPLACEMENT, FORCE):
            if mode in segment.modes:
                t[str(mode)] = [
                    v if m == mode else str(FREE)
                    for m, v in zip(segment.modes, segment.values, strict=True)
                ]
        if segment.arc is not None:
            t["arc"] = {"center": list(segment.arc[0]), "turns": segment.arc[1]}
        if segment.counterface is not None:
            centre, turns = segment.counterface
            t["counterface"] = {"center": list(centre), "turns": turns}
        if not segment.friction:
            t["friction"] = False
        tables.append(t)
    return tables
