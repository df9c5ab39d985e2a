"""What ``fefric plot`` reads from a results folder, checked: the written steps of
``results.pvd``, a step's VTU files (the block's and its contact face's), and the plane
of ``scene.toml``. A damaged or missing file is an :class:`~fefric.errors.InputError`
naming it, never a traceback or a screen of VTK errors.
"""

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from fefric.errors import InputError
from fefric.io.folder import (
    CONTACT_FACE_FOLDER,
    COUNTERFACE_FOLDER,
    SCENE_FILE,
    SERIES_FILE,
    STEP_FILES,
    step_of,
)
from fefric.validate import Shown, check_table

__all__ = ["WrittenStep", "written_steps", "read_vtu", "plane_basis", "series_kind"]


class WrittenStep:
    """One ``DataSet`` of ``results.pvd``: the step number, its time and VTU file."""

    def __init__(self, number, time, name):
        self.number, self.time, self.name = number, time, name


def _damaged(path, reason):
    return InputError(str(path), Shown("damaged"), reason)


def written_steps(out_dir):
    """The written steps of ``out_dir/results.pvd``, in its order (at least one)."""
    path = Path(out_dir) / SERIES_FILE
    if not path.is_file():
        raise InputError("DIR", str(out_dir), f"has no {SERIES_FILE} (not a fefric results folder)")
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as err:
        raise _damaged(path, f"not a ParaView collection ({err})") from None
    steps = []
    for entry in root.iter("DataSet"):
        name, time = entry.get("file"), entry.get("timestep")
        number = step_of(name or "")
        if number is None:
            raise _damaged(path, f"a DataSet's file is {name!r}, not {STEP_FILES}")
        try:
            value = float(time)
        except (TypeError, ValueError):
            raise _damaged(path, f"{name} has the timestep {time!r}, not a number") from None
        steps.append(WrittenStep(number, value, name))
    if not steps:
        raise InputError(str(path), Shown("no steps"), "lists no written step")
    return steps


def read_vtu(path):
    """A written VTU as a pyvista mesh. meshio reads it (a damaged file is a Python
    error there, where VTK's reader prints errors and returns an empty mesh)."""
    import meshio
    import pyvista

    path = Path(path)
    if not path.exists():
        raise InputError(str(path), Shown("missing"), f"listed in {SERIES_FILE}, but no such file")
    if not path.is_file():
        raise InputError(
            str(path), Shown("not a file"), f"listed in {SERIES_FILE}, must be a VTU file"
        )
    try:  # the VTU reader itself: meshio.read prints and exits where it fails
        mesh = meshio.vtu.read(str(path))
    except Exception as err:  # meshio raises many kinds for a cut or foreign file
        raise _damaged(
            path, f"cannot be read as a VTU file ({type(err).__name__}: {err})"
        ) from None
    if len(mesh.points) == 0 or not mesh.cells:
        raise _damaged(path, "has no points or no cells")
    return pyvista.from_meshio(mesh)


def series_kind(out_dir):
    """ "block" (a run folder), "face" (its ``contact_face/``) or "counterface" (its
    ``counterface/``): the series of ``out_dir``, by its folder's name."""
    name = Path(out_dir).resolve().name
    return {CONTACT_FACE_FOLDER: "face", COUNTERFACE_FOLDER: "counterface"}.get(name, "block")


def plane_basis(out_dir, dim):
    """The plane's unit normal n and tangent t1 (3 components each) from the run's
    ``scene.toml`` (the folder's, or its parent's for a counterface or face series), as
    the run had them (:func:`fefric.contact.plane.tangent_basis`); the default plane
    where the folder has no scene.toml."""
    from fefric.contact.plane import tangent_basis
    from fefric.io.scene_settings import plane_settings
    from fefric.validate import read_toml

    out_dir = Path(out_dir)
    run_dir = out_dir.parent if series_kind(out_dir) != "block" else out_dir
    scene_file = run_dir / SCENE_FILE
    if scene_file.is_file():
        try:
            plane = check_table(read_toml(scene_file).get("plane", {}), "plane")
            normal = np.asarray(plane_settings(plane, dim).normal)
        except InputError as err:
            raise err.in_file(str(scene_file)) from None
    else:
        normal = np.eye(dim)[-1]
    t1 = tangent_basis(normal)[0]
    return np.pad(normal, (0, 3 - dim)), np.pad(t1, (0, 3 - dim))
