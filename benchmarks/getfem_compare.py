"""fefric vs GetFEM 5.4 on the same 3D Coulomb block, in one run.

The scene (that of ``targets.py`` with isotropic Coulomb friction, issue 23): a block
1 x 1 x 0.5 of trilinear hexahedra (``--cells``, default 10 x 10 x 5; the issue's scene
20 x 20 x 10), 2x2x2 Gauss points in both codes, E = 1, nu = 0.3, small-strain linear
elasticity, its bottom face z = 0 on the rigid plane z = 0, its top face prescribed:
pressed by u = (0, 0, -0.01) in ``--press-steps`` (1) step, then slid to
u = (0.05, 0.02, -0.01) (``--slide``) in ``--slide-steps`` (10) steps; Coulomb mu = 0.3.
The same mesh: GetFEM's is built from fefric's node coordinates and hexahedra
(``fefric.fem.mesh.box_mesh``), each cell's nodes reordered to GT_QK(3,1)'s order.

Contact:

* fefric: node-to-plane penalty, ``contact = {method = "penalty", penalty_normal = pn,
  penalty_tangential = pt}`` in units of E/h times the lumped nodal area (nodal force
  A_i (pn E / h) gap), Coulomb return map, its condensed Newton (relative residual 1e-10).
  A penalty leaves a penetration and an elastic stick slip: ``--penalty`` (default 1e4
  E/h) is the one the forces are compared at; the row at 100 E/h (the scenes' default,
  ``felupe_compare.py``'s) shows the penalty's own error.
* GetFEM: exact contact, unsymmetric Alart–Curnier with multipliers (augmentation
  parameter ``--r`` = 10 E: of 0.1, 1, 3, 10, 30 and 100 E, 3-10 E took the fewest
  iterations at 10 x 10 x 5), GetFEM's Newton (``Model.solve``, its default line search, MUMPS,
  ``max_res`` = ``--getfem-tol``). Three bricks (``_getfem_run.py``'s docstring): ``basic``
  (``add_basic_contact_brick`` with the B_N, B_T and gap that
  ``add_nodal_contact_with_rigid_obstacle_brick`` builds for the obstacle 'z', plus its
  w_T term: incremental friction, the discrete problem fefric's penalties converge to),
  ``obstacle`` (``add_nodal_contact_with_rigid_obstacle_brick`` with the level set 'z'
  itself; its Python interface has no w_T, so it slips from the undeformed state: static
  friction, another problem) and ``integral``
  (``add_integral_contact_with_rigid_obstacle_brick``, Q1 multiplier field, with w_T).

Timing: fefric, the wall time of ``run_scene(..., write=False)`` (the scene's mesh,
assembly, all load steps; it still writes history.csv and a checkpoint); GetFEM, inside
its worker process (``/usr/bin/python3 benchmarks/_getfem_run.py``: Debian's
python3-getfem is installed for the system Python only) from the mesh's construction to
the end of the last step (mesh, FEM, assembly, all Newton solves), without the
interpreter's start, ``import getfem`` and the files that carry the mesh and the
results (the worker's whole process time is in the CSV, ``process_s``). Best of
``--repeat``, each run from scratch, one after another.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/getfem_compare.py
[--cells 10,10,5 20,20,10] [--repeat 2 1]``
Writes results/bench/getfem_compare.csv. Exit 2 if /usr/bin/python3 cannot import getfem
(``apt-get install python3-getfem``).
"""

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import (
    PEER_BOX,
    PEER_E,
    PEER_MU,
    PEER_NU,
    PEER_PRESS,
    machine,
    peer_block_run,
    table,
    write_csv,
)

from fefric.fem.mesh import box_mesh

BOX, E, NU, MU, PRESS = PEER_BOX, PEER_E, PEER_NU, PEER_MU, PEER_PRESS
WORKER = Path(__file__).resolve().parent / "_getfem_run.py"


def getfem_version(python):
    """GetFEM's version string of ``python``, or None if it cannot import getfem."""
    code = "import getfem, numpy; print(getattr(getfem, '__version__', '5.4'))"
    try:
        proc = subprocess.run([python, "-c", code], capture_output=True, text=True)
    except OSError:
        return None
    return proc.stdout.strip() if proc.returncode == 0 else None


def getfem_package_version():
    """The Debian package's version (python3-getfem), if dpkg knows it."""
    try:
        proc = subprocess.run(
            ["dpkg-query", "-W", "-f=${Version}", "python3-getfem"], capture_output=True, text=True
        )
    except OSError:
        return None
    return proc.stdout.strip() or None


