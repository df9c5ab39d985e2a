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
    normal at the step's end (radians, cumulative); ``friction`` False: the step's contact
    is frictionless (its segment's ``friction = false``).
    """

    number: int
    time: float
    values: np.ndarray
    modes: tuple
    segment: int
    cycle: int = 0
    wear_factor: float = 1.0
    angle: float = 0.0
    friction: bool = True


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


def segment_steps(loads, order, dim, start=None):
    """The steps of the segments in ``order`` ((segment index, cycle) pairs), numbered from
    1, from time 0, the loaded boundary's values ``start`` (zero) and the counterface's
    angle 0 (a plan shifts them, and sets a step's ``cycle`` and ``wear_factor``).

    Each segment moves from the previous segment's end values to its own values in
    ``steps`` equal steps over ``duration`` (linearly, or along an arc), and turns the
    counterface by its ``counterface`` turns."""
    steps, time, angle = [], 0.0, 0.0
    start = np.zeros(dim) if start is None else np.asarray(start, dtype=float)
    for i, cycle in order:
        segment = loads[i]
        end = _end_values(segment)
        begin = np.where(np.isnan(end), np.nan, start)
        turns = 0.0 if segment.counterface is None else segment.counterface[1]
        for k in range(1, segment.steps + 1):
            frac = k / segment.steps
            steps.append(
                Step(
                    1 + len(steps),
                    time + frac * segment.duration,
                    _segment_values(segment, begin, frac),
                    tuple(segment.modes),
                    i,
                    cycle,
                    1.0,
                    angle + 2.0 * np.pi * turns * frac,
                    segment.friction,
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


def schedule(loads, dim):
    """The steps of the load segments (``Scene.loads``), one after the other (a scene with
    ``[cycles]`` has its steps from :class:`fefric.solve.cycle_plan.CyclePlan`).

    >>> from fefric.io.scene_loads import LoadSegment
    >>> press = LoadSegment(steps=2, modes=("displacement",) * 2, values=(0.0, -0.1))
    >>> [(s.number, s.time, s.values.tolist()) for s in schedule([press], 2)]
    [(1, 0.5, [0.0, -0.05]), (2, 1.0, [0.0, -0.1])]
    """
    return segment_steps(loads, [(i, 0) for i in range(len(loads))], dim)
