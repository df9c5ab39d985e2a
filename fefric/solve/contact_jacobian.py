"""Solves with the Newton Jacobian J = A + P K_c Pᵀ, updating kept factorizations.

A is constant: the dense elastic Schur complement H on the contact DOFs (the condensed
path) or the sparse reduced stiffness K̄ (the sparse path),
:mod:`fefric.solve.jacobian_bases`. K_c, the contact tangent, is block diagonal (one
dim × dim block per contact node, on the rows P picks). From one Newton iteration to
the next only some rows of K_c change, and by how much says what the node did:

* a node that opens or closes changes all its rows, from or to zero;
* a node that starts or stops slipping changes its tangential rows by about the stick
  stiffness; its normal row, ε_N A n nᵀ, stays (exactly so in the axes of a plane normal
  to one of them: else its three global rows mix the normal and the tangential ones);
* a slipping node changes its tangential rows a little at every iteration (its slip
  direction and its distance from the limit surface move with the iterate).

So a factorization of J₀ = A + P K₀ Pᵀ is kept, across iterations and load steps. The
rows of J that have moved by more than :data:`ROW_CHANGE` of their node's stiffness are
put into it by a low-rank (Woodbury) update, :class:`fefric.solve.row_update.RowUpdate`
(exact; a row costs one solve the first time it joins), and the small moves of the
other rows are left to GMRES (:func:`fefric.solve.gmres.gmres`), right-preconditioned by
the updated factorization M: J M⁻¹ = I + P (K_c − K_M) Pᵀ M⁻¹, close to I. A solve with
a kept factorization is accepted when its residual, with J itself, is what a
backward-stable solve leaves (:meth:`ContactJacobian._accurate`).

Up to :data:`KEEP` factorizations are kept, and each solve takes the one that needs the
fewest flops to update: the contact states of a run recur (every load step starts from
all its closed nodes stuck; a reciprocating slide returns to the slip pattern of two
strokes before). J is factored afresh, at its own blocks, when the update would cost
more: when it alone would cost :data:`UPDATE_SHARE` of a factorization, or when what
the kept factorization has cost since it was made (its updates, Krylov iterations and
checks) would exceed one. Costs are counted in flops (the dense LU's (2/3) n³, PARDISO's
own count), a solve of one right-hand side weighted by :data:`MEMORY_BOUND`.
A new factorization replaces the kept one that served the fewest solves.
"""

import numpy as np
import scipy.linalg as sla

from .gmres import gmres
from .row_update import RowUpdate, capacitance_flops

__all__ = ["KEEP", "MEMORY_BOUND", "ROUNDING", "ROW_CHANGE", "UPDATE_SHARE", "ContactJacobian"]

#: a row whose change exceeds this fraction of its node's stiffness joins the update
ROW_CHANGE = 0.1
#: an update that alone costs this share of a factorization is not made
UPDATE_SHARE = 0.5
#: factorizations kept at once, at most (a dense one is n² doubles: as many as
#: ``jacobian_bases.dense_capacity`` lets the memory hold; one sparse one)
KEEP = 4
#: a solve of one right-hand side streams the factor from memory: it takes this many
#: times the time per flop of a factorization (many right-hand sides at once do not)
MEMORY_BOUND = 3.0
#: the relative residual of a backward-stable solve, per unit of ‖J‖ ‖x‖
ROUNDING = 1e-14


