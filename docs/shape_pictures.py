"""The README's pictures of the curved bodies (``[mesh] shape``) and of the fretting loops.

``shapes.png``: each shape as Gmsh meshes it at a coarse size, its ``contact`` boundary
red, ``loaded`` blue, the rest grey: the sphere (a hemisphere), the half cylinder, the
pin (tet1) and the 2D half disc (tri2). ``fretting_loops.png``: the Q–δ loops of
``examples/mindlin_3d.py`` (its small size; run it first, or this script runs it).

Run from the repository root: ``.venv/bin/python docs/shape_pictures.py``.
"""

import shutil
import sys
from pathlib import Path

import numpy as np
import pyvista as pv

from fefric.fem.mesh import vtk_cells
from fefric.fem.shapes import Shape, shape_block

ROOT = Path(__file__).resolve().parents[1]
IMG = ROOT / "docs" / "img"
SHAPES = (
    ("sphere: a hemisphere, tet1", Shape("sphere", 3, "tet1", 1.0, 1.0, 0.06, 0.25, 0.5, 0.3)),
    (
        "cylinder, length 2: tet1",
        Shape("cylinder", 3, "tet1", 1.0, 0.8, 0.08, 0.25, 0.5, 0.3, length=2.0),
    ),
    (
        "pin, edge_radius R/5: hex1",
        Shape("pin", 3, "hex1", 0.5, 0.8, 0.05, 0.15, 0.2, 0.3, edge_radius=0.1),
    ),
    ("cylinder (2D half disc): tri2", Shape("cylinder", 2, "tri2", 1.0, 1.0, 0.04, 0.2, 0.4, 0.2)),
)


def _grid(block):
    """The block as a pyvista grid with ``boundary``: 0 free, 1 contact, 2 loaded."""
    kind, cells = vtk_cells(block)
    points = block.points
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    grid = pv.UnstructuredGrid({_VTK[kind]: cells}, points)
    boundary = np.zeros(len(points))
    boundary[block.contact_nodes] = 1.0
    boundary[block.loaded_nodes] = 2.0
    grid.point_data["boundary"] = boundary
    return grid


_VTK = {
    "tetra": pv.CellType.TETRA,
    "hexahedron": pv.CellType.HEXAHEDRON,
    "triangle6": pv.CellType.QUADRATIC_TRIANGLE,
    "triangle": pv.CellType.TRIANGLE,
}


def _face_groups(surface):
    """1 (2) on the faces whose nodes are all contact (loaded) nodes, else 0."""
    values = surface.point_data["boundary"]
    faces = surface.faces
    groups, i = [], 0
    while i < len(faces):
        n = faces[i]
        own = values[faces[i + 1 : i + 1 + n]]
        groups.append(own[0] if np.all(own == own[0]) else 0)
        i += n + 1
    return np.array(groups)


def _lines(block, facets):
    ends = block.mesh.facets[:, facets].T
    points = np.column_stack([block.points, np.zeros(block.nnodes)])
    return pv.PolyData(points, lines=np.column_stack([np.full(len(ends), 2), ends]).ravel())


def shapes_picture(path):
    plotter = pv.Plotter(shape=(2, 2), off_screen=True, window_size=(1400, 1100))
    rgba = [[190, 190, 190, 255], [215, 60, 50, 255], [60, 100, 210, 255]]  # side, contact, top
    colours = pv.LookupTable(values=np.array(rgba, dtype=np.uint8))
    colours.scalar_range = (0, 2)
    for index, (title, shape) in enumerate(SHAPES):
        plotter.subplot(index // 2, index % 2)
        block = shape_block(shape)
        surface = _grid(block).extract_surface(algorithm="dataset_surface")
        surface.cell_data["boundary"] = _face_groups(surface)
        plotter.add_mesh(
            surface,
            scalars="boundary",
            preference="cell",
            cmap=colours,
            show_edges=True,
            edge_color="black",
            line_width=0.5,
            show_scalar_bar=False,
        )
        if shape.dim == 2:  # the boundaries are lines: drawn thick
            for facets, colour in ((block.contact_facets, "red"), (block.loaded_facets, "blue")):
                plotter.add_mesh(_lines(block, facets), color=colour, line_width=6)
        plotter.add_text(title, font_size=12)
        if shape.dim == 2:
            plotter.view_xy()
        else:
            plotter.view_vector((1.0, -1.6, -0.7), viewup=(0, 0, 1))  # from below: the contact
        plotter.show_axes()
    plotter.subplot(0, 0)
    plotter.add_text(
        "red: contact, blue: loaded (3D: the flat top, not seen from below), grey: side",
        position="lower_left",
        font_size=10,
    )
    plotter.screenshot(str(path))
    plotter.close()
    print(f"wrote {path}")


def loops_picture(path):
    sys.path.insert(0, str(ROOT / "examples"))
    import mindlin_3d

    result = mindlin_3d.main("small")
    shutil.copyfile(mindlin_3d.plot(result), path)
    print(f"wrote {path}")


def _small_png(path):
    """A 256-colour palette: a third of the size, the same look."""
    from PIL import Image

    with Image.open(path) as image:
        reduced = image.convert("RGB").quantize(256)
    reduced.save(path, optimize=True)


if __name__ == "__main__":
    IMG.mkdir(parents=True, exist_ok=True)
    for name, make in (("shapes.png", shapes_picture), ("fretting_loops.png", loops_picture)):
        make(IMG / name)
        _small_png(IMG / name)
