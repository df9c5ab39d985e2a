"""Setup cost of the condensed Newton path on the 3D block, in factorizations, one run.

The matrix is the condensed path's K_reg = K̄ + springs on the contact DOFs (built as in
``_common.condensed_matrix``). Timed, best of ``--repeat``:

* ``factorize``: one factorization of K_reg by the backend (the unit of the budgets);
* ``schur_factorization``: the factor and the dense Schur complement on the contact DOFs
  from one factorization (PARDISO: one session, ``iparm[35] = 2``; SuperLU: the contact
  DOFs ordered last, C from the trailing block of U);
* ``schur_by_backsubstitution`` (``--superlu``): C from one back-substitution per
  contact DOF, the route schur_factorization avoids;
* a back-substitution per right-hand side (10 at once) with each factor;

and the stiffness assembly. Checks that the routes give the same C and solves.
``--orderings`` also times :class:`SuperLUSchurFactor` with other interior orderings.

    .venv/bin/python benchmarks/setup_cost.py [--cells 20,20,10] [--superlu] [--orderings]
"""

import argparse
import time

import numpy as np
import scipy.sparse as sp
from _common import block_scene, condensed_matrix, machine, table, write_csv

import fefric.solve.schur as schur
from fefric.fem import stiffness_matrix
from fefric.solve.factorization import SuperLUFactor, factorize, pardiso_available
from fefric.solve.schur import SuperLUSchurFactor, schur_by_backsubstitution, schur_factorization


def _rows_of_a_groups(A):
    """Groups of equal consecutive rows of A itself (instead of A²)."""
    A = sp.csr_matrix(A)
    A.sort_indices()
    rows = [A.indices[A.indptr[i] : A.indptr[i + 1]] for i in range(A.shape[0])]
    same = [False] + [np.array_equal(rows[i], rows[i - 1]) for i in range(1, len(rows))]
    return np.cumsum(~np.array(same)) - 1


def _direct_order(A, idx):
    """Interior order from SuperLU's own MMD on A_ii: one more factorization."""
    inner = np.setdiff1d(np.arange(A.shape[0]), idx)
    lu = SuperLUFactor(A[inner][:, inner], symmetric=True)._lu
    return inner[np.argsort(lu.perm_c)]


def orderings(A, idx, t_f):
    """SuperLUSchurFactor with other interior orderings (one run each)."""
    groups, order = schur.node_groups, schur._interior_order
    variants = {
        "A^2 node groups (library)": (groups, order),
        "equal rows of A": (_rows_of_a_groups, order),
        "no groups": (lambda M: np.arange(M.shape[0]), order),
        "splu of A_ii (MMD)": (groups, _direct_order),
    }
    rows = []
    for name, (g, o) in variants.items():
        schur.node_groups, schur._interior_order = g, o
        try:
            t = time.perf_counter()
            f = SuperLUSchurFactor(A, idx)
            t = time.perf_counter() - t
        finally:
            schur.node_groups, schur._interior_order = groups, order
        rows.append(
            {
                "backend": "superlu",
                "route": f"ordering: {name}",
                "seconds": t,
                "per_factor": t / t_f,
                "nnz_L": f._lu.L.nnz,
            }
        )
    return rows


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
        del out
    return min(times)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", default="20,20,10")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--superlu", action="store_true", help="also the SuperLU routes (slow)")
    ap.add_argument("--orderings", action="store_true", help="also other interior orderings")
    args = ap.parse_args(argv)
    cells = [int(c) for c in args.cells.split(",")]
    print(machine())
    A, idx, model = condensed_matrix(block_scene(cells, 1, 10))
    rows = []
    t = best(lambda: stiffness_matrix(model.block, model.E, model.nu), args.repeat)
    rows.append({"backend": "-", "route": "assembly (stiffness_matrix)", "seconds": t})
    backends = (["pardiso"] if pardiso_available() else []) + (["superlu"] if args.superlu else [])
    B = np.random.default_rng(1).normal(size=(A.shape[0], 10))
    for backend in backends:
        rep = args.repeat if backend == "pardiso" else 1
        t_f = best(lambda b=backend: factorize(A, True, b), rep)
        t_s = best(lambda b=backend: schur_factorization(A, idx, b), rep)
        factor, C, route = schur_factorization(A, idx, backend)
        plain = factorize(A, True, backend)
        x = factor.solve(B)
        check = {
            "x_diff": float(np.abs(x - plain.solve(B)).max() / np.abs(x).max()),
            "residual": float(np.abs(A @ x - B).max() / np.abs(B).max()),
        }
        rows.append({"backend": backend, "route": "factorize", "seconds": t_f, "per_factor": 1.0})
        rows.append(
            {
                "backend": backend,
                "route": f"schur_factorization ({route})",
                "seconds": t_s,
                "per_factor": t_s / t_f,
                **check,
            }
        )
        if backend == "superlu":
            t_b = best(lambda f=plain: schur_by_backsubstitution(A, idx, f), 1)
            C_b = schur_by_backsubstitution(A, idx, plain)
            rows.append(
                {
                    "backend": backend,
                    "route": "factorize + schur_by_backsubstitution",
                    "seconds": t_f + t_b,
                    "per_factor": (t_f + t_b) / t_f,
                    "C_diff": float(np.abs(C - C_b).max() / np.abs(C_b).max()),
                }
            )
        for name, f in (("plain", plain), (route, factor)):
            t = best(lambda f=f: f.solve(B), 3) / B.shape[1]
            rows.append({"backend": backend, "route": f"solve / RHS, {name} factor", "seconds": t})
        if backend == "superlu" and args.orderings:
            rows += orderings(A, idx, t_f)
    cols = ["backend", "route", "seconds", "per_factor", "nnz_L", "C_diff", "x_diff", "residual"]
    table(rows, cols, f"condensed setup, {cells} hex, {A.shape[0]} DOFs, {idx.size} contact DOFs")
    write_csv("setup_cost.csv", rows, cols)
    return rows


if __name__ == "__main__":
    main()
