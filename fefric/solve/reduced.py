"""The iterate of the paths that solve with the whole reduced Jacobian: z, all reduced
DOFs (the sparse and full paths, ``fefric.solve.sparse``, and the iterative path,
``fefric.solve.iterative``, siblings that differ in how they solve J Δz = R)."""

import numpy as np
import scipy.sparse as sp

__all__ = ["ReducedIterate"]


class ReducedIterate:
    """The part of :class:`fefric.solve.paths.CorrectionPath` that the iterate z fixes:
    the start, the contact DOFs of z, the residual K̄ z − F̄ − P f_c and the result."""

    def __init__(self, stiffness, contact_index):
        self.stiffness = sp.csr_matrix(stiffness)
        self.contact_index = np.asarray(contact_index)
        self._load = None

    def begin(self, load, z0):
        """The start ``z0`` itself."""
        self._load = np.asarray(load, dtype=float)
        return np.array(z0, dtype=float, copy=True)

    def contact_displacement(self, x):
        return x[self.contact_index]

    def elastic_residual(self, x):
        return self.stiffness @ x - self._load

    def subtract_forces(self, elastic, forces):
        residual = elastic.copy()
        np.subtract.at(residual, self.contact_index.ravel(), forces.ravel())
        return residual

    @staticmethod
    def finish(x, forces, z0, interior=True):
        """The iterate is z itself."""
        return x

    def contact_compliance(self, blocks, forces):
        """(nc, dim, m): the contact DOFs' answer Pᵀ J⁻¹ P f to m sets of contact forces
        ``forces`` (nc, dim, m), by one correction each (to 1e-12)."""
        zeros = np.zeros(self.stiffness.shape[0])
        columns = [
            self.contact_displacement(
                self.correct(blocks, self.subtract_forces(zeros, -forces[..., k]), 1e-12)
            )
            for k in range(forces.shape[-1])
        ]
        return np.stack(columns, axis=-1)
