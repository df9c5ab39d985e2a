"""The load schedule: piecewise-linear (or circular) paths of the loaded boundary."""

from dataclasses import dataclass

import numpy as np

__all__ = ["Step", "schedule"]


@dataclass(frozen=True)
class Step:
    """One load step: its number (1-based), end time and the loaded boundary's values.

    ``values[c]`` is a displacement or a total force according to ``modes[c]`` (NaN for
    a free component); ``wear_factor`` is the number of physical cycles the step's wear
    stands for (cycle jumping), ``cycle`` its cycle (0 outside the repeated block).
    """

    number: int
    time: float
    values: np.ndarray
    modes: tuple
    segment: int
    cycle: int = 0
    wear_factor: float = 1.0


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


def schedule(loads, dim, cycles=None):
    """The steps of the load segments (``Scene.loads``) and the optional ``[cycles]``.

    Each segment moves from the previous segment's end values (zero at the start) to its
    own values in ``steps`` equal steps over ``duration`` (linearly, or along an arc).
    With ``cycles`` (a ``Scene.cycles``: ``count``, ``first``, ``accelerate``) the
    segments from ``first`` (1-based) to the last are repeated ``count`` times; each
    step's wear then stands for ``accelerate`` cycles.

    >>> from fefric.io.scene_loads import LoadSegment
    >>> press = LoadSegment(steps=2, modes=("displacement",) * 2, values=(0.0, -0.1))
    >>> [(s.number, s.time, s.values.tolist()) for s in schedule([press], 2)]
    [(1, 0.5, [0.0, -0.05]), (2, 1.0, [0.0, -0.1])]
    """
    first = 1 if cycles is None else cycles.first
    order = [(i, 0) for i in range(first - 1)]
    for c in range(1 if cycles is None else cycles.count):
        order += [(i, c + 1) for i in range(first - 1, len(loads))]
    steps, start, time = [], np.zeros(dim), 0.0
    for i, cycle in order:
        segment = loads[i]
        end = _end_values(segment)
        begin = np.where(np.isnan(end), np.nan, start)
        factor = cycles.accelerate if cycles is not None and cycle > 0 else 1.0
        for k in range(1, segment.steps + 1):
            frac = k / segment.steps
            steps.append(
                Step(
                    len(steps) + 1,
                    time + frac * segment.duration,
                    _segment_values(segment, begin, frac),
                    tuple(segment.modes),
                    i,
                    cycle,
                    factor,
                )
            )
        time += segment.duration
        start = np.where(np.isnan(end), 0.0, steps[-1].values)
    return steps
