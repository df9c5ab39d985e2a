"""The load schedule: piecewise-linear paths of the loaded boundary, in steps."""

from dataclasses import dataclass

import numpy as np

__all__ = ["Step", "schedule"]


@dataclass(frozen=True)
class Step:
    """One load step: its number (1-based), end time and the loaded boundary's values.

    ``values[c]`` is a displacement or a total force according to the component's mode
    (NaN for a free component).
    """

    number: int
    time: float
    values: np.ndarray
    segment: int


def schedule(loads, dim):
    """The steps of a list of load segments (``Scene.loads``).

    Each segment moves linearly from the previous segment's end values (zero at the
    start) to its own values in ``steps`` equal steps over ``duration``; a segment with
    ``cycles = c`` is run c times in a row (each from its start to its end values).

    >>> from types import SimpleNamespace as S
    >>> seg = S(steps=2, duration=1.0, values=(0.0, -0.1), cycles=1)
    >>> [(s.number, s.time, s.values.tolist()) for s in schedule([seg], 2)]
    [(1, 0.5, [0.0, -0.05]), (2, 1.0, [0.0, -0.1])]
    """
    steps, start, time = [], np.zeros(dim), 0.0
    for i, seg in enumerate(loads):
        end = np.array([np.nan if v is None else float(v) for v in seg.values])
        begin = np.where(np.isnan(end), np.nan, start)
        for _ in range(getattr(seg, "cycles", 1)):
            for k in range(1, seg.steps + 1):
                frac = k / seg.steps
                values = begin + frac * (end - begin)
                steps.append(Step(len(steps) + 1, time + frac * seg.duration, values, i))
            time += seg.duration
        start = np.where(np.isnan(end), 0.0, end)
    return steps
