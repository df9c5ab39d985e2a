"""The statistics of a correction path's linear algebra: one type for every path."""

from dataclasses import dataclass, field

__all__ = ["PathStatistics"]


@dataclass
class PathStatistics:
    """What a path's linear algebra did, the same for every path.

    seconds : phase → seconds spent (e.g. ``factor``, ``backsubstitution``, ``jacobian``:
        all the corrections; ``amg_setup``, ``krylov``), setup included
    factorizations : of J (or of its preconditioner: an AMG hierarchy)
    solves : corrections solved; krylov_iterations : their Krylov iterations
    """

    seconds: dict = field(default_factory=dict)
    factorizations: int = 0
    solves: int = 0
    krylov_iterations: int = 0

    def __add__(self, other):
        seconds = dict(self.seconds)
        for phase, value in other.seconds.items():
            seconds[phase] = seconds.get(phase, 0.0) + value
        return PathStatistics(
            seconds,
            self.factorizations + other.factorizations,
            self.solves + other.solves,
            self.krylov_iterations + other.krylov_iterations,
        )
