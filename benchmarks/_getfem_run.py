"""The GetFEM side of ``getfem_compare.py``, run by the system Python (Debian's
``python3-getfem``): ``/usr/bin/python3 benchmarks/_getfem_run.py IN.npz OUT.json``.

It reads the mesh (node coordinates, hexahedra as scikit-fem orders their nodes) and the
parameters from ``IN.npz``, builds the mesh in GetFEM from those nodes and cells
(``GT_QK(3,1)``, trilinear ``FEM_QK(3,1)``, 2x2x2 Gauss points
``IM_GAUSS_PARALLELEPIPED(3,2)``), linear elasticity
(``add_isotropic_linearized_elasticity_brick``), the top face prescribed
(``add_Dirichlet_condition_with_simplification``), the bottom face on the rigid plane
z = 0 by one of three Alart–Curnier contact bricks (``variant``), and solves the press
and the slide steps with GetFEM's Newton (``Model.solve``, MUMPS). It writes the
seconds, Newton iterations and total contact forces of each step and the final
displacements of the bottom nodes to ``OUT.json``.

Variants (all unsymmetric Alart–Curnier, nodal multipliers unless said):

* ``basic``: ``add_basic_contact_brick`` with the matrices B_N, B_T and the gap of the
  plane z = 0 built here exactly as ``add_nodal_contact_with_rigid_obstacle_brick``
  builds them for the obstacle ``'z'`` (B_N = -e_z, B_T = (e_x, e_y) on each bottom node,
  gap 0, alpha_i = the boundary mass matrix's diagonal / the bounding box size), plus the
  brick's friction term gamma = -1, w_T = the displacement at the end of the step
  before: the slip of a step is B_T (U - U_prev), incremental (quasi-static) Coulomb
  friction, the discrete problem fefric solves in the limit of infinite penalties.
* ``obstacle``: ``add_nodal_contact_with_rigid_obstacle_brick`` with the level set
  ``'z'``. Its Python interface has no w_T: the slip is B_T U, measured from the
  undeformed state ("static" Coulomb friction in GetFEM's demos), another problem once
  the pressing has moved the nodes sideways.
* ``integral``: ``add_integral_contact_with_rigid_obstacle_brick`` (a vector multiplier
  field Q1 on the bottom face, the contact integrated with the same 2x2 Gauss points,
  alpha = 1, w_T = the displacement of the step before).

Timed (``time.perf_counter``): from the mesh's construction to the end of the last step
(mesh, FEM, integration, assembly, all Newton solves), not the interpreter's start, the
``import getfem`` or the file input/output.
"""

import json
import sys
import time

import numpy as np


def hex_lexicographic(points, cells):
    """Reorder each hexahedron's 8 nodes to GetFEM's GT_QK(3,1) order (x fastest, then y,
    then z) from their positions in the cell (for cells aligned with the axes)."""
    xyz = points[cells]  # (ncells, 8, 3)
    low = xyz.min(axis=1, keepdims=True)
    high = xyz.max(axis=1, keepdims=True)
    bits = (xyz - low) > 0.5 * (high - low)  # which end of the cell, per axis
    local = bits[..., 0] * 1 + bits[..., 1] * 2 + bits[..., 2] * 4
    order = np.argsort(local, axis=1)
    if not np.all(np.sort(local, axis=1) == np.arange(8)):
        raise ValueError("a cell is not an axis-aligned hexahedron")
    return np.take_along_axis(cells, order, axis=1)


