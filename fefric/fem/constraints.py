r"""Load modes of the loaded boundary and the reduced (constrained) linear system.

Per component ``c`` the loaded boundary is in one of three modes (:class:`LoadMode`):

``"displacement"``
    every loaded node has :math:`u_c = U_c(t)` (prescribed);
``"force"``
    the loaded nodes' :math:`u_c` are tied to one master unknown (the boundary moves
    rigidly in ``c``) on which a prescribed total force :math:`F_c` acts (a dead load);
``"free"``
    no condition (zero traction).

The full displacement is :math:`u = T z + u_p` with ``z`` the unknowns (free DOFs in
increasing order, then one master per ``"force"`` component) and :math:`u_p` the
prescribed values. The reduced system is :math:`\bar K z = \bar F` with
:math:`\bar K = T^T K T` and :math:`\bar F = T^T(f - K u_p) + F_{master}`.
"""

from enum import StrEnum

import numpy as np
import scipy.sparse as sp

__all__ = ["LoadMode", "MODES", "ConstrainedSystem"]


class LoadMode(StrEnum):
    """The mode of one component of the loaded boundary (equal to its name as a string,
    as the scene file writes it)."""

    DISPLACEMENT = "displacement"
    FORCE = "force"
    FREE = "free"

    def __repr__(self):
        return repr(self.value)  # shown as the scene file writes it


#: the load modes, in the order the scene file documents them
MODES = tuple(LoadMode)


def _held_and_tied(n, loaded, modes, fixed_dofs):
    """(prescribed, tied): masks of the full DOFs held at a value (fixed, or loaded in a
    ``"displacement"`` component) and tied to a master (loaded in a ``"force"`` one)."""
    prescribed = np.zeros(n, dtype=bool)
    if fixed_dofs is not None:
        prescribed[np.asarray(fixed_dofs, dtype=np.int64)] = True
    tied = np.zeros(n, dtype=bool)
    for c, mode in enumerate(modes):
        if mode is LoadMode.DISPLACEMENT:
            prescribed[loaded[:, c]] = True
        elif mode is LoadMode.FORCE:
            tied[loaded[:, c]] = True
    if np.any(prescribed & tied):
        raise ValueError("fixed_dofs overlap the loaded DOFs of a 'force' component")
    return prescribed, tied


def _reduced_numbering(n, free_dofs, loaded, modes):
    """(z index of each full DOF, -1 where prescribed; {component: its master's z index}):
    the free DOFs in increasing order, then one master per ``"force"`` component."""
    nfree = len(free_dofs)
    master_index = {}
    z_of = np.full(n, -1, dtype=np.int64)
    z_of[free_dofs] = np.arange(nfree)
    for c, mode in enumerate(modes):
        if mode is LoadMode.FORCE:
            master_index[c] = nfree + len(master_index)
            z_of[loaded[:, c]] = master_index[c]
    return z_of, master_index