def getfem_run(python, cells, press_steps, slide, slide_steps, variant, args):
    block = box_mesh(BOX, cells, "hex1")
    with tempfile.TemporaryDirectory() as tmp:
        inp, out = Path(tmp) / "in.npz", Path(tmp) / "out.json"
        np.savez(
            inp,
            points=block.points,
            cells=block.cells.T,
            E=E,
            nu=NU,
            mu=MU,
            press=np.array(PRESS),
            slide=np.array(slide),
            press_steps=press_steps,
            slide_steps=slide_steps,
            variant=variant,
            r=args.r,
            tol=args.getfem_tol,
            max_iter=args.max_iter,
            lsolver=args.lsolver,
            lsearch=args.lsearch,
        )
        t = time.perf_counter()
        proc = subprocess.run(
            [python, str(WORKER), str(inp), str(out)], capture_output=True, text=True
        )
        process = time.perf_counter() - t
        if proc.returncode != 0:
            raise RuntimeError(
                f"GetFEM worker failed ({variant}):\n{proc.stdout}\n{proc.stderr[-3000:]}"
            )
        res = json.loads(out.read_text())
    res["process_s"] = process
    return res


def best_of(repeat, fn, *args):
    runs = [fn(*args) for _ in range(repeat)]
    walls = [r["wall"] if "wall" in r else r["wall_s"] for r in runs]
    return runs[int(np.argmin(walls))], walls


def bottom_field(points, u):
    """The bottom nodes' displacements, sorted by (x, y)."""
    keep = np.abs(points[:, 2]) < 1e-9
    p, v = points[keep], u[keep]
    order = np.lexsort((np.round(p[:, 1], 9), np.round(p[:, 0], 9)))
    return p[order], v[order]