def run(p):
    import getfem as gf

    gf.util_trace_level(0)
    gf.util_warning_level(0)
    points, cells = p["points"], p["cells"]
    E, nu, mu = float(p["E"]), float(p["nu"]), float(p["mu"])
    press, slide = p["press"], p["slide"]
    n_press, n_slide = int(p["press_steps"]), int(p["slide_steps"])
    variant, r = str(p["variant"]), float(p["r"])
    top_z = float(points[:, 2].max())

    t0 = time.perf_counter()
    mesh = gf.Mesh("empty", 3)
    hexes = hex_lexicographic(points, cells)
    mesh.add_convex(
        gf.GeoTrans("GT_QK(3,1)"), np.ascontiguousarray(points[hexes].transpose(2, 1, 0))
    )
    BOTTOM, TOP = 1, 2
    mesh.set_region(BOTTOM, mesh.outer_faces_with_direction([0.0, 0.0, -1.0], 0.01))
    mesh.set_region(TOP, mesh.outer_faces_with_direction([0.0, 0.0, 1.0], 0.01))
    mfu = gf.MeshFem(mesh, 3)
    mfu.set_fem(gf.Fem("FEM_QK(3,1)"))
    mim = gf.MeshIm(mesh, gf.Integ("IM_GAUSS_PARALLELEPIPED(3,2)"))

    md = gf.Model("real")
    md.add_fem_variable("u", mfu)
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    md.add_initialized_data("lambda_lame", [lam])
    md.add_initialized_data("mu_lame", [E / (2 * (1 + nu))])
    md.add_isotropic_linearized_elasticity_brick(mim, "u", "lambda_lame", "mu_lame")
    md.add_initialized_data("u_top", np.zeros(3))
    md.add_Dirichlet_condition_with_simplification("u", TOP, "u_top")
    md.add_initialized_data("r", [r])
    md.add_initialized_data("friction", [mu])

    cdof = mfu.basic_dof_on_region(BOTTOM)
    nbc = cdof.size // 3
    xd, yd, zd = cdof[0::3], cdof[1::3], cdof[2::3]
    nd = mfu.nbdof()
    incremental = variant in ("basic", "integral")
    if variant in ("basic", "obstacle"):
        md.add_variable("lambda_n", nbc)
        md.add_variable("lambda_t", 2 * nbc)
    if variant == "basic":
        BN = gf.Spmat("empty", nbc, nd)
        BT = gf.Spmat("empty", 2 * nbc, nd)
        for i in range(nbc):
            BN[i, int(zd[i])] = -1.0
            BT[2 * i, int(xd[i])] = 1.0
            BT[2 * i + 1, int(yd[i])] = 1.0
        M = gf.asm_mass_matrix(mim, mfu, mfu, BOTTOM)
        span = float(np.max(points.max(axis=0) - points.min(axis=0)))
        alpha = np.array([M[int(z), int(z)] for z in zd]).ravel() / span
        md.add_initialized_data("gap", np.zeros(nbc))
        md.add_initialized_data("alpha", alpha)
        md.add_initialized_data("gamma", [-1.0])
        md.add_initialized_data("w_t", np.zeros(nd))
        md.add_basic_contact_brick(
            "u", "lambda_n", "lambda_t", "r", BN, BT, "friction", "gap", "alpha", 1, "gamma", "w_t"
        )
    elif variant == "obstacle":
        md.add_nodal_contact_with_rigid_obstacle_brick(
            mim, "u", "lambda_n", "lambda_t", "r", "friction", BOTTOM, "z", 1
        )
    elif variant == "integral":
        mfl = gf.MeshFem(mesh, 3)
        mfl.set_fem(gf.Fem("FEM_QK(3,1)"))
        md.add_filtered_fem_variable("lambda", mfl, BOTTOM)
        mfd = gf.MeshFem(mesh, 1)
        mfd.set_fem(gf.Fem("FEM_QK(3,1)"))
        md.add_initialized_fem_data("obstacle", mfd, mfd.eval("z"))
        md.add_initialized_data("alpha", [1.0])
        md.add_initialized_fem_data("w_t", mfu, np.zeros(nd))
        md.add_integral_contact_with_rigid_obstacle_brick(
            mim, "u", "lambda", "obstacle", "r", "friction", BOTTOM, 1, "alpha", "w_t"
        )
    else:
        raise ValueError(f"unknown variant {variant!r}")
    setup = time.perf_counter() - t0

    frac_p = np.arange(1, n_press + 1) / n_press
    frac_s = np.arange(1, n_slide + 1) / n_slide
    targets = [f * press for f in frac_p] + [press + f * (slide - press) for f in frac_s]
    forces, iterations, converged, step_s = [], [], [], []
    for target in targets:
        ts = time.perf_counter()
        md.set_variable("u_top", np.asarray(target, dtype=float))
        if incremental:
            md.set_variable("w_t", md.variable("u"))
        out = md.solve(
            "max_res", float(p["tol"]), "max_iter", int(p["max_iter"]),
            "lsolver", str(p["lsolver"]), "lsearch", str(p["lsearch"]),
        )  # fmt: skip
        nbit, ok = (int(out[0]), bool(out[1])) if np.ndim(out) else (int(out), True)
        iterations.append(nbit)
        converged.append(ok)
        if variant == "integral":  # the traction of the plane on the block, integrated
            f = np.asarray(gf.asm_generic(mim, 0, "lambda", BOTTOM, md), dtype=float)
        else:  # nodal forces: B_N^T lambda_n + B_T^T lambda_t on the body
            ln, lt = md.variable("lambda_n"), md.variable("lambda_t")
            f = np.array([lt[0::2].sum(), lt[1::2].sum(), -ln.sum()])
        forces.append(f.tolist())
        step_s.append(time.perf_counter() - ts)
    wall = time.perf_counter() - t0

    u = md.variable("u")
    bottom_xyz = mfu.basic_dof_nodes(xd).T
    bottom_u = np.column_stack([u[xd], u[yd], u[zd]])
    top_check = mfu.basic_dof_nodes(mfu.basic_dof_on_region(TOP)[0::3]).T[:, 2]
    return {
        "variant": variant,
        "getfem_version": getattr(gf, "__version__", "5.4"),
        "wall_s": wall,
        "setup_s": setup,
        "step_s": step_s,
        "forces": forces,
        "newton_iterations": iterations,
        "converged": converged,
        "nodes": int(mesh.nbpts()),
        "cells": int(mesh.nbcvs()),
        "dofs": int(nd),
        "contact_nodes": int(nbc),
        "top_nodes_on_top": bool(np.allclose(top_check, top_z)),
        "bottom_xyz": bottom_xyz.tolist(),
        "bottom_u": bottom_u.tolist(),
    }


def main(argv):
    if len(argv) != 3:
        print(__doc__.splitlines()[0])
        return 2
    try:
        import getfem  # noqa: F401
    except ImportError:
        print("getfem is not importable by this Python: apt-get install python3-getfem")
        return 2
    with np.load(argv[1]) as f:
        p = {k: f[k] for k in f.files}
    result = run(p)
    with open(argv[2], "w") as f:
        json.dump(result, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
