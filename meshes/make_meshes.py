"""Generate the example meshes in ``meshes/`` (Gmsh 2.2 files with physical names).

``half_cylinder_2d.msh``
    The lower half of a disc of radius R = 1 centred at (0, 1): it touches y = 0 at
    x = 0. Triangles, about R/100 near the contact point, graded to R/16 away.
    Boundaries ``contact`` (the arc up to y = R/2), ``side`` (the rest of the arc) and
    ``loaded`` (the flat top y = 1). For 2D Hertz.
``block_tet_3d.msh``
    The box [0, 1] x [0, 1] x [0, 0.5] in tetrahedra, ``contact`` (z = 0) and
    ``loaded`` (z = 0.5). A small 3D file-mesh example.

Run ``python meshes/make_meshes.py`` (no Gmsh needed: numpy, scipy and meshio).
"""

from pathlib import Path

import meshio
import numpy as np
import scipy.spatial
import skfem as fem

HERE = Path(__file__).resolve().parent


def target_size(d, h_min=0.01, h_max=0.0625, d_fine=0.25, grading=0.15):
    """Target element size at distance ``d`` from the contact point.

    ``h_min`` up to ``d_fine``, then growing by ``grading`` per unit distance to ``h_max``.
    """
    return np.clip(h_min + grading * (d - d_fine), h_min, h_max)


def _march(length, size_at):
    """Abscissae 0 = s_0 < ... < s_m = length with steps ~ size_at(s)."""
    s = [0.0]
    while s[-1] < length:
        s.append(s[-1] + size_at(s[-1]))
    s = np.array(s)
    return s * (length / s[-1])  # stretch to end exactly at length


def half_cylinder_points(R=1.0, h_min=0.01, scale=1.0):
    """Boundary and interior points of the graded half disc; the arc and top ids.

    ``scale`` multiplies every element size (near and far), for a uniform refinement.
    """
    center = np.array([0.0, R])

    def spacing(d):  # sizes scale with R
        return scale * R * target_size(d / R, h_min=h_min)

    # arc: phi from -pi/2 (left corner) over 0 (contact point) to pi/2, marched from 0
    half = _march(np.pi / 2 * R, lambda s: spacing(2 * R * np.sin(s / (2 * R)))) / R
    phi = np.concatenate([-half[:0:-1], half])
    arc = np.column_stack([R * np.sin(phi), R - R * np.cos(phi)])
    # top y = R, from the corners inwards (the corners belong to the arc)
    dist = lambda x: np.hypot(x, R)  # noqa: E731
    xs = _march(R, lambda s: spacing(dist(R - s)))[1:-1]
    top = np.column_stack(
        [np.concatenate([-R + xs, [0.0], R - xs[::-1]]), np.full(2 * len(xs) + 1, R)]
    )
    # interior: rings around the contact point, spaced by the target size
    inner = []
    r = spacing(0.0)
    while r < 2 * R:
        h = spacing(r)
        # circle about the origin inside the disc: y > r^2 / (2R)
        psi_max = np.arccos(min(1.0, r / (2 * R)))
        n = max(1, int(np.ceil(2 * psi_max * r / h)))
        psi = np.linspace(-psi_max, psi_max, n + 1)
        p = np.column_stack([r * np.sin(psi), r * np.cos(psi)])
        gap_arc = R - np.linalg.norm(p - center, axis=1)
        gap_top = R - p[:, 1]
        keep = (gap_arc > 0.6 * h) & (gap_top > 0.6 * h)
        inner.append(p[keep])
        r += h
    points = np.vstack([arc, top] + inner)
    return points, len(arc), len(top)


def half_cylinder_2d(path=HERE / "half_cylinder_2d.msh", R=1.0, h_min=0.01, scale=1.0):
    """Write the graded half-disc triangle mesh with ``contact`` and ``loaded``.

    The element size is ``scale * h_min * R`` within 0.25 R of the contact point;
    ``scale`` refines (< 1) or coarsens (> 1) the whole mesh uniformly.
    """
    points, n_arc, n_top = half_cylinder_points(R, h_min, scale)
    tri = scipy.spatial.Delaunay(points).simplices
    # counter-clockwise orientation
    a, b, c = (points[tri[:, i]] for i in range(3))
    cross = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    tri[cross < 0] = tri[cross < 0][:, [0, 2, 1]]
    arc_lines = np.column_stack([np.arange(n_arc - 1), np.arange(1, n_arc)])
    top_ids = np.concatenate([[0], n_arc + np.arange(n_top), [n_arc - 1]])
    top_lines = np.column_stack([top_ids[:-1], top_ids[1:]])
    # the contact boundary is the lower part of the arc (y <= R/2): it must not share
    # nodes with the loaded top, and the arc above never reaches the plane
    low = points[arc_lines, 1].max(axis=1) <= 0.5 * R
    _write(
        path,
        np.column_stack([points, np.zeros(len(points))]),
        [
            ("line", arc_lines[low], "contact", 1),
            ("line", arc_lines[~low], "side", 1),
            ("line", top_lines, "loaded", 1),
        ],
        ("triangle", tri, "block", 2),
    )
    return path


def block_tet_3d(path=HERE / "block_tet_3d.msh"):
    """Write a small tetrahedral box with ``contact`` (z = 0) and ``loaded`` (z = 0.5)."""
    m = fem.MeshTet.init_tensor(np.linspace(0, 1, 5), np.linspace(0, 1, 5), np.linspace(0, 0.5, 3))
    bottom = m.facets[:, m.facets_satisfying(lambda x: np.isclose(x[2], 0.0))].T
    top = m.facets[:, m.facets_satisfying(lambda x: np.isclose(x[2], 0.5))].T
    _write(
        path,
        m.p.T,
        [("triangle", bottom, "contact", 2), ("triangle", top, "loaded", 2)],
        ("tetra", m.t.T, "block", 3),
    )
    return path


def _write(path, points, facet_groups, body):
    """Gmsh 2.2 file: facet groups and the body, each a named physical group."""
    cells, physical, names = [], [], {}
    for tag, (kind, conn, name, dim) in enumerate([*facet_groups, body], start=1):
        cells.append(meshio.CellBlock(kind, np.asarray(conn, dtype=np.int64)))
        physical.append(np.full(len(conn), tag, dtype=np.int64))
        names[name] = np.array([tag, dim])
    mesh = meshio.Mesh(
        points,
        cells,
        cell_data={"gmsh:physical": physical, "gmsh:geometrical": physical},
        field_data=names,
    )
    meshio.write(path, mesh, file_format="gmsh22", binary=False)


def main():
    fine = lambda: half_cylinder_2d(HERE / "half_cylinder_2d_fine.msh", h_min=0.005)  # noqa: E731
    for make in (half_cylinder_2d, fine, block_tet_3d):
        path = make()
        m = meshio.read(path)
        print(f"{path.name}: {len(m.points)} nodes, {sum(len(c.data) for c in m.cells)} cells")


if __name__ == "__main__":
    main()
