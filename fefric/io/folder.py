"""The results folder of a run: its file names, a usable path, one run at a time, and
whose it is.

The names of everything a run writes into its folder are given here and nowhere else
(:data:`SCENE_FILE` ... :func:`step_file`). :class:`fefric.io.run_folder.RunFolder` owns
the folder (README, "Runs and folders") with this module's checks:

- :func:`make_folder`: the path is a folder that can be written (created if missing);
- :func:`folder_lock`: a run holds an exclusive lock on the folder (``flock`` on the
  folder itself, released by the system when the process ends, also by kill -9), so a
  second run into the same folder stops at once instead of mixing their files;
- :func:`check_owner`: a new run replaces only a run of the same scene, unless told to
  overwrite, and never the scene file it was started from.

Every refusal is an :class:`~fefric.errors.InputError` naming the option (``--out`` or
``--resume``) and the folder.
"""

import errno
import os
import re
from contextlib import contextmanager
from pathlib import Path

from fefric.errors import InputError

__all__ = [
    "SCENE_FILE",
    "HISTORY_FILE",
    "SERIES_FILE",
    "CHECKPOINT_FILE",
    "MESH_FILE",
    "COUNTERFACE_FOLDER",
    "CONTACT_FACE_FOLDER",
    "SERIES_FOLDERS",
    "TEMPORARY_PREFIX",
    "STEP_FILES",
    "CHECKPOINT_ARRAYS",
    "RESULT_PATTERNS",
    "step_file",
    "step_of",
    "checkpoint_arrays_file",
    "make_folder",
    "folder_lock",
    "check_owner",
    "fefric_files",
    "output_file",
]

#: the validated scene of the run
SCENE_FILE = "scene.toml"
#: one row per converged step
HISTORY_FILE = "history.csv"
#: the ParaView collection of the written steps
SERIES_FILE = "results.pvd"
#: the checkpoint's index, written last: it names the checkpoint's arrays
CHECKPOINT_FILE = "checkpoint.json"
#: the Gmsh file of a generated body (``mesh.shape``): the run's mesh, made again from the
#: scene on resume
MESH_FILE = "mesh.msh"
#: the counterface's wear track: a series of its own
COUNTERFACE_FOLDER = "counterface"
#: the contact face alone: a series of its own (:mod:`fefric.io.contact_face`)
CONTACT_FACE_FOLDER = "contact_face"
#: the folders of series of their own beside the block's
SERIES_FOLDERS = (COUNTERFACE_FOLDER, CONTACT_FACE_FOLDER)
#: a file being written (atomically), ignored by every reader
TEMPORARY_PREFIX = ".tmp-"
#: the VTU files of the steps (:func:`step_file`)
STEP_FILES = "step_*.vtu"
#: the checkpoints' arrays (:func:`checkpoint_arrays_file`)
CHECKPOINT_ARRAYS = "checkpoint_*.npz"
#: the files of a run's results in a folder (clearing removes these, nothing else)
RESULT_PATTERNS = (
    STEP_FILES,
    SERIES_FILE,
    HISTORY_FILE,
    CHECKPOINT_FILE,
    CHECKPOINT_ARRAYS,
    MESH_FILE,
)


def step_file(step):
    """The VTU file name of a step, e.g. ``step_00012.vtu``."""
    return STEP_FILES.replace("*", f"{step:05d}")


def step_of(name):
    """The step of a VTU file name of :func:`step_file`, else None."""
    match = re.fullmatch(r"step_(\d+)\.vtu", name)
    return int(match.group(1)) if match else None


def checkpoint_arrays_file(step):
    """The npz file name of the checkpoint of a step, e.g. ``checkpoint_00012.npz``."""
    return CHECKPOINT_ARRAYS.replace("*", f"{step:05d}")


def _reason(err):
    return err.strerror or type(err).__name__


def _first_file_above(path):
    """The nearest existing ancestor of ``path`` that is not a folder, or None."""
    for parent in path.parents:
        if parent.exists():
            return None if parent.is_dir() else parent
    return None


def make_folder(path, key):
    """Create the folder ``path`` if missing; InputError (``key``) unless it is a folder
    this process can write. Returns True if it was created."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise InputError(key, str(path), "is a file, not a folder")
    blocker = _first_file_above(path)
    if blocker is not None:
        raise InputError(key, str(path), f"lies under the file {blocker}, which is not a folder")
    created = not path.exists()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(key, str(path), f"cannot be created: {_reason(err)}") from None
    if not os.access(path, os.W_OK | os.X_OK):
        raise InputError(key, str(path), "is not writable")
    return created


@contextmanager
def folder_lock(path, key):
    """Hold an exclusive lock on the folder ``path`` within the block; InputError (``key``)
    if another process holds it. Where the system has no ``flock`` (Windows), no lock."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    fd = os.open(path, os.O_RDONLY)
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            if err.errno not in (errno.EWOULDBLOCK, errno.EAGAIN, errno.EACCES):
                raise
            raise InputError(
                key,
                str(path),
                "is in use by another fefric run (it holds the folder's lock); wait for that "
                "run to end, or choose another folder",
            ) from None
        yield
    finally:
        os.close(fd)  # releases the lock


def fefric_files(path):
    """The entries of ``path`` with the names of a run's results (sorted names)."""
    path = Path(path)
    if not path.is_dir():
        return []
    patterns = (*RESULT_PATTERNS, SCENE_FILE, *SERIES_FOLDERS)
    return sorted({p.name for pattern in patterns for p in path.glob(pattern)})


def check_owner(path, same_scene, overwrite, scene_file=None, key="--out"):
    """A new run may write into ``path``: it holds no results, or the results of the same
    scene (``same_scene(saved_scene_path)`` is true), or ``overwrite`` is set. The run's
    own scene file (``scene_file``) is never replaced, even with ``overwrite``."""
    path = Path(path)
    saved = path / SCENE_FILE
    if scene_file is not None and saved.exists() and saved.samefile(scene_file):
        raise InputError(
            key,
            str(path),
            f"holds the scene file being run ({SCENE_FILE}), which the run would replace with "
            "its validated copy; choose another folder, or give the scene file another name",
        )
    found = fefric_files(path)
    if not found or overwrite:
        return
    if saved.exists():
        if same_scene(saved):
            return
        what = f"the results of another scene (its {SCENE_FILE} differs)"
    else:
        what = f"files of a fefric run without its {SCENE_FILE} ({', '.join(found[:3])})"
    raise InputError(
        key,
        str(path),
        f"holds {what}; --overwrite replaces them, --resume continues that run, or choose "
        "another --out",
    )


def output_file(path, key):
    """``path`` as a file to write: not a folder, in a writable folder, made if missing
    as every ``--out`` folder (checked before the work that produces it)."""
    path = Path(path)
    if path.is_dir():
        raise InputError(key, str(path), "is a folder; give a file name")
    parent = path.parent
    if not parent.is_dir():
        blocker = _first_file_above(path)
        if blocker is not None:
            raise InputError(key, str(path), f"lies under the file {blocker}, not a folder")
        make_folder(parent, key)
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(key, str(path), f"its folder {parent} is not writable")
    return path
