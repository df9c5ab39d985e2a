"""The VTU files of a series (fefric.io.vtu): arrays appended raw, the mesh encoded once.

Written the new way, every file reads back equal with meshio and with VTK's own reader
(the one ParaView uses), for every compression and whatever the arrays' sizes; a run's
folder (the block, its contact face, the counterface's track) opens in ParaView with
the values written (pvpython, where installed)."""

import json
import shutil
import subprocess

import meshio
import numpy as np
import pytest

from fefric.io.output import COMPRESSIONS, SeriesWriter, read_pvd, read_series
from fefric.io.scene import scene_from_dict
from fefric.run import run_scene


def _fields(rng, n, step):
    """Arrays of every kind a run writes, of sizes that vary with ``step`` when
    compressed (a share of zeros that grows with it)."""
    zeros = rng.random(n) < step / 10.0
    return {
        "displacement": np.where(zeros[:, None], 0.0, rng.standard_normal((n, 3))),
        "stress": rng.standard_normal((n, 6)),
        "von_mises": np.where(zeros, 0.0, rng.random(n)),
        "contact_status": rng.integers(0, 3, n).astype(np.int32),
        "block_node": np.arange(n, dtype=np.int64),
    }


def _vtk_read(path):
    """(points, connectivity, point data) by VTK's XML reader."""
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOXML import vtkXMLUnstructuredGridReader

    reader = vtkXMLUnstructuredGridReader()
    reader.SetFileName(str(path))
    reader.Update()
    grid = reader.GetOutput()
    data = grid.GetPointData()
    arrays = {
        data.GetArrayName(i): vtk_to_numpy(data.GetArray(i))
        for i in range(data.GetNumberOfArrays())
    }
    points = vtk_to_numpy(grid.GetPoints().GetData())
    return points, vtk_to_numpy(grid.GetCells().GetConnectivityArray()), arrays


@pytest.mark.parametrize("compression", COMPRESSIONS)
def test_a_series_reads_back_equal(tmp_path, compression):
    """Twelve steps of a mesh of 7 × 5 quadrilaterals, each with other data: meshio and
    VTK read every array back bit for bit (points, cells, scalars, vectors, the
    6-component stress, 32- and 64-bit integers)."""
    rng = np.random.default_rng(1)
    x, y = np.meshgrid(np.arange(8.0), np.arange(6.0), indexing="ij")
    points = np.column_stack([x.ravel(), y.ravel()])
    quads = np.array(
        [
            [6 * i + j, 6 * i + 6 + j, 6 * i + 7 + j, 6 * i + 1 + j]
            for i in range(7)
            for j in range(5)
        ]
    )
    writer = SeriesWriter(tmp_path, points, quads, "quad", compression)
    written = {}
    for step in range(1, 13):
        written[step] = _fields(rng, len(points), step)
        writer.write_step(step, 0.5 * step, written[step])
    series = read_series(tmp_path)
    assert [t for t, _ in series] == [0.5 * step for step in written]
    padded = np.column_stack([points, np.zeros(len(points))])
    for (_, mesh), (step, fields) in zip(series, written.items(), strict=True):
        np.testing.assert_array_equal(mesh.points, padded)
        np.testing.assert_array_equal(mesh.cells_dict["quad"], quads)
        vtk_points, connectivity, vtk_arrays = _vtk_read(tmp_path / f"step_{step:05d}.vtu")
        np.testing.assert_array_equal(vtk_points, padded)
        np.testing.assert_array_equal(connectivity, quads.ravel())
        for name, values in fields.items():
            for read in (mesh.point_data[name], vtk_arrays[name]):
                assert read.dtype == values.dtype
                np.testing.assert_array_equal(read, values)


def test_compression_shrinks_the_files_of_a_run_not_their_data(tmp_path):
    """The same run with each compression: equal data, zlib and lzma files smaller."""
    sizes, data = {}, {}
    for compression in COMPRESSIONS:
        out = tmp_path / compression
        run_scene(_scene(compression), out)
        sizes[compression] = sum(p.stat().st_size for p in out.rglob("step_*.vtu"))
        data[compression] = read_series(out)[-1][1].point_data
    assert max(sizes["lzma"], sizes["zlib"]) < 0.8 * sizes["none"]
    for compression in ("zlib", "lzma"):
        for name, values in data["none"].items():
            np.testing.assert_array_equal(data[compression][name], values)


