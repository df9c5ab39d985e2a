"""The rigid plane: a point, a unit normal into the block, an optional velocity."""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["RigidPlane", "tangent_basis"]


def tangent_basis(normal):
    """Rows (t1[, t2]) of the plane's tangent basis (DESIGN.md, conventions).

    t1 is the global x-axis projected onto the plane (the y-axis if x is normal to it,
    to 1e-8), t2 = n × t1 in 3D. The projection is taken twice: near the axis it is the
    difference of two nearly equal vectors, and once leaves t1·n at rounding / |t1|.

    >>> tangent_basis(np.array([0.0, 0.0, 1.0]))
    array([[1., 0., 0.],
           [0., 1., 0.]])
    >>> tangent_basis(np.array([1.0, 0.0]))
    array([[0., 1.]])
    """
    n = np.asarray(normal, dtype=float)
    dim = n.size
    for axis in range(dim):
        e = np.zeros(dim)
        e[axis] = 1.0
        t1 = e - (e @ n) * n
        if np.linalg.norm(t1) > 1e-8:
            t1 /= np.linalg.norm(t1)
            t1 -= (t1 @ n) * n
            t1 /= np.linalg.norm(t1)
            break
    if dim == 2:
        return t1[None, :]
    return np.stack([t1, np.cross(n, t1)])


@dataclass(frozen=True)
class RigidPlane:
    """A rigid plane through ``point`` with unit ``normal`` (into the block), moving with
    ``velocity`` (tangential). Local coordinates of a point x at time t are
    (R_T (x − P(t)), n·(x − P(t))), P(t) = point + velocity t.
    """

    point: np.ndarray
    normal: np.ndarray
    velocity: np.ndarray

    @classmethod
    def from_arrays(cls, point, normal, velocity=None):
        """A plane from array-likes; ``normal`` of any length is normalised (a scene's
        plane is normalised by the scene check and built directly)."""
        normal = np.asarray(normal, dtype=float)
        normal = normal / np.linalg.norm(normal)
        point = np.asarray(point, dtype=float)
        velocity = np.zeros_like(point) if velocity is None else np.asarray(velocity, float)
        return cls(point, normal, velocity)

    @property
    def dim(self):
        return self.normal.size

    @cached_property
    def tangents(self):
        """(dim − 1, dim): rows t1[, t2] (computed once: every contact evaluation uses it)."""
        basis = tangent_basis(self.normal)
        basis.flags.writeable = False
        return basis

    def origin(self, time):
        return self.point + self.velocity * time

    def gap(self, x, time):
        """Normal gap n·(x − P(t)) of points x (…, dim); negative = penetration."""
        return (np.asarray(x) - self.origin(time)) @ self.normal

    def tangential_position(self, x, time):
        """Tangential coordinates R_T (x − P(t)), shape (…, dim − 1)."""
        return (np.asarray(x) - self.origin(time)) @ self.tangents.T