def compare(cells, repeat, args, python):
    p, s = args.press_steps, args.slide_steps
    slide = (args.slide[0], args.slide[1], PRESS[2])
    pn = args.penalty
    print(f"{cells} hex, {p} press + {s} slide steps to u = {slide}, mu = {MU}", flush=True)
    block = box_mesh(BOX, cells, "hex1")
    runs = {}
    fefric_codes = [(f"fefric ({args.backend}), penalty {pn:g} E/h", args.backend, pn)]
    for extra in args.extra_penalties:
        fefric_codes.append(
            (f"fefric ({args.backend}), penalty {extra:g} E/h", args.backend, extra)
        )
    for name, backend, pen in fefric_codes:
        best, walls = best_of(repeat, peer_block_run, cells, p, slide, s, pen, pen, backend)
        runs[name] = dict(best, walls=walls, kind="fefric")
        print(
            f"{name}: walls {[round(w, 3) for w in walls]} s, iterations {best['its']}", flush=True
        )
    for variant in args.variants:
        name = (
            f"GetFEM {variant} (MUMPS)"
            if args.lsolver == "mumps"
            else f"GetFEM {variant} ({args.lsolver})"
        )
        try:
            best, walls = best_of(repeat, getfem_run, python, cells, p, slide, s, variant, args)
        except RuntimeError as err:
            print(err)
            continue
        runs[name] = {
            "wall": best["wall_s"],
            "walls": walls,
            "forces": np.array(best["forces"]),
            "its": best["newton_iterations"],
            "converged": all(best["converged"]),
            "setup": best["setup_s"],
            "process": best["process_s"],
            "bottom": (np.array(best["bottom_xyz"]), np.array(best["bottom_u"])),
            "kind": "getfem",
        }
        print(
            f"{name}: walls {[round(w, 3) for w in walls]} s (process {best['process_s']:.2f} s), "
            f"iterations {best['newton_iterations']}, converged {all(best['converged'])}",
            flush=True,
        )

    ref_name = fefric_codes[0][0]
    ref = runs[ref_name]
    ref_xyz, ref_u = bottom_field(block.points, ref["u"])
    rows = []
    for name, run in runs.items():
        f_press, f_end = run["forces"][p - 1], run["forces"][-1]
        row = {"cells": "x".join(map(str, cells)), "dofs": 3 * int(np.prod(np.add(cells, 1)))}
        row.update(
            code=name, wall_s=run["wall"], walls_s=" ".join(f"{w:.3f}" for w in run["walls"])
        )
        row["wall_over_fefric"] = run["wall"] / ref["wall"]
        for tag, f in (("press", f_press), ("slide", f_end)):
            row[f"Fn_{tag}"] = float(f[2])
            row[f"Ft_{tag}"] = float(np.hypot(f[0], f[1]))
        row["Fx_slide"], row["Fy_slide"] = float(f_end[0]), float(f_end[1])
        row["Ft/Fn_slide"] = row["Ft_slide"] / row["Fn_slide"]
        its = run["its"]
        row["newton_total"] = int(np.sum(its))
        row["newton_per_step"] = " ".join(str(int(i)) for i in its)
        row["ms_per_newton"] = 1e3 * run["wall"] / max(int(np.sum(its)), 1)
        if run["kind"] == "getfem":
            row["setup_s"] = run["setup"]
            row["process_s"] = run["process"]
            row["converged"] = run["converged"]
            xyz, u = run["bottom"]
            order = np.lexsort((np.round(xyz[:, 1], 9), np.round(xyz[:, 0], 9)))
            xyz, u = xyz[order], u[order]
            if xyz.shape == ref_xyz.shape and np.allclose(xyz, ref_xyz, atol=1e-12):
                row["du_bottom_rel"] = float(np.abs(u - ref_u).max() / np.abs(ref_u).max())
        else:
            _, u = bottom_field(block.points, run["u"])
            row["du_bottom_rel"] = float(np.abs(u - ref_u).max() / np.abs(ref_u).max())
        rows.append(row)
    ref_row = rows[0]
    for row in rows:
        for tag in ("press", "slide"):
            row[f"dFn_{tag}_rel"] = row[f"Fn_{tag}"] / ref_row[f"Fn_{tag}"] - 1.0
            row[f"dFt_{tag}_rel"] = (
                row[f"Ft_{tag}"] / ref_row[f"Ft_{tag}"] - 1.0 if ref_row[f"Ft_{tag}"] > 0 else 0.0
            )
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--cells",
        nargs="+",
        default=["10,10,5"],
        help="one or more meshes NX,NY,NZ, run one after another (e.g. 10,10,5 20,20,10)",
    )
    ap.add_argument("--press-steps", type=int, default=1)
    ap.add_argument("--slide-steps", type=int, default=10)
    ap.add_argument(
        "--slide",
        type=lambda t: [float(x) for x in t.split(",")],
        default=[0.05, 0.02],
        help="top face's (ux, uy) at the end of the slide (targets.py's scene: 0.05,0.02)",
    )
    ap.add_argument("--penalty", type=float, default=1e4, help="fefric's pn = pt, units of E/h")
    ap.add_argument(
        "--extra-penalties",
        type=float,
        nargs="*",
        default=[100.0],
        help="more fefric rows at these penalties (E/h), not the reference",
    )
    ap.add_argument(
        "--backend", default="auto", help="fefric's sparse solver (auto, pardiso, superlu)"
    )
    ap.add_argument(
        "--variants", nargs="+", default=["basic", "obstacle", "integral"], help="GetFEM bricks"
    )
    ap.add_argument(
        "--r",
        type=float,
        default=10.0,
        help="GetFEM's augmentation parameter (units of E; 3-10 took the fewest iterations)",
    )
    ap.add_argument("--getfem-tol", type=float, default=1e-10, help="GetFEM's max_res")
    ap.add_argument("--max-iter", type=int, default=100)
    ap.add_argument("--lsolver", default="mumps")
    ap.add_argument("--lsearch", default="default")
    ap.add_argument("--getfem-python", default="/usr/bin/python3")
    ap.add_argument(
        "--repeat",
        type=int,
        nargs="+",
        default=[2],
        help="best of N runs per code; one N per --cells entry (the last one is reused)",
    )
    args = ap.parse_args(argv)
    version = getfem_version(args.getfem_python)
    if version is None:
        print(
            f"{args.getfem_python} cannot import getfem: install Debian's GetFEM for the "
            "system Python (apt-get install python3-getfem), or pass --getfem-python"
        )
        return 2
    print(f"GetFEM {version} (python3-getfem {getfem_package_version()}) in {args.getfem_python}")
    print(machine())
    rows = []
    for i, spec in enumerate(args.cells):
        repeat = args.repeat[min(i, len(args.repeat) - 1)]
        rows += compare([int(c) for c in spec.split(",")], repeat, args, args.getfem_python)
    print(machine())  # the load average after the run
    columns = [
        "cells",
        "dofs",
        "code",
        "wall_s",
        "wall_over_fefric",
        "ms_per_newton",
        "newton_total",
        "Fn_press",
        "Fn_slide",
        "Ft_slide",
        "Ft/Fn_slide",
        "dFn_press_rel",
        "dFn_slide_rel",
        "dFt_slide_rel",
        "du_bottom_rel",
    ]
    p, s = args.press_steps, args.slide_steps
    table(rows, columns, f"fefric vs GetFEM {version}, {p} + {s} steps, mu = {MU}")
    for row in rows:
        print(f"{row['cells']} {row['code']}: Newton iterations per step {row['newton_per_step']}")
    write_csv(
        "getfem_compare.csv",
        rows,
        columns
        + [
            "walls_s",
            "setup_s",
            "process_s",
            "converged",
            "Ft_press",
            "Fx_slide",
            "Fy_slide",
            "dFt_press_rel",
            "newton_per_step",
        ],
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