class _Kept:
    """One kept factorization: J₀ = A + P K₀ Pᵀ, its row update and what it has cost
    since it was made (in flops, as :meth:`ContactJacobian.solve` counts them)."""

    def __init__(self, base, blocks):
        factor = base.factor(blocks)
        self.update = RowUpdate(factor, base.index, base.n)
        self.factor_flops, solve = base.flops(factor)
        self.solve_flops = MEMORY_BOUND * solve
        self.column_flops = solve  # many right-hand sides at once run at full speed
        self.blocks = blocks.copy()
        self.diagonal_inverse = np.linalg.inv(base.diagonal + blocks)
        self.n, self.dim = base.n, base.dim
        self.spent = 0.0
        self.uses = 1  # the solves it served (its own first one included)

    def plan(self, blocks, row_change):
        """(change K_c − K₀, rows that changed, rows to add, their flops) for ``blocks``:
        the rows that changed by more than ``row_change`` of their node's stiffness in
        J₀, ‖(ΔK_i D_i⁻¹)_row‖ with D_i = A_ii + K₀_i (what a row does to the
        preconditioned J M⁻¹ = I + P ΔK Pᵀ M⁻¹, with M⁻¹ ≈ D⁻¹ on its node)."""
        change = blocks - self.blocks
        changed = np.any(change.reshape(-1, self.dim) != 0.0, axis=1)
        relative = np.linalg.norm(change @ self.diagonal_inverse, axis=2).ravel()
        big = changed & (relative > row_change)
        big[self.update.rows] = False
        new = np.flatnonzero(big)
        k = self.update.size + new.size
        cost = new.size * self.column_flops + capacitance_flops(k, self.dim)
        return change, changed, new, cost + self.apply_flops(k)

    def apply_flops(self, k):
        """Flops of one solve with the updated factorization (k rows)."""
        solves = 1.0 if self.update.full_columns else 2.0
        return solves * self.solve_flops + 2.0 * k * (self.dim + k + self.n)

    def affordable(self, flops):
        """Whether ``flops`` more keep what this factorization cost within a new one's."""
        return self.spent + flops <= self.factor_flops


