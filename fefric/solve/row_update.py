r"""A kept factorization of J₀ updated by the rows of J that changed (Woodbury).

J = J₀ + U V with U = E_R, the unit vectors of the contact DOFs R whose rows changed,
and V the changed rows themselves, V = E_Rᵀ P (K_c − K₀) Pᵀ (each row has the dim
entries of its node's block). Then

.. math::
    J^{-1} r = y - W z, \qquad y = J_0^{-1} r, \qquad W = J_0^{-1} E_R, \qquad
    (I + V W)\, z = V y,

exact to rounding. W depends only on R, not on the values of the rows: a row that joins
R costs one solve with J₀ (its column of W, computed once), and each later J with the
same R costs the dense LU of the k × k capacitance I + V W. Only the contact rows of
W are kept when J₀ is sparse (:attr:`full_columns` False); then x = J₀⁻¹ (r − E_R z), a
second solve instead of the product with W (n × k would not fit at 10⁶ DOFs).
"""

import numpy as np
import scipy.linalg as sla

__all__ = ["RowUpdate", "capacitance_flops"]

#: columns of W solved at once on a sparse J₀ (the dense n × chunk right-hand sides)
_CHUNK = 256


class RowUpdate:
    """J₀'s factorization and the rows ``rows`` of J that differ from J₀'s.

    Parameters
    ----------
    factor : the factorization of J₀ (``solve(b)``, b of shape (n,) or (n, m))
    index : (nc, dim) the contact DOFs in J's numbering, node-major
    n : the order of J
    """

    def __init__(self, factor, index, n):
        self.factor = factor
        self.index = np.asarray(index)
        self.n = n
        self.full_columns = self.index.size == n  # J is the dense contact Jacobian
        self.rows = np.zeros(0, dtype=np.int64)  # positions in index.ravel()
        self.columns = np.zeros((self.index.size, 0))  # the contact rows of W
        self._capacitance = None  # (LU of I + V W, V) at the current rows' values

    @property
    def size(self):
        return self.rows.size

    def extend(self, rows):
        """Add the contact rows ``rows`` (positions in ``index.ravel()``) to R."""
        rows = np.asarray(rows, dtype=np.int64)
        if rows.size == 0:
            return
        dofs = self.index.ravel()[rows]
        parts = []
        for start in range(0, rows.size, _CHUNK):
            part = dofs[start : start + _CHUNK]
            unit = np.zeros((self.n, part.size), order="F")
            unit[part, np.arange(part.size)] = 1.0
            solved = self.factor.solve(unit)
            parts.append(solved if self.full_columns else solved[self.index.ravel()])
        self.columns = np.concatenate([self.columns, *parts], axis=1)
        self.rows = np.concatenate([self.rows, rows])

    def set_rows(self, change):
        """The values of the rows of R: ``change`` (nc, dim, dim) = K_c − K₀; factors the
        capacitance I + V W."""
        if self.rows.size == 0:
            self._capacitance = None
            return
        dim = self.index.shape[1]
        node = self.rows // dim
        values = change.reshape(-1, dim)[self.rows]  # (k, dim): V's entries
        at = dim * node[:, None] + np.arange(dim)  # their contact positions
        capacitance = np.eye(self.rows.size)
        for d in range(dim):
            capacitance += values[:, d, None] * self.columns[at[:, d]]
        lu = sla.lu_factor(capacitance, overwrite_a=True, check_finite=False)
        if not np.all(np.isfinite(np.diagonal(lu[0]))):
            raise sla.LinAlgError("non-finite pivot in the row update")
        self._capacitance = (lu, values, at)

    def solve(self, r):
        """J⁻¹ r at the row values of :meth:`set_rows` (J₀⁻¹ r without rows)."""
        y = self.factor.solve(r)
        if self._capacitance is None:
            return y
        lu, values, at = self._capacitance
        contact = y if self.full_columns else y[self.index.ravel()]
        z = sla.lu_solve(lu, np.einsum("kd,kd->k", values, contact[at]), check_finite=False)
        if self.full_columns:
            return y - self.columns @ z
        rhs = np.array(r, dtype=float)
        rhs[self.index.ravel()[self.rows]] -= z
        return self.factor.solve(rhs)


def capacitance_flops(k, dim):
    """Flops of forming (k × k, dim terms per entry) and factoring the capacitance I + V W."""
    return 2.0 * dim * k * k + 2.0 * k**3 / 3.0
