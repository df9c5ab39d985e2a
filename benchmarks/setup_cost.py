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
``--parts`` times the setup of a run in its parts instead (:func:`setup_parts`).
``--orderings`` also times :class:`SuperLUSchurFactor` with other interior orderings.

    .venv/bin/python benchmarks/setup_cost.py [--cells 20,20,10] [--superlu] [--orderings]
    .venv/bin/python benchmarks/setup_cost.py --parts [--cells 20,20,10] [--repeat 3]
"""

import argparse
import time

import numpy as np
import scipy.sparse as sp
from _common import block_scene, condensed_matrix, machine, scene, table, timed, write_csv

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


def setup_parts(d, repeat=1, with_path=True):
    """The run's setup in its parts, each timed as the run does it (best of ``repeat``):
    the block mesh, the stiffness, the contact areas and the trial weights
    (``build_model`` in all), the constrained system of the first load modes and the
    path's factorization with its Schur complement; and one plain factorization of the
    matrix the path factors (the unit); ``with_path=False``: the parts before the path."""
    from fefric.fem import ConstrainedSystem, lumped_nodal_areas
    from fefric.solve.model import build_model
    from fefric.solve.paths import make_path

    s = scene(d)
    parts = {}

    def part(name, fn):
        parts[name], out = min((timed(fn) for _ in range(repeat)), key=lambda r: r[0])
        return out

    block = part("block mesh", lambda: s.mesh.block_mesh(s.plane.normal))
    part("stiffness_matrix", lambda: stiffness_matrix(block, s.material.E, s.material.nu))
    part(
        "contact areas",
        lambda: lumped_nodal_areas(block, block.contact_facets, block.contact_nodes),
    )
    model = part("build_model (all of the above, trial weights)", lambda: build_model(s))
    modes = tuple(d["load"][0].get("modes", ("displacement",) * model.dim))

    def constrained():
        system = ConstrainedSystem(model.stiffness, model.dim, model.block.loaded_nodes, modes)
        system.reduced_stiffness  # noqa: B018 (computed on first use: timed here)
        return system

    system = part("constrained system (K̄ = T^T K T)", constrained)
    K = system.reduced_stiffness
    dofs = model.contact_dofs
    index = system.reduced_index(dofs.ravel()).reshape(dofs.shape)
    setup = (
        parts["build_model (all of the above, trial weights)"]
        + parts["constrained system (K̄ = T^T K T)"]
    )
    if not with_path:
        rows = [{"part": k, "seconds": v} for k, v in parts.items()]
        rows.append({"part": "setup without the path", "seconds": setup})
        return rows, K.shape[0], index.size
    path = part(
        "path (factor + Schur complement)",
        lambda: make_path("condensed", K, index, symmetric=model.frictionless, backend="auto"),
    )
    parts["  of which the PARDISO session"] = path.statistics().seconds["factor"]
    A, idx, _ = condensed_matrix(d)
    del path
    unit = min(timed(factorize, A, True, "auto")[0] for _ in range(max(repeat, 2)))
    rows = [{"part": k, "seconds": v, "per_factor": v / unit} for k, v in parts.items()]
    rows.append({"part": "setup without the path", "seconds": setup, "per_factor": setup / unit})
    total = setup + parts["path (factor + Schur complement)"]
    rows.append({"part": "setup", "seconds": total, "per_factor": total / unit})
    rows.append({"part": "one factorization (unit)", "seconds": unit, "per_factor": 1.0})
    return rows, A.shape[0], idx.size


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
    ap.add_argument("--parts", action="store_true", help="the run's setup in its parts only")
    ap.add_argument("--without-path", action="store_true", help="--parts before the path")
    args = ap.parse_args(argv)
    cells = [int(c) for c in args.cells.split(",")]
    print(machine())
    if args.parts:
        d = block_scene(cells, 1, 10)
        rows, n, nc = setup_parts(d, args.repeat, not args.without_path)
        title = f"the setup of a run in its parts, {cells} hex, {n} DOFs, {nc} contact DOFs"
        table(rows, ["part", "seconds", "per_factor"], title)
        write_csv(
            f"setup_parts_{'x'.join(map(str, cells))}.csv", rows, ["part", "seconds", "per_factor"]
        )
        return rows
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
