"""fefric vs felupe on the same 3D block with isotropic Coulomb friction, in one run.

The scene: a block 1 x 1 x 0.5 (``--cells``, default 10 x 10 x 5 trilinear hex; the issue's
scene is 20 x 20 x 10; 2x2x2 Gauss points in both
codes), E = 1, nu = 0.3, small-strain linear elasticity in both (felupe:
``felupe.LinearElastic`` in a ``SolidBody``, i.e. sigma = C : sym(grad u) integrated on
the undeformed mesh -- no hyperelastic material), its bottom face z = 0 on the rigid
plane z = 0, its top face prescribed: pressed by u = (0, 0, -0.01) in ``--press-steps``
load steps, then slid to u = (0.02, 0, -0.01) in ``--slide-steps`` load steps.
Coulomb friction mu = 0.3.

Contact in both codes: node-to-plane penalty on the bottom nodes, normal and tangential
(elastic stick) penalties, Coulomb return map, consistent (non-symmetric) tangent.

* fefric: ``contact = {method = "penalty", penalty_normal = pn, penalty_tangential = pt}``
  in units of E/h (h = element size at the contact face), times the lumped nodal area:
  nodal force = A_i * (pn E / h) * gap.
* felupe: ``ContactRigidPlane(normal=[0, 0, 1], friction=mu, multiplier=lambda_n,
  multiplier_tangential=lambda_t)`` without ``items`` (constant multipliers): nodal force
  = lambda_n * gap, i.e. a nodal spring. felupe takes one scalar multiplier per contact
  item, so the bottom nodes are split into groups of equal lumped area (interior, edge,
  corner) and each group gets its own ContactRigidPlane (all on one fixed center-point)
  with lambda_n = A_i pn E / h and lambda_t = A_i pt E / h. The two discrete penalty
  problems are then the same.

Timing: wall time of the whole run (mesh, assembly, all load steps; fefric's
``run_scene(..., write=False)``, which still writes history.csv and a checkpoint), best
of ``--repeat``; each run starts from scratch. Newton tolerances differ in definition
(fefric: relative residual 1e-10; felupe: sum|r_free| / sum|r_prescribed| < ``--felupe-tol``).

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/felupe_compare.py
[--cells 10,10,5 20,20,10] [--repeat 2] [--solvers pardiso superlu]``
Writes results/bench/felupe_compare.csv.
"""

import argparse
import sys
import time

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

try:
    import felupe as fem
except ImportError:  # optional benchmark dependency (pyproject extra "bench")
    fem = None

BOX, E, NU, MU, PRESS = PEER_BOX, PEER_E, PEER_NU, PEER_MU, PEER_PRESS
SLIDE = (0.02, 0.0, -0.01)


def fefric_run(cells, press_steps, slide_steps, pn, pt, backend="pardiso"):
    run = peer_block_run(cells, press_steps, SLIDE, slide_steps, pn, pt, backend)
    return run["wall"], run["forces"], run["its"]


def lumped_areas(points, cells):
    """Lumped nodal areas of the bottom nodes of a uniform box grid (area/4 per quad)."""
    hx, hy = BOX[0] / cells[0], BOX[1] / cells[1]
    wx = np.where(np.isclose(points[:, 0], 0) | np.isclose(points[:, 0], BOX[0]), 0.5, 1.0)
    wy = np.where(np.isclose(points[:, 1], 0) | np.isclose(points[:, 1], BOX[1]), 0.5, 1.0)
    return wx * wy * hx * hy


