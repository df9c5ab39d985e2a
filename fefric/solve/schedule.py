"""The load schedule: piecewise-linear (or circular) paths of the loaded boundary."""

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["Step", "schedule", "segment_steps", "cycle_factor", "computed_cycle_factors"]


@dataclass(frozen=True)
class Step:
    """One load step: its number (1-based), end time and the loaded boundary's values.

    ``values[c]`` is a displacement or a total force according to ``modes[c]`` (NaN for
    a free component); ``wear_factor`` is the number of physical cycles the step's wear
    stands for (a fixed cycle factor), ``cycle`` its computed cycle (0 outside the
    repeated block, then 1, 2, ...), ``angle`` the counterface's angle about the plane
    normal at the step's end (radians, cumulative).
    """

    number: int
    time: float
    values: np.ndarray
    modes: tuple
    segment: int
    cycle: int = 0
    wear_factor: float = 1.0
    angle: float = 0.0


def _end_values(segment):
    """A segment's end values, NaN for its free components."""
    return np.array([np.nan if v is None else float(v) for v in segment.values])


def _segment_values(segment, begin, frac):
    end = _end_values(segment)
    values = begin + frac * (end - begin)
    arc = segment.arc
    if arc is not None:  # components 0 and 1 turn about the centre from their start
        centre = np.asarray(arc[0], dtype=float)
        radius_vector = begin[:2] - centre
        angle = 2.0 * np.pi * arc[1] * frac
        c, s = np.cos(angle), np.sin(angle)
        rotated = np.array(
            [
                c * radius_vector[0] - s * radius_vector[1],
                s * radius_vector[0] + c * radius_vector[1],
            ]
        )
        values[:2] = centre + rotated
    return values


def segment_steps(loads, order, dim, factors=None, first_number=1, time=0.0, start=None, angle=0.0):
    """The steps of the segments in ``order`` ((segment index, cycle) pairs), numbered from
    ``first_number``, from ``time``, the loaded boundary's values ``start`` (zero) and the
    counterface ``angle``; ``factors`` maps a cycle to its wear factor (default 1).

    Each segment moves from the previous segment's end values to its own values in
    ``steps`` equal steps over ``duration`` (linearly, or along an arc), and turns the
    counterface by its ``counterface`` turns."""
    steps = []
    start = np.zeros(dim) if start is None else np.asarray(start, dtype=float)
    for i, cycle in order:
        segment = loads[i]
        end = _end_values(segment)
        begin = np.where(np.isnan(end), np.nan, start)
        factor = 1.0 if factors is None else factors.get(cycle, 1.0)
        turns = 0.0 if segment.counterface is None else segment.counterface[1]
        for k in range(1, segment.steps + 1):
            frac = k / segment.steps
            steps.append(
                Step(
                    first_number + len(steps),
                    time + frac * segment.duration,
                    _segment_values(segment, begin, frac),
                    tuple(segment.modes),
                    i,
                    cycle,
                    factor,
                    angle + 2.0 * np.pi * turns * frac,
                )
            )
        time += segment.duration
        angle += 2.0 * np.pi * turns
        start = np.where(np.isnan(end), 0.0, steps[-1].values)
    return steps


def cycle_factor(cycles, computed):
    """The cycles the wear of computed cycle ``computed`` (from 1) stands for with a fixed
    factor k: k, and for the last of the ⌈count / k⌉ what is left of ``count``."""
    k = cycles.accelerate
    last = math.ceil(cycles.count / k)
    return cycles.count - k * (last - 1) if computed == last else k


def computed_cycle_factors(cycles):
    """{computed cycle: :func:`cycle_factor`} of a fixed factor k, for the ⌈count / k⌉
    computed cycles."""
    last = math.ceil(cycles.count / cycles.accelerate)
    return {c: cycle_factor(cycles, c) for c in range(1, last + 1)}


def schedule(loads, dim, cycles=None):
    """The steps of the load segments (``Scene.loads``) and the optional ``[cycles]`` with
    a fixed cycle factor.

    With ``cycles`` (a ``Scene.cycles``: ``count``, ``first``, ``accelerate``) the
    segments from ``first`` (1-based) to the last form a cycle, computed ⌈count /
    accelerate⌉ times; each computed cycle's wear stands for ``accelerate`` cycles (the
    last for what is left of ``count``).

    >>> from fefric.io.scene_loads import LoadSegment
    >>> press = LoadSegment(steps=2, modes=("displacement",) * 2, values=(0.0, -0.1))
    >>> [(s.number, s.time, s.values.tolist()) for s in schedule([press], 2)]
    [(1, 0.5, [0.0, -0.05]), (2, 1.0, [0.0, -0.1])]
    """
    first = 1 if cycles is None else cycles.first
    order = [(i, 0) for i in range(first - 1)]
    factors = None
    if cycles is not None:
        factors = computed_cycle_factors(cycles)
        for c in sorted(factors):
            order += [(i, c) for i in range(first - 1, len(loads))]
    else:
        order += [(i, 0) for i in range(len(loads))]
    return segment_steps(loads, order, dim, factors)
