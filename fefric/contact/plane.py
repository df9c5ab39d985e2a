"""The rigid plane: a point, a unit normal into the block, an optional velocity, and the
axis its counterface turns about (a pin-on-disc's disc).

The plane's own frame (the counterface's) moves with it: it translates with ``velocity``
and turns by an angle φ about the axis through ``center`` along the normal. The friction
and wear laws' axes are the rows of :meth:`RigidPlane.tangents_at` (φ), and a point's
tangential coordinates are those of the counterface's material point under it, so that
a slip is always relative to the counterface and in its axes.
"""

from dataclasses import dataclass
from functools import cached_property

import numpy as np

__all__ = ["RigidPlane", "tangent_basis"]


def tangent_basis(normal):
    """Rows (t1[, t2]) of the plane's tangent basis (docs/CONVENTIONS.md).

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
    ``velocity`` (tangential) and turned by φ about the axis through ``center`` along the
    normal (default: through ``point``). Local coordinates of a point x at time t and
    angle φ are (R_T(φ) (x − C(t)) + R_T (C − P), n·(x − P(t))), P(t) = point + velocity t,
    C(t) = center + velocity t; at φ = 0 they are (R_T (x − P(t)), n·(x − P(t))).
    """

    point: np.ndarray
    normal: np.ndarray
    velocity: np.ndarray
    center: np.ndarray | None = None

    @classmethod
    def from_arrays(cls, point, normal, velocity=None, center=None):
        """A plane from array-likes; ``normal`` of any length is normalised (a scene's
        plane is normalised by the scene check and built directly)."""
        normal = np.asarray(normal, dtype=float)
        normal = normal / np.linalg.norm(normal)
        point = np.asarray(point, dtype=float)
        velocity = np.zeros_like(point) if velocity is None else np.asarray(velocity, float)
        center = None if center is None else np.asarray(center, dtype=float)
        return cls(point, normal, velocity, center)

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

    @property
    def axis_point(self):
        """The point the counterface turns about (at time 0)."""
        return self.point if self.center is None else self.center

    def tangents_at(self, angle):
        """(dim − 1, dim): the counterface's axes turned by ``angle`` about the normal,
        t1(φ) = cos φ t1 + sin φ t2, t2(φ) = −sin φ t1 + cos φ t2 (``tangents`` at 0)."""
        if angle == 0.0:
            return self.tangents
        c, s = np.cos(angle), np.sin(angle)
        return np.array([[c, s], [-s, c]]) @ self.tangents

    def gap(self, x, time):
        """Normal gap n·(x − P(t)) of points x (…, dim); negative = penetration (a turn
        about the normal moves no point off the plane)."""
        return (np.asarray(x) - self.origin(time)) @ self.normal

    def tangential_position(self, x, time, angle=0.0):
        """Tangential coordinates of points x (…, dim) in the counterface's frame at
        (time, angle), shape (…, dim − 1) (see the class docstring)."""
        x = np.asarray(x)
        if angle == 0.0:
            return (x - self.origin(time)) @ self.tangents.T
        axis = self.axis_point + self.velocity * time
        offset = (self.axis_point - self.point) @ self.tangents.T
        return (x - axis) @ self.tangents_at(angle).T + offset

    def global_position(self, local, time, angle=0.0):
        """The points (…, dim) on the plane with tangential coordinates ``local``
        (…, dim − 1) at (time, angle): the inverse of :meth:`tangential_position`."""
        local = np.asarray(local, dtype=float)
        if angle == 0.0:
            return self.origin(time) + local @ self.tangents
        axis = self.axis_point + self.velocity * time
        offset = (self.axis_point - self.point) @ self.tangents.T
        in_plane = axis - ((axis - self.origin(time)) @ self.normal) * self.normal
        return in_plane + (local - offset) @ self.tangents_at(angle)