def felupe_run(cells, press_steps, slide_steps, pn, pt, tol, solver=None):
    t = time.perf_counter()
    mesh = fem.Cube(b=BOX, n=[c + 1 for c in cells])
    mesh.add_points([[0.5 * BOX[0], 0.5 * BOX[1], 0.0]])  # center-point of the plane
    center = mesh.npoints - 1
    region = fem.RegionHexahedron(mesh)  # trilinear hex, 2x2x2 Gauss points
    u = fem.Field(region, dim=3)
    field = fem.FieldContainer([u])
    solid = fem.SolidBody(fem.LinearElastic(E=E, nu=NU), field)

    z = mesh.points[:, 2]
    bottom = np.where(np.isclose(z, 0.0))[0]
    bottom = bottom[bottom != center]
    areas = lumped_areas(mesh.points[bottom], cells)
    scale = E / (BOX[2] / cells[2])  # fefric's E/h, h = element size normal to the face
    contacts = []
    for a in np.unique(np.round(areas, 14)):
        group = bottom[np.isclose(areas, a)]
        contacts.append(
            fem.ContactRigidPlane(
                field,
                points=group,
                centerpoint=center,
                normal=[0.0, 0.0, 1.0],
                friction=MU,
                multiplier=a * pn * scale,
                multiplier_tangential=a * pt * scale,
            )
        )
    top = np.isclose(z, BOX[2])
    center_mask = np.zeros(mesh.npoints, dtype=bool)
    center_mask[center] = True
    boundaries = {
        "plane": fem.Boundary(u, mask=center_mask),
        "top": fem.Boundary(u, mask=top),
    }
    frac_p = np.arange(1, press_steps + 1)[:, None] / press_steps
    frac_s = np.arange(1, slide_steps + 1)[:, None] / slide_steps
    press = frac_p * np.array(PRESS)
    slide = np.array(PRESS) + frac_s * (np.array(SLIDE) - np.array(PRESS))
    items = [solid, *contacts]
    steps = [
        fem.Step(items=items, ramp={boundaries["top"]: press}, boundaries=boundaries),
        fem.Step(items=items, ramp={boundaries["top"]: slide}, boundaries=boundaries),
    ]
    forces, iterations = [], []
    dof_center = u.indices.dof[center]

    def record(context, state):  # a callable plugin: called after each completed substep
        # contact vector = internal force of the contact items; its center-point row
        # (= -sum over the contact points) is the force of the plane on the block
        f = sum(np.asarray(c.results.force.toarray()).ravel() for c in contacts)
        forces.append(f[dof_center])
        iterations.append(context.substep.iterations)

    kwargs = {"tol": tol}
    if solver is not None:
        kwargs["solver"] = solver
    fem.Job(steps, plugins=[record]).evaluate(verbose=0, **kwargs)
    wall = time.perf_counter() - t
    return wall, np.array(forces), iterations


def best_of(repeat, fn, *args):
    runs = [fn(*args) for _ in range(repeat)]
    best = min(runs, key=lambda r: r[0])
    return best, [r[0] for r in runs]