class ConstrainedSystem:
    """The stiffness ``K`` reduced by the loaded boundary's load modes.

    Parameters
    ----------
    K : sparse matrix (n, n)
        Full stiffness, ``dof = dim * node + component``.
    dim : int
        Space dimension.
    loaded_nodes : array of int
        Nodes of the loaded boundary.
    modes : sequence of LoadMode (or their names)
        One mode per component.
    fixed_dofs : array of int, optional
        Further full DOFs held at zero (not on loaded ``"displacement"`` components).

    Examples
    --------
    A two-node bar (one 1D-like spring per component), node 1 loaded:

    >>> K = sp.csr_matrix(np.kron([[1.0, -1.0], [-1.0, 1.0]], np.eye(2)))
    >>> cs = ConstrainedSystem(K, 2, [1], ["force", "displacement"], fixed_dofs=[0, 1])
    >>> cs.nz, cs.reduced_stiffness.toarray().tolist()
    (1, [[1.0]])
    >>> z = np.linalg.solve(cs.reduced_stiffness.toarray(), cs.reduced_load([0, 0.5], [2.0, 0]))
    >>> cs.expand(z, [0.0, 0.5]).tolist(), cs.loaded_reaction(cs.expand(z, [0, 0.5])).tolist()
    ([0.0, 0.0, 2.0, 0.5], [2.0, 0.5])
    """

    def __init__(self, K, dim, loaded_nodes, modes, fixed_dofs=None):
        if len(modes) != dim or any(m not in MODES for m in modes):
            names = [str(m) for m in MODES]
            raise ValueError(f"modes must be {dim} of {names}, got {list(modes)}")
        modes = [LoadMode(m) for m in modes]
        self.K, self.dim, self.modes = sp.csr_matrix(K), dim, modes
        self.n = self.K.shape[0]
        self.loaded_nodes = np.unique(np.asarray(loaded_nodes, dtype=np.int64))
        loaded = dim * self.loaded_nodes[:, None] + np.arange(dim)  # (nloaded, dim)
        self.loaded_dofs = loaded
        prescribed, tied = _held_and_tied(self.n, loaded, modes, fixed_dofs)
        self.prescribed_dofs = np.flatnonzero(prescribed)
        self.free_dofs = np.flatnonzero(~prescribed & ~tied)
        z_of, self.master_index = _reduced_numbering(self.n, self.free_dofs, loaded, modes)
        self._z_of = z_of
        self.nz = len(self.free_dofs) + len(self.master_index)
        rows = np.flatnonzero(z_of >= 0)
        self.T = sp.csr_matrix((np.ones(len(rows)), (rows, z_of[rows])), shape=(self.n, self.nz))
        self._reduced = self._units = None  # computed once, when first asked for
        self._displaced = np.array([mode is LoadMode.DISPLACEMENT for mode in modes])

    def reduce(self, A):
        """:math:`T^T A T` of any (n, n) sparse matrix, as CSR (:func:`_reduced`)."""
        return _reduced(sp.csr_matrix(A), self.free_dofs, self.T[:, len(self.free_dofs) :])

    @property
    def reduced_stiffness(self):
        r""":math:`\bar K = T^T K T` (CSR, symmetric when K is); computed once."""
        if self._reduced is None:
            self._reduced = self.reduce(self.K)
        return self._reduced

    def _unit_responses(self):
        """(n, dim): K u_p(e_c), column c for a unit value of component c (zero unless
        it is prescribed); computed once, so a load costs O(n) instead of a product with K."""
        if self._units is None:
            units = np.zeros((self.n, self.dim))
            for c in np.flatnonzero(self._displaced):
                units[:, c] = self.K @ self.prescribed_displacement(np.eye(self.dim)[c])
            self._units = units
        return self._units

    def prescribed_displacement(self, prescribed_values):
        """:math:`u_p`: the ``"displacement"`` components' values on the loaded nodes."""
        values = np.asarray(prescribed_values, dtype=float).reshape(self.dim)
        u = np.zeros(self.n)
        for c, mode in enumerate(self.modes):
            if mode is LoadMode.DISPLACEMENT:
                u[self.loaded_dofs[:, c]] = values[c]
        return u

    def expand(self, z, prescribed_values):
        """Full displacement :math:`u = T z + u_p` (``z`` may be (nz,) or (nz, k))."""
        up = self.prescribed_displacement(prescribed_values)
        u = self.T @ z
        return u + (up if u.ndim == 1 else up[:, None])

    def reduced_load(self, prescribed_values, forces=None, external=None):
        r"""Right-hand side :math:`\bar F = T^T(f - K u_p) + F_{master}`.

        Parameters
        ----------
        prescribed_values : (dim,) array
            :math:`U_c` (used for ``"displacement"`` components only).
        forces : (dim,) array, optional
            Total forces :math:`F_c` (used for ``"force"`` components only).
        external : (n,) array, optional
            Further full nodal forces ``f``.
        """
        values = np.asarray(prescribed_values, dtype=float).reshape(self.dim)
        values = np.where(self._displaced, values, 0.0)  # "force"/"free" values unused
        f = -(self._unit_responses() @ values)  # K u_p = Σ_c U_c K u_p(e_c)
        if external is not None:
            f = f + external
        rhs = self.T.T @ f
        if forces is not None:
            forces = np.asarray(forces, dtype=float).reshape(self.dim)
            for c, i in self.master_index.items():
                rhs[i] += forces[c]
        return rhs

    def restrict(self, u):
        """Reduced unknowns z of a full displacement u (the inverse of :meth:`expand` on
        displacements that satisfy the ties); used when the load modes change.
        """
        z = np.zeros(self.nz)
        mapped = self._z_of >= 0
        z[self._z_of[mapped]] = np.asarray(u, dtype=float)[mapped]
        return z

    def reduced_index(self, dofs):
        """z-index of full DOFs (a ``"force"`` DOF maps to its master).

        Raises
        ------
        ValueError
            If a DOF is prescribed.
        """
        z = self._z_of[np.asarray(dofs, dtype=np.int64)]
        if np.any(z < 0):
            bad = np.asarray(dofs)[z < 0]
            raise ValueError(f"DOFs {bad[:10].tolist()} are prescribed, not unknowns")
        return z

    def loaded_reaction(self, u):
        """Resultant (dim,) of the internal forces ``K u`` at the loaded nodes.

        This is the total force the loaded boundary exerts on the block.
        """
        return (self.K @ u)[self.loaded_dofs].sum(axis=0)

    def master_displacement(self, z):
        """Rigid displacement (dim,) of the loaded boundary in ``"force"`` components.

        Other components are NaN.
        """
        out = np.full(self.dim, np.nan)
        for c, i in self.master_index.items():
            out[c] = z[i]
        return out


def _reduced(A, free_dofs, masters):
    """:math:`T^T A T` without the product: the rows and columns of the free DOFs taken
    (T's identity part), each master's as the sums over its tied DOFs (``masters``, the
    (n, masters) part of T: 1 on the tied DOFs); a selection is cheaper than two sparse
    products with T."""
    rows = A[free_dofs]
    free = rows[:, free_dofs]
    if masters.shape[1] == 0:
        return free.tocsr()
    tied = masters.T @ A  # the masters' rows
    corner = tied @ masters
    return sp.bmat([[free, rows @ masters], [tied[:, free_dofs], corner]], format="csr")