def _scene(compression, steps=3, **output):
    """A small 3D block with friction and wear, part of it on the counterface; ``output``:
    more keys of its ``[output]``."""
    return scene_from_dict(
        {
            "mesh": {"box": [1.0, 1.0, 0.5], "cells": [4, 4, 2]},
            "friction": {"limit": "elliptic", "c1": 0.3, "c2": 0.2},
            "wear": {"gamma": 0.01, "q": 1.0, "counterface_fraction": 0.5},
            "load": [
                {"steps": 1, "displacement": [0.0, 0.0, -0.01]},
                {"steps": steps, "displacement": [0.1, 0.0, -0.01]},
            ],
            "output": {"compression": compression, **output},
        }
    )


PVPYTHON_SCRIPT = """
import json, sys
import numpy as np
from paraview import servermanager
from paraview.simple import OpenDataFile
from vtkmodules.util.numpy_support import vtk_to_numpy

out = {}
for pvd in sys.argv[1:-1]:
    reader = OpenDataFile(pvd)
    reader.UpdatePipelineInformation()
    steps = []
    for time in reader.TimestepValues:
        reader.UpdatePipeline(time)
        grid = servermanager.Fetch(reader)
        data = grid.GetPointData()
        arrays = {
            data.GetArrayName(i): vtk_to_numpy(data.GetArray(i)).tolist()
            for i in range(data.GetNumberOfArrays())
        }
        steps.append({"time": time, "cells": grid.GetNumberOfCells(), "arrays": arrays})
    out[pvd] = steps
with open(sys.argv[-1], "w") as f:
    json.dump(out, f)
"""


@pytest.mark.parametrize(
    "compression, output",
    [*((c, {}) for c in COMPRESSIONS), ("zlib", {"every": 3, "face_every": 1})],
)
def test_a_run_folder_opens_in_paraview(tmp_path, compression, output):
    """ParaView (pvpython) opens each series of a run's folder, the block's, the contact
    face's and the counterface's, at every step, with the values written there; so it
    does with the face written at steps between outputs, without the stress there."""
    pvpython = shutil.which("pvpython")
    if pvpython is None:
        pytest.skip("pvpython (Debian: apt-get install paraview python3-paraview) is not installed")
    out = tmp_path / "run"
    run_scene(_scene(compression, steps=4, **output), out)
    if output:  # the face at each of the 5 steps, the block at steps 3 and 5
        assert len(read_pvd(out / "contact_face")) == 5 and len(read_pvd(out)) == 2
    collections = [
        out / "results.pvd",
        out / "contact_face/results.pvd",
        out / "counterface/results.pvd",
    ]
    script, result = tmp_path / "open.py", tmp_path / "seen.json"
    script.write_text(PVPYTHON_SCRIPT)
    proc = subprocess.run(
        ["xvfb-run", "-a", pvpython, str(script), *map(str, collections), str(result)]
        if shutil.which("xvfb-run")
        else [
            pvpython,
            "--force-offscreen-rendering",
            str(script),
            *map(str, collections),
            str(result),
        ],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    seen = json.loads(result.read_text())
    for pvd in collections:
        written = read_series(pvd.parent)
        assert len(seen[str(pvd)]) == len(written) == len(read_pvd(pvd.parent)) >= 2
        for step, (time, mesh) in zip(seen[str(pvd)], written, strict=True):
            assert step["time"] == pytest.approx(time)
            assert step["cells"] == sum(len(c.data) for c in mesh.cells)
            assert set(step["arrays"]) == set(mesh.point_data)
            for name, values in mesh.point_data.items():
                np.testing.assert_array_equal(
                    np.array(step["arrays"][name]).reshape(values.shape), values
                )


def test_meshio_reads_every_step_of_a_run(tmp_path):
    """The files of a run (the counterface's track grows from step to step, so its mesh
    differs per file) read with meshio.read one by one."""
    out = tmp_path / "run"
    run_scene(_scene("zlib", steps=5), out)
    for folder in (out, out / "contact_face", out / "counterface"):
        for _, name in read_pvd(folder):
            mesh = meshio.read(folder / name)
            assert len(mesh.points) > 0 and mesh.point_data
