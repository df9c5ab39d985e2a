"""Setup cost of the condensed Newton path on the 3D block, old route against new, one run.

The matrix is the condensed path's K_reg = K̄ + springs on the contact DOFs (built as in
``_common.condensed_matrix``). Timed, best of ``--repeat``, alternating:

* ``factor``: one factorization of K_reg (the unit of issue 5's budget)
* ``old``: :func:`factorize` + :func:`schur_complement` (PARDISO: a second session with
  ``iparm[35] = 1``; SuperLU: 1,323 back-substitutions and a dense Cholesky inverse)
* ``new``: :func:`schur_factorization` (PARDISO: one session, ``iparm[35] = 2``; SuperLU:
  :class:`SuperLUSchurFactor`, the contact DOFs ordered last, C from the trailing block of U)
* ``solve``: one back-substitution per RHS (10 RHS at once) with the old and the new factor

and the stiffness assembly. Checks that old and new give the same C and solves.
``--orderings`` also times :class:`SuperLUSchurFactor` with other interior orderings:
groups of equal rows of A (not A^2), no groups, and splu of A_ii itself (its perm_c).

    .venv/bin/python benchmarks/setup_cost.py [--cells 20,20,10] [--superlu] [--orderings]
"""

import argparse
import time

import numpy as np
import scipy.sparse as sp
from _common import block_scene, condensed_matrix, machine, table, write_csv

import fefric.solve.linear as linear
from fefric.fem import stiffness_matrix
from fefric.solve.linear import (
    SuperLUSchurFactor,
    factorize,
    pardiso_available,
    schur_complement,
    schur_factorization,
)


def _rows_of_a_groups(A):
    """Groups of equal consecutive rows of A itself (as the prototype grouped)."""
    A = sp.csr_matrix(A)
    A.sort_indices()
    rows = [A.indices[A.indptr[i] : A.indptr[i + 1]] for i in range(A.shape[0])]
    same = [False] + [np.array_equal(rows[i], rows[i - 1]) for i in range(1, len(rows))]
    return np.cumsum(~np.array(same)) - 1


def _direct_order(A, idx):
    """Interior order from SuperLU's own MMD on A_ii: one more factorization."""
    inner = np.setdiff1d(np.arange(A.shape[0]), idx)
    lu = linear.SuperLUFactor(A[inner][:, inner], symmetric=True)._lu
    return inner[np.argsort(lu.perm_c)]


def orderings(A, idx, t_f):
    """SuperLUSchurFactor with other interior orderings (one run each, alternated)."""
    groups, order = linear._node_groups, linear._interior_order
    variants = {
        "A^2 node groups (library)": (groups, order),
        "equal rows of A": (_rows_of_a_groups, order),
        "no groups": (lambda M: np.arange(M.shape[0]), order),
        "splu of A_ii (MMD)": (groups, _direct_order),
    }
    rows = []
    for name, (g, o) in variants.items():
        linear._node_groups, linear._interior_order = g, o
        try:
            t = time.perf_counter()
            f = SuperLUSchurFactor(A, idx)
            t = time.perf_counter() - t
        finally:
            linear._node_groups, linear._interior_order = groups, order
        nnz = f._lu.L.nnz
        del f
        rows.append(
            {
                "backend": "superlu",
                "route": f"ordering: {name}",
                "seconds": t,
                "per_factor": t / t_f,
                "nnz_L": nnz,
            }
        )
    return rows


def solve_seconds(factor, b, repeat):
    """Seconds per RHS of ``factor.solve`` on the RHS block ``b``."""
    return best(lambda: factor.solve(b), repeat) / b.shape[1]


def best(fn, repeat):
    times, out = [], None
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
    for backend in backends:
        rep = args.repeat if backend == "pardiso" else 1
        t_f = best(lambda b=backend: factorize(A, True, b), rep)

        def old(backend=backend):
            f = factorize(A, True, backend)
            route = "pardiso" if backend == "pardiso" else "backsubstitution"
            return f, schur_complement(A, idx, f, route)[0]

        t_old = best(old, rep)
        t_new = best(lambda b=backend: schur_factorization(A, idx, b), rep)
        f_old, C_old = old()
        f_new, C_new, route = schur_factorization(A, idx, backend)
        b = np.random.default_rng(0).normal(size=A.shape[0])
        x_old, x_new = f_old.solve(b), f_new.solve(b)
        check = {
            "C_diff": float(np.abs(C_new - C_old).max() / np.abs(C_old).max()),
            "x_diff": float(np.abs(x_new - x_old).max() / np.abs(x_old).max()),
            "residual": float(np.abs(A @ x_new - b).max() / np.abs(b).max()),
        }
        B = np.random.default_rng(1).normal(size=(A.shape[0], 10))
        t_s_old, t_s_new = solve_seconds(f_old, B, 3), solve_seconds(f_new, B, 3)
        nnz = {f: f._lu.L.nnz for f in (f_old, f_new) if hasattr(f, "_lu")}
        for name, t in (
            ("factorize", t_f),
            ("factorize + schur_complement", t_old),
            (f"schur_factorization ({route})", t_new),
        ):
            rows.append({"backend": backend, "route": name, "seconds": t, "per_factor": t / t_f})
        rows[-1].update(check)
        if nnz:  # SuperLU: the fill of L
            rows[-2]["nnz_L"], rows[-1]["nnz_L"] = nnz[f_old], nnz[f_new]
        rows.append({"backend": backend, "route": "solve / RHS, old factor", "seconds": t_s_old})
        rows.append(
            {
                "backend": backend,
                "route": f"solve / RHS, {route} factor",
                "seconds": t_s_new,
                "per_factor": t_s_new / t_s_old,  # here: per old solve
            }
        )
        del f_old, f_new
        if backend == "superlu" and args.orderings:
            rows += orderings(A, idx, t_f)
    cols = ["backend", "route", "seconds", "per_factor", "nnz_L", "C_diff", "x_diff", "residual"]
    table(rows, cols, f"condensed setup, {cells} hex, {A.shape[0]} DOFs, {idx.size} contact DOFs")
    write_csv("setup_cost.csv", rows, cols)
    return rows


if __name__ == "__main__":
    main()