class ContactJacobian:
    """``solve(blocks, r)``: J x = r with J = A + P blockdiag(blocks) Pᵀ, blocks (nc, dim, dim).

    Parameters
    ----------
    base : DenseBase or SparseBase (A, the contact rows and how to factor J)
    reuse : bool
        Keep and update the factorization of an earlier J (else factor every call: the
        reference of the full path).
    rtol : relative tolerance of the true residual of a solve with GMRES
    row_change : the fraction of a node's stiffness by which a row must change to join
        the update (default :data:`ROW_CHANGE`)
    keep : how many factorizations are kept (default :data:`KEEP`)

    ``stats`` counts ``factorizations``, ``solves``, ``krylov`` iterations and the
    ``rows`` put into updates.
    """

    def __init__(self, base, reuse=True, rtol=1e-12, row_change=None, keep=None):
        self.base = base
        self.reuse = reuse
        self.rtol = rtol
        self.row_change = ROW_CHANGE if row_change is None else row_change
        self.keep = KEEP if keep is None else keep
        self._kept = []  # the kept factorizations, the most recently used last
        self.stats = {"factorizations": 0, "solves": 0, "krylov": 0, "rows": 0}

    def warm_state(self):
        """The kept factorizations as arrays (``jacobian_blocks``: their K₀,
        ``jacobian_rows``: the rows of their updates, padded with −1,
        ``jacobian_spent``, ``jacobian_uses``), empty before the first solve; with
        :meth:`restore` a resumed run takes the same corrections as the uninterrupted
        one."""
        if not self.reuse or not self._kept:
            return {}
        rows = np.full((len(self._kept), max(k.update.size for k in self._kept)), -1)
        for i, kept in enumerate(self._kept):
            rows[i, : kept.update.size] = kept.update.rows
        return {
            "jacobian_blocks": np.stack([kept.blocks for kept in self._kept]),
            "jacobian_rows": rows,
            "jacobian_spent": np.array([kept.spent for kept in self._kept]),
            "jacobian_uses": np.array([kept.uses for kept in self._kept]),
        }

    def restore(self, state):
        """Factorize the J₀ of :meth:`warm_state` and update them by their rows (a
        checkpoint of an earlier version holds one J₀'s blocks and no rows)."""
        if "jacobian_blocks" not in state or not self.reuse:
            return
        blocks = np.asarray(state["jacobian_blocks"], dtype=float)
        if blocks.ndim == 3:
            blocks = blocks[None]
        count = blocks.shape[0]
        rows = state.get("jacobian_rows", np.full((count, 0), -1))
        spent = state.get("jacobian_spent", np.zeros(count))
        uses = state.get("jacobian_uses", np.ones(count, dtype=int))
        self._kept = []
        for i in range(count):
            kept = self._factor(blocks[i].copy())
            kept.update.extend(rows[i][rows[i] >= 0])
            kept.spent, kept.uses = float(spent[i]), int(uses[i])

    def _factor(self, blocks):
        capacity = self.keep if self.reuse else 1
        if len(self._kept) >= min(capacity, self.base.capacity):
            # the one that served the fewest solves (an iterate of a contact-set search,
            # seen once) goes first; of those, the oldest
            self._kept.pop(int(np.argmin([kept.uses for kept in self._kept])))
        self._kept.append(_Kept(self.base, blocks))
        self.stats["factorizations"] += 1
        return self._kept[-1]

    def _fresh(self, blocks, residual):
        return self._factor(blocks).update.solve(residual)

    def solve(self, blocks, residual, rtol=None):
        """x with ‖residual − J x‖ ≤ rtol ‖residual‖ (default ``self.rtol``), or exact."""
        self.stats["solves"] += 1
        if not self.reuse or not self._kept:
            return self._fresh(blocks, residual)
        plans = [kept.plan(blocks, self.row_change) for kept in self._kept]
        best = int(np.argmin([plan[3] for plan in plans]))
        kept, (change, changed, new, cost) = self._kept[best], plans[best]
        if not kept.affordable(cost) or cost > UPDATE_SHARE * kept.factor_flops:
            return self._fresh(blocks, residual)
        kept.uses += 1
        kept.spent += cost
        try:
            kept.update.extend(new)
            kept.update.set_rows(change)
        except sla.LinAlgError:  # a singular capacitance: J₀ is too far from J
            return self._fresh(blocks, residual)
        self.stats["rows"] += new.size
        rest = changed.copy()
        rest[kept.update.rows] = False
        rtol = self.rtol if rtol is None else rtol
        if rest.any():
            x = self._gmres(kept, change, rest, residual, rtol)
        else:
            x = kept.update.solve(residual)
        if x is None or not self._accurate(kept, blocks, residual, x, rtol):
            return self._fresh(blocks, residual)
        return x

    def _accurate(self, kept, blocks, residual, x, rtol):
        """‖r − J x‖ ≤ rtol ‖r‖ + ROUNDING ‖J‖ ‖x‖, with J itself: what a backward-stable
        solve leaves. An update that takes a stiff penalty out of J₀ (a node that opens or
        starts slipping at ε ≫ the block's stiffness) subtracts nearly equal numbers, and
        its solution is then only as good as that cancellation allows."""
        kept.spent += MEMORY_BOUND * self.base.product_flops
        sums = self.base.row_sums.copy()
        sums[self.base.index.ravel()] += np.abs(blocks).sum(axis=2).ravel()
        scale = np.max(sums)
        error = np.linalg.norm(residual - self.base.product(blocks, x))
        bound = rtol * np.linalg.norm(residual) + ROUNDING * scale * np.linalg.norm(x)
        return bool(error <= bound)

    def _gmres(self, kept, change, rest, b, rtol):
        """GMRES right-preconditioned by the updated factorization M, from x₀ = M⁻¹ b;
        J M⁻¹ v = v + E ΔK Eᵀ M⁻¹ v with ΔK the change of the ``rest`` rows (those M does
        not have). None when the kept factorization would cost more than a new one."""
        dim = self.base.dim
        rows = np.flatnonzero(rest)
        values = change.reshape(-1, dim)[rows]
        at = dim * (rows // dim)[:, None] + np.arange(dim)
        index = self.base.index.ravel()

        def delta(z):  # E ΔK Eᵀ z on the rest rows
            out = np.zeros_like(z)
            out[index[rows]] = np.einsum("kd,kd->k", values, z[index[at]])
            return out

        def charge(j):  # one iteration: a solve with M, the products, Gram–Schmidt
            cost = kept.apply_flops(kept.update.size) + 4.0 * MEMORY_BOUND * (j + 1) * b.size
            kept.spent += cost
            self.stats["krylov"] += 1
            return kept.affordable(0.0)

        return gmres(kept.update.solve, delta, b, rtol, charge)
