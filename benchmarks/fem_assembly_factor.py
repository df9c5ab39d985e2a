"""Assembly, factorization and contact-flexibility times for 3D hex blocks.

For the blocks 10x10x5, 20x20x10, 30x30x15 (hex1, top prescribed, contact DOFs on the
bottom) it times: fefric's vectorised assembly, scikit-fem's generic assembly (default
quadrature and 2x2x2, smaller sizes only), the factorization of the reduced stiffness
by each available backend (SuperLU general / symmetric mode, PARDISO nonsymmetric /
symmetric), and S = (K^-1)_cc by back-substitution (each backend) and by PARDISO's
Schur complement. Prints a table and writes ``results/bench/fem_assembly_factor.csv``.

    .venv/bin/python benchmarks/fem_assembly_factor.py [--sizes 10 20 30] [--no-superlu-s]
"""

import argparse
import csv
import os
import platform
import time
from pathlib import Path

import numpy as np
import skfem as fem
from skfem.models.elasticity import linear_elasticity

from fefric.fem import ConstrainedSystem, box_mesh, stiffness_matrix
from fefric.fem.elasticity import lame
from fefric.solve.linear import (
    contact_flexibility,
    factorize,
    pardiso_available,
    pardiso_schur_flexibility,
)

OUT = Path(__file__).resolve().parents[1] / "results" / "bench" / "fem_assembly_factor.csv"


def timed(fn, *args, **kwargs):
    t = time.perf_counter()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - t


def run(n, superlu_s=True, generic_max_ndof=16000):
    cells = [n, n, n // 2]
    bm = box_mesh([1.0, 1.0, 0.5], cells, "hex1")
    row = {"cells": "x".join(map(str, cells)), "ndof": bm.ndof}
    stiffness_matrix(bm, 1.0, 0.3)  # warm-up (imports, caches)
    K, row["assembly_s"] = timed(stiffness_matrix, bm, 1.0, 0.3)
    if bm.ndof <= generic_max_ndof:
        for label, order in (("skfem_default_s", None), ("skfem_2x2x2_s", 3)):
            t = time.perf_counter()
            vb = fem.Basis(bm.mesh, fem.ElementVector(fem.ElementHex1()), intorder=order)
            linear_elasticity(*lame(1.0, 0.3)).assemble(vb)
            row[label] = time.perf_counter() - t
        del vb
    cs = ConstrainedSystem(K, 3, bm.loaded_nodes, ["displacement"] * 3)
    A = cs.reduced_stiffness
    contact = cs.reduced_index((3 * bm.contact_nodes[:, None] + np.arange(3)).ravel())
    row["nz"], row["ncontact_dof"] = A.shape[0], len(contact)
    backends = [("superlu", False), ("superlu", True)]
    if pardiso_available():
        backends += [("pardiso", False), ("pardiso", True)]
    for backend, sym in backends:
        key = f"{backend}{'_sym' if sym else ''}"
        f = factorize(A, symmetric=sym, backend=backend)
        row[f"factor_{key}_s"] = f.factor_time
        if sym and (backend == "pardiso" or superlu_s):
            _, row[f"S_backsub_{key}_s"] = timed(contact_flexibility, f, contact)
        del f
    if pardiso_available():
        _, row["S_schur_pardiso_s"] = timed(pardiso_schur_flexibility, A, contact)
    return row


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 30])
    ap.add_argument("--no-superlu-s", action="store_true", help="skip SuperLU back-substitution S")
    args = ap.parse_args()
    print(
        f"# {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"pardiso: {pardiso_available()}"
    )
    rows = []
    for n in args.sizes:
        rows.append(run(n, superlu_s=not args.no_superlu_s))
        print(
            {k: (round(v, 3) if isinstance(v, float) else v) for k, v in rows[-1].items()},
            flush=True,
        )
    keys = list(dict.fromkeys(k for r in rows for k in r))
    OUT.parent.mkdir(parents=True, exist_ok=True)
    with OUT.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)
    print()
    print(" | ".join(keys))
    for r in rows:
        print(
            " | ".join(
                f"{r[k]:.3f}" if isinstance(r.get(k), float) else str(r.get(k, "-")) for k in keys
            )
        )
    print(f"\nwritten {OUT}")


if __name__ == "__main__":
    main()
