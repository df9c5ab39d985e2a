"""The ``[[load]]`` segments and the ``[cycles]`` table of a scene.

A segment gives each component of the loaded boundary a mode (a
:class:`fefric.fem.LoadMode`, the load modes the constrained system knows) and an end
value.
"""

from dataclasses import dataclass

from fefric.errors import InputError
from fefric.fem.constraints import LoadMode
from fefric.validate import (
    MAX_ACCELERATE,
    MAX_STEPS,
    MAX_TURNS,
    MISSING,
    Shown,
    check_keys,
    check_table,
    coordinate,
    integer,
    number,
    scale,
    vector,
)

__all__ = ["LoadSegment", "Cycles", "load_segments", "cycles_table", "loads_to_dict"]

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
    """

    steps: int
    modes: tuple[LoadMode, ...]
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
        "longer steps, or cycles.accelerate to let each computed cycle count for several)",
    )


def cycles_table(t, segments, tables=None):
    """The :class:`Cycles` of a ``[cycles]`` table (None if absent), for the load
    ``segments`` (their ``[[load]]`` tables for messages)."""
    if t is None:
        return None
    n_segments = len(segments)
    check_table(t, "cycles")
    check_keys(t, ("count", "first", "accelerate"), "cycles")
    d = Cycles()
    count = integer(t.get("count", d.count), "cycles.count", low=1, high=MAX_STEPS)
    first = integer(t.get("first", d.first), "cycles.first", low=1)
    if first > n_segments:
        raise InputError("cycles.first", first, f"must be a load segment, 1..{n_segments}")
    accelerate = number(
        t.get("accelerate", d.accelerate), "cycles.accelerate", low=1.0, high=MAX_ACCELERATE
    )
    once = sum(segment.steps for segment in segments[: first - 1])
    repeated = sum(segment.steps for segment in segments[first - 1 :])
    _check_total_steps(once + count * repeated, segments, "cycles.count", count)
    if count > 1:  # the repeated block starts again after its last segment
        dim = len(segments[0].modes)
        tables = tables if tables is not None else [{} for _ in segments]
        wrap = f" (the last segment, before [cycles] repeats load[{first - 1}])"
        _check_mode_change(segments, tables, n_segments - 1, first - 1, dim, wrap)
    return Cycles(count=count, first=first, accelerate=accelerate)


def _arc(t, key, modes):
    if t is None:
        return None
    check_table(t, key)
    check_keys(t, ("center", "turns"), key)
    d = _Arc()
    centre = vector(t.get("center", list(d.center)), f"{key}.center", length=2, item=coordinate)
    turns = number(t.get("turns", d.turns), f"{key}.turns", low=-MAX_TURNS, high=MAX_TURNS)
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
                t[str(mode)] = [
                    v if m == mode else str(FREE)
                    for m, v in zip(segment.modes, segment.values, strict=True)
                ]
        if segment.arc is not None:
            t["arc"] = {"center": list(segment.arc[0]), "turns": segment.arc[1]}
        tables.append(t)
    return tables
