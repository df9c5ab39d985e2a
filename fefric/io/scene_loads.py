"""The ``[[load]]`` segments and the ``[cycles]`` table of a scene.

A segment gives each component of the loaded boundary a mode (one of
:data:`fefric.fem.MODES`, the load modes the constrained system knows) and an end value.
"""

from dataclasses import dataclass

from fefric.errors import InputError
from fefric.fem.constraints import MODES
from fefric.validate import (
    MISSING,
    Shown,
    check_keys,
    check_table,
    integer,
    number,
    positive,
    vector,
)

__all__ = ["LoadSegment", "Cycles", "load_segments", "cycles_table", "loads_to_dict"]

DISPLACEMENT, FORCE, FREE = MODES

#: Mode changes allowed from one load segment to the next (besides keeping the mode):
#: a prescribed displacement may be released.
_MODE_CHANGES = {(DISPLACEMENT, FREE)}


@dataclass(frozen=True)
class LoadSegment:
    """One ``[[load]]`` table: values at its end, reached linearly in ``steps`` steps
    over ``duration``.

    ``modes[c]`` is one of :data:`fefric.fem.MODES` for component c of the loaded
    boundary (global axes); ``values[c]`` the end value (None when free).
    ``arc = ((cx, cy), turns)``: components 0, 1 turn about the centre.
    """

    steps: int
    modes: tuple[str, ...]
    values: tuple[float | None, ...]
    duration: float = 1.0
    arc: tuple | None = None


@dataclass(frozen=True)
class Cycles:
    """``[cycles]``: the segments ``first``..last (1-based) repeated ``count`` times; the
    wear of each computed cycle stands for ``accelerate`` cycles (cycle jumping)."""

    count: int = 1
    first: int = 1
    accelerate: float = 1.0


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
    return number(v, key)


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
        for c in range(dim):
            before, now = segments[i - 1].modes[c], segments[i].modes[c]
            if now != before and (before, now) not in _MODE_CHANGES:
                key = f"load[{i}].{FORCE if now == FREE else now}[{c}]"
                shown = value[i].get(now, [FREE] * dim)[c] if now != FREE else FREE
                raise InputError(
                    key,
                    shown,
                    f"component {c} is in {before} mode in "
                    f"load[{i - 1}]; a component's mode must stay the same across "
                    "load segments (only a displacement may become 'free')",
                )
    return tuple(segments)


def cycles_table(t, n_segments):
    """The :class:`Cycles` of a ``[cycles]`` table (None if absent)."""
    if t is None:
        return None
    check_table(t, "cycles")
    check_keys(t, ("count", "first", "accelerate"), "cycles")
    d = Cycles()
    count = integer(t.get("count", d.count), "cycles.count", low=1)
    first = integer(t.get("first", d.first), "cycles.first", low=1)
    if first > n_segments:
        raise InputError("cycles.first", first, f"must be a load segment, 1..{n_segments}")
    accelerate = number(t.get("accelerate", d.accelerate), "cycles.accelerate")
    if not accelerate >= 1.0:
        raise InputError("cycles.accelerate", accelerate, "must be >= 1")
    return Cycles(count=count, first=first, accelerate=accelerate)


def _arc(t, key, modes):
    if t is None:
        return None
    check_table(t, key)
    check_keys(t, ("center", "turns"), key)
    d = _Arc()
    centre = vector(t.get("center", list(d.center)), f"{key}.center", length=2)
    turns = number(t.get("turns", d.turns), f"{key}.turns")
    if modes[0] != DISPLACEMENT or modes[1] != DISPLACEMENT:
        raise InputError(
            key,
            Shown("{...}"),
            "needs components 0 and 1 in displacement mode (their values are then set by the arc)",
        )
    return (tuple(centre), turns)


def _segment(t, key, dim):
    check_keys(t, ("steps", "duration", DISPLACEMENT, FORCE, "arc"), key)
    if "steps" not in t:
        raise InputError(f"{key}.steps", MISSING, "required: an integer >= 1")
    steps = integer(t["steps"], f"{key}.steps", low=1)
    duration = positive(t.get("duration", LoadSegment.duration), f"{key}.duration")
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
    return LoadSegment(
        steps=steps, modes=tuple(modes), values=tuple(values), duration=duration, arc=arc
    )


def loads_to_dict(loads):
    """The ``load`` array of tables of :class:`LoadSegment` s."""
    tables = []
    for segment in loads:
        t = {"steps": segment.steps, "duration": segment.duration}
        for mode in (DISPLACEMENT, FORCE):
            if mode in segment.modes:
                t[mode] = [
                    v if m == mode else FREE
                    for m, v in zip(segment.modes, segment.values, strict=True)
                ]
        if segment.arc is not None:
            t["arc"] = {"center": list(segment.arc[0]), "turns": segment.arc[1]}
        tables.append(t)
    return tables