def compare(cells, repeat, args):
    """fefric and felupe (both linear solvers) on one mesh; the table rows."""
    p, s = args.press_steps, args.slide_steps
    pn, pt = args.penalty_normal, args.penalty_tangential
    print(f"felupe {fem.__version__}; {cells} hex, {p} press + {s} slide steps, mu = {MU}")
    # like for like: each code on PARDISO, and each on SuperLU (felupe's default solver,
    # scipy's spsolve, factors with SuperLU)
    codes = {
        "fefric (PARDISO)": lambda: best_of(repeat, fefric_run, cells, p, s, pn, pt, "pardiso"),
    }
    if "superlu" in args.solvers:
        codes["fefric (SuperLU)"] = lambda: best_of(
            repeat, fefric_run, cells, p, s, pn, pt, "superlu"
        )
        codes["felupe (scipy spsolve, SuperLU)"] = lambda: best_of(
            repeat, felupe_run, cells, p, s, pn, pt, args.felupe_tol
        )
    try:
        import pypardiso

        codes["felupe (pypardiso)"] = lambda: best_of(
            repeat, felupe_run, cells, p, s, pn, pt, args.felupe_tol, pypardiso.spsolve
        )
    except ImportError:
        pass

    results = {}
    for name, run in codes.items():
        (wall, forces, its), walls = run()
        results[name] = (wall, forces, its, walls)
        print(f"{name}: walls {[round(w, 3) for w in walls]} s, iterations {its}", flush=True)

    rows = []
    for name, (wall, forces, its, walls) in results.items():
        end_press, end_slide = forces[p - 1], forces[-1]
        row = {"cells": "x".join(map(str, cells)), "dofs": 3 * int(np.prod(np.add(cells, 1)))}
        row.update(code=name, wall_s=wall, walls_s=" ".join(f"{w:.3f}" for w in walls))
        # against fefric on the same sparse solver
        same = "fefric (SuperLU)" if "SuperLU" in name else "fefric (PARDISO)"
        row["wall_over_fefric_same_solver"] = wall / results[same][0]
        for tag, f in (("press", end_press), ("slide", end_slide)):
            fn, ft = f[2], float(np.hypot(f[0], f[1]))
            row[f"Fn_{tag}"] = fn
            row[f"Ft_{tag}"] = ft
            row[f"Ft/Fn_{tag}"] = ft / fn
        row["Fx_slide"] = end_slide[0]
        row["newton_total"] = int(np.sum(its))
        row["newton_mean"] = float(np.mean(its))
        row["newton_max"] = int(np.max(its))
        row["newton_per_step"] = " ".join(str(int(i)) for i in its)
        row["ms_per_newton"] = 1e3 * wall / max(int(np.sum(its)), 1)
        rows.append(row)
    ref = rows[0]
    for row in rows:
        row["dFn_slide_rel"] = row["Fn_slide"] / ref["Fn_slide"] - 1.0
        row["dFt_slide_rel"] = row["Ft_slide"] / ref["Ft_slide"] - 1.0
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--cells",
        nargs="+",
        default=["10,10,5"],
        help="one or more meshes NX,NY,NZ, run one after another (e.g. 10,10,5 20,20,10)",
    )
    ap.add_argument("--press-steps", type=int, default=5)
    ap.add_argument("--slide-steps", type=int, default=10)
    ap.add_argument("--penalty-normal", type=float, default=100.0, help="units of E/h")
    ap.add_argument("--penalty-tangential", type=float, default=100.0, help="units of E/h")
    ap.add_argument("--felupe-tol", type=float, default=1e-10)
    ap.add_argument(
        "--solvers",
        nargs="+",
        choices=("pardiso", "superlu"),
        default=["pardiso", "superlu"],
        help="the sparse solvers to compare on (felupe on SuperLU takes 12 min at 20,20,10)",
    )
    ap.add_argument(
        "--repeat",
        type=int,
        nargs="+",
        default=[2],
        help="best of N runs per code; one N per --cells entry (the last one is reused)",
    )
    args = ap.parse_args(argv)
    if fem is None:
        print(
            "felupe is not importable: skipping (install the optional benchmark dependency: "
            ".venv/bin/pip install felupe, or pip install -e .[bench])"
        )
        return None
    print(machine())
    rows = []
    for i, spec in enumerate(args.cells):
        repeat = args.repeat[min(i, len(args.repeat) - 1)]
        rows += compare([int(c) for c in spec.split(",")], repeat, args)
    print(machine())  # the load average after the run
    columns = [
        "cells",
        "dofs",
        "code",
        "wall_s",
        "wall_over_fefric_same_solver",
        "ms_per_newton",
        "Fn_press",
        "Ft_press",
        "Fn_slide",
        "Ft_slide",
        "Ft/Fn_slide",
        "dFn_slide_rel",
        "dFt_slide_rel",
        "newton_total",
        "newton_mean",
        "newton_max",
    ]
    p, s = args.press_steps, args.slide_steps
    table(rows, columns, f"fefric vs felupe, {p} + {s} steps, mu = {MU}")
    for row in rows:
        print(f"{row['cells']} {row['code']}: Newton iterations per step {row['newton_per_step']}")
    write_csv(
        "felupe_compare.csv",
        rows,
        columns + ["walls_s", "Fx_slide", "Ft/Fn_press", "newton_per_step"],
    )
    return rows


if __name__ == "__main__":
    sys.exit(0 if main() is not None or fem is None else 1)
