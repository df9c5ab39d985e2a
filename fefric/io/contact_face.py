"""The contact face as a dataset of its own: ``DIR/contact_face/``.

A contact user looks at the face that touches the plane first, and on the whole block
the contact fields are zero away from it (a colour range from 0, side faces shaded by
the interpolation). The face series holds, at every written step, the contact
boundary's facets (lines in 2D, triangles or quadrilaterals in 3D) with the block's
point data at their nodes, and ``block_node``, each point's node number in the block's
series. It is written beside ``results.pvd`` with the same step numbers and times:
``contact_face/results.pvd``, ``contact_face/step_NNNNN.vtu``; with ``output.face_every``
below ``output.every`` also at the steps between, with the contact fields and the
displacement (no stress: that needs the interior's displacement, not solved there).
"""

from pathlib import Path

import numpy as np

from fefric.io.folder import CONTACT_FACE_FOLDER, SERIES_FILE
from fefric.io.output import SeriesWriter

__all__ = ["face_cells", "ContactFaceWriter"]

_CELL_TYPES = {2: "line", 3: "triangle", 4: "quad"}


def face_cells(block):
    """The contact face of a :class:`~fefric.fem.BlockMesh` as a mesh of its own.

    Returns ``(nodes, cells, cell_type)``: the block's node numbers of the face's points
    (sorted, ``block.contact_nodes``), the facets' connectivity in face point numbers
    and the meshio cell type (``line``, ``triangle``, ``quad``).

    >>> from fefric.fem import box_mesh
    >>> nodes, cells, kind = face_cells(box_mesh([1.0, 1.0, 1.0], [1, 1, 1], "hex1"))
    >>> nodes.tolist(), kind, sorted(cells[0].tolist())
    ([0, 1, 2, 3], 'quad', [0, 1, 2, 3])
    """
    # scikit-fem keeps a quadrilateral facet's nodes in cyclic order, as VTK draws it
    facets = block.mesh.facets[:, block.contact_facets].T
    nodes = np.asarray(block.contact_nodes)
    return nodes, np.searchsorted(nodes, facets), _CELL_TYPES[facets.shape[1]]


class ContactFaceWriter:
    """Writes the contact face series of a run: the point data of each written step at
    the face's nodes (:func:`face_cells`), and their block node numbers."""

    def __init__(self, out_dir, block, compression="zlib"):
        self.folder = Path(out_dir) / CONTACT_FACE_FOLDER
        self.nodes, self._cells, self._kind = face_cells(block)
        self._points, self._compression = block.points[self.nodes], compression
        # made at the first written step (a run without fields has no face folder), or now
        # when an earlier run's series is there to continue
        self.series = self._series() if (self.folder / SERIES_FILE).exists() else None

    def _series(self):
        return SeriesWriter(self.folder, self._points, self._cells, self._kind, self._compression)

    def write_step(self, step, time, point_data):
        """Write the face's part of the block's ``point_data`` at ``step``."""
        if self.series is None:
            self.series = self._series()
        data = {name: np.asarray(values)[self.nodes] for name, values in point_data.items()}
        data["block_node"] = self.nodes.astype(np.int64)
        self.series.write_step(step, time, data)

    def truncate_after(self, step):
        """Drop the steps after ``step`` (a resume)."""
        if self.series is not None:
            self.series.truncate_after(step)
