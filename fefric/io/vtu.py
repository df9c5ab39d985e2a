"""VTU files of one mesh: VTK's XML unstructured grid with its arrays appended raw.

A step's file is the XML header (the arrays' names, types and byte offsets), then
``<AppendedData encoding="raw">`` with each array as a UInt64 byte count and its bytes
(or, compressed, VTK's block header and the zlib or lzma stream): no base64, no XML
parsing of the data. The mesh (points, connectivity, offsets, cell types) is the same
in every step of a series, so :class:`VtuMesh` encodes and compresses it once; a step
then costs the encoding of its point data only. ParaView reads these files (VTK's own
reader, ``vtkXMLUnstructuredGridReader``), and so does meshio (BENCHMARKS.md gives the
sizes and times of each compression).
"""

import lzma
import zlib

import numpy as np
from meshio._vtk_common import meshio_to_vtk_type

__all__ = ["VtuMesh", "COMPRESSORS"]

#: compression of the arrays (``output.compression``): VTK's compressor and the function
COMPRESSORS = {
    "zlib": ("vtkZLibDataCompressor", lambda data: zlib.compress(data, 1)),
    "lzma": ("vtkLZMADataCompressor", lambda data: lzma.compress(data, preset=0)),
    "none": (None, None),
}
_TYPES = {
    np.dtype(np.float64): "Float64",
    np.dtype(np.float32): "Float32",
    np.dtype(np.int64): "Int64",
    np.dtype(np.int32): "Int32",
    np.dtype(np.uint8): "UInt8",
}


def _array(values):
    """``values`` as a C-contiguous little-endian array of one of VTK's types; a 1D array
    is one component per point, a 2D one its columns as components."""
    a = np.asarray(values)
    if a.dtype == np.bool_:
        a = a.astype(np.uint8)
    elif a.dtype.kind in "iu" and a.dtype not in _TYPES:
        a = a.astype(np.int64)
    elif a.dtype.kind == "f" and a.dtype not in _TYPES:
        a = a.astype(np.float64)
    return np.ascontiguousarray(a.astype(a.dtype.newbyteorder("<"), copy=False))


class VtuMesh:
    """The VTU files of one mesh with its arrays ``compression``-ed (:data:`COMPRESSORS`).

    Parameters
    ----------
    points : (n, 3) float array
    cells : (m, k) int array, one cell type
    cell_type : meshio's name of it (``"hexahedron"``, ``"quad"``, ``"line"``, ...)
    compression : a key of :data:`COMPRESSORS`
    """

    def __init__(self, points, cells, cell_type, compression="zlib"):
        self.compressor, self._compress = COMPRESSORS[compression]
        cells = np.asarray(cells, dtype=np.int64)
        cells = cells.reshape(len(cells), -1) if cells.size else cells.reshape(0, 0)
        self.n_points, self.n_cells = len(points), len(cells)
        offsets = np.arange(1, self.n_cells + 1, dtype=np.int64) * cells.shape[1]
        types = np.full(self.n_cells, meshio_to_vtk_type[cell_type], dtype=np.uint8)
        self._mesh = [  # (XML of the array before its offset, its encoded bytes)
            ("<Points>\n", None),
            self._entry(None, np.asarray(points, dtype=np.float64)),
            ("</Points>\n<Cells>\n", None),
            self._entry("connectivity", cells.ravel()),
            self._entry("offsets", offsets),
            self._entry("types", types),
            ("</Cells>\n", None),
        ]

    def _block(self, data):
        """The appended bytes of one array: its byte count, or VTK's header of one
        compressed block (1, size, size, compressed size), then the data."""
        if self._compress is None:
            return np.uint64(len(data)).tobytes() + data
        packed = self._compress(data)
        header = np.array([1, len(data), len(data), len(packed)], dtype="<u8")
        return header.tobytes() + packed

    def _entry(self, name, values):
        a = _array(values)
        named = "" if name is None else f' Name="{name}"'
        if a.ndim > 1:  # one component is VTK's default (and meshio's 1D array)
            named += f' NumberOfComponents="{a.shape[1]}"'
        tag = (
            f'<DataArray type="{_TYPES[a.dtype]}"{named} format="appended" offset="{{offset}}"/>\n'
        )

        return tag, self._block(a.tobytes())

    def encode(self, point_data, cell_data=None):
        """The bytes of the VTU file of the mesh with ``point_data`` and ``cell_data``
        (name → array of one row per point, per cell)."""
        entries = [("<PointData>\n", None)]
        entries += [self._entry(name, values) for name, values in point_data.items()]
        entries += [("</PointData>\n<CellData>\n", None)]
        entries += [self._entry(name, values) for name, values in (cell_data or {}).items()]
        entries += [("</CellData>\n", None), *self._mesh]
        compressor = f' compressor="{self.compressor}"' if self.compressor else ""
        xml = [
            '<?xml version="1.0"?>\n<VTKFile type="UnstructuredGrid" version="1.0" '
            f'byte_order="LittleEndian" header_type="UInt64"{compressor}>\n<UnstructuredGrid>\n'
            f'<Piece NumberOfPoints="{self.n_points}" NumberOfCells="{self.n_cells}">\n'
        ]
        # the data in the reverse of the XML's order: meshio's reader (5.3) finds an array
        # by its offset after rewriting the offsets of those before it, and one of those
        # can then equal a later array's (it would take the wrong array); in reverse order
        # the array sought comes first in the XML
        blocks = [block for _, block in entries if block is not None][::-1]
        offsets = np.concatenate([[0], np.cumsum([len(b) for b in blocks])])[::-1][1:]
        arrays = iter(offsets)
        for tag, block in entries:
            xml.append(tag if block is None else tag.replace("{offset}", str(next(arrays))))
        xml.append('</Piece>\n</UnstructuredGrid>\n<AppendedData encoding="raw">\n_')
        return b"".join([("".join(xml)).encode(), *blocks, b"\n</AppendedData>\n</VTKFile>\n"])
