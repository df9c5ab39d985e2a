"""The one owner of a run's results folder: held, started or reopened, and written step
by step.

A :class:`RunFolder` makes the folder (:func:`~fefric.io.folder.make_folder`), holds its
lock for the run (:func:`~fefric.io.folder.folder_lock`), checks whose results it holds
(:func:`~fefric.io.folder.check_owner`), clears an earlier run's files and saves the
scene (a new run), or removes a killed run's temporaries and drops the files of the steps
after the checkpoint (a resume), and records each converged step: its history row first,
then its fields, then its checkpoint, so that a kill between the files leaves no VTU
without its row and no checkpoint ahead of the fields it stands for. It computes nothing:
the row, the fields and the checkpoint come from the caller (:func:`fefric.run.run_scene`).

A file of the folder found damaged on resume is an :class:`~fefric.errors.InputError`
naming it (:func:`damaged`).
"""

import xml.etree.ElementTree as ET
from contextlib import contextmanager
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..fem.mesh import vtk_cells
from .contact_face import ContactFaceWriter
from .folder import (
    CHECKPOINT_FILE,
    CONTACT_FACE_FOLDER,
    COUNTERFACE_FOLDER,
    HISTORY_FILE,
    MESH_FILE,
    SCENE_FILE,
    SERIES_FILE,
    SERIES_FOLDERS,
    check_owner,
    folder_lock,
    make_folder,
)
from .output import (
    HistoryWriter,
    SeriesWriter,
    atomic_write,
    clear_results,
    read_checkpoint,
    remove_stale_temporaries,
    write_checkpoint,
)
from .series_check import drop_lost_steps

__all__ = ["RunFolder", "damaged"]


def damaged(out_dir, name, reason):
    """The InputError of a damaged file ``name`` of the folder ``out_dir``."""
    return InputError(
        "--resume",
        str(out_dir),
        f"its {name} is damaged ({reason}); it cannot be resumed (run the scene again "
        "with --overwrite)",
    )


class RunFolder:
    """The results folder ``path`` of one run, a new one or (``resume``) one to continue;
    its refusals name the option ``--out`` or ``--resume``."""

    def __init__(self, path, resume=False):
        self.path, self.resume = Path(path), bool(resume)
        self.key = "--resume" if resume else "--out"
        self.history = self.series = self.face = None
        self._compression = None

    @property
    def scene_file(self):
        """The path of the run's saved scene."""
        return self.path / SCENE_FILE

    @property
    def checkpoint_file(self):
        """The path of the checkpoint's index."""
        return self.path / CHECKPOINT_FILE

    @contextmanager
    def held(self):
        """Within the block the folder exists, can be written and is this run's (its
        lock); a folder made for a run that ends with nothing written is removed."""
        if self.resume and not self.path.is_dir():
            what = "is a file, not a results folder" if self.path.exists() else None
            raise InputError(self.key, str(self.path), what or "no such results folder")
        created = make_folder(self.path, self.key)
        try:
            with folder_lock(self.path, self.key):
                yield self
        except BaseException:
            if created and not any(self.path.iterdir()):
                self.path.rmdir()
            raise

    def check_owner(self, same_scene, overwrite, scene_file=None):
        """A new run may replace what the folder holds (:func:`fefric.io.folder.check_owner`)."""
        check_owner(self.path, same_scene, overwrite, scene_file, self.key)

    def start(self, scene_text, block, columns, compression):
        """A new run: an earlier run's files removed, ``scene_text`` saved as the scene,
        the writers opened (of the series of the ``block`` mesh and of its contact face;
        of the history's ``columns``; the VTU ``compression``)."""
        clear_results(self.path)
        self.save_scene(scene_text)
        if block.source is not None:  # a generated body: the mesh of the run
            mesh = block.source
            atomic_write(self.path / MESH_FILE, lambda tmp: Path(tmp).write_bytes(mesh))
        self._open(block, columns, compression)

    def save_scene(self, scene_text):
        """``scene_text`` saved as the run's scene (``scene.toml``)."""
        atomic_write(self.scene_file, lambda tmp: Path(tmp).write_text(scene_text, "utf-8"))

    def read_checkpoint(self):
        """(arrays, tree) of the last checkpoint, or None."""
        return read_checkpoint(self.path)

    def reopen(self, block, columns, compression, step):
        """A resume after ``step`` (the checkpoint's): a killed run's temporary files
        removed, the writers reopened (as in :meth:`start`), the rows and files of later
        steps dropped, and the entries of VTU files gone or cut short
        (:func:`~fefric.io.series_check.drop_lost_steps`). Returns the paths of those."""
        for folder in (self.path, *(self.path / name for name in SERIES_FOLDERS)):
            if folder.is_dir():
                remove_stale_temporaries(folder)
        try:
            self._open(block, columns, compression)
        except ET.ParseError as err:
            raise damaged(self.path, SERIES_FILE, err) from None
        except ValueError as err:  # the header of history.csv
            raise damaged(self.path, HISTORY_FILE, err) from None
        try:
            self.history.truncate_after(step)
        except (ValueError, IndexError) as err:
            raise damaged(self.path, HISTORY_FILE, err) from None
        self.series.truncate_after(step)
        self.face.truncate_after(step)
        track = self.path / COUNTERFACE_FOLDER
        if (track / SERIES_FILE).exists():
            try:
                writer = SeriesWriter(track, np.zeros((0, 3)), [], "quad")
            except ET.ParseError as err:
                raise damaged(self.path, f"{COUNTERFACE_FOLDER}/{SERIES_FILE}", err) from None
            writer.truncate_after(step)
        else:
            writer = None
        series = (self.series, self.face.series, writer)
        return [path for w in series if w is not None for path in drop_lost_steps(w)]

    def _open(self, block, columns, compression):
        cell_type, cells = vtk_cells(block)
        self._compression = compression
        self.series = SeriesWriter(self.path, block.points, cells, cell_type, compression)
        try:
            self.face = ContactFaceWriter(self.path, block, compression)
        except ET.ParseError as err:
            raise damaged(self.path, f"{CONTACT_FACE_FOLDER}/{SERIES_FILE}", err) from None
        self.history = HistoryWriter(self.path, columns)

    def record(self, step, time, row, fields=None, track=None, checkpoint=None, face=None):
        """A converged step's files, in order: its history ``row`` (fsynced with a
        checkpoint: the steps after the last one are recomputed on resume anyway), its
        ``fields`` (point data, on the block and on its contact face) or its ``face``
        fields alone (point data over the block's nodes, written at the face's), the
        counterface's wear ``track`` ((points, cells, cell type, depth)), the
        ``checkpoint`` ((arrays, tree), the tree with ``"step"``)."""
        self.history.append(row, sync=checkpoint is not None)
        if fields is not None:
            self.series.write_step(step, time, fields)
            self.face.write_step(step, time, fields)
        elif face is not None:
            self.face.write_step(step, time, face)
        if track is not None and len(track[1]):
            points, cells, kind, depth = track
            writer = SeriesWriter(
                self.path / COUNTERFACE_FOLDER, points, cells, kind, self._compression
            )
            writer.write_step(step, time, {"counterface_wear_depth": depth})
        if checkpoint is not None:
            write_checkpoint(self.path, *checkpoint)
