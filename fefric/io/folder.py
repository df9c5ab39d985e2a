"""The results folder of a run: a usable path, one run at a time, and whose it is.

:func:`fefric.run.run_scene` owns the folder (README, "Runs and folders"); this module
holds its checks:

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
from contextlib import contextmanager
from pathlib import Path

from fefric.errors import InputError

__all__ = ["make_folder", "folder_lock", "check_owner", "fefric_files", "output_file"]

#: The names a run writes in its folder (``clear_results`` removes them, nothing else).
RESULT_PATTERNS = (
    "step_*.vtu",
    "results.pvd",
    "history.csv",
    "checkpoint.json",
    "checkpoint_*.npz",
    "scene.toml",
    "counterface",
    "contact_face",
)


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
    return sorted({p.name for pattern in RESULT_PATTERNS for p in path.glob(pattern)})


def check_owner(path, same_scene, overwrite, scene_file=None, key="--out"):
    """A new run may write into ``path``: it holds no results, or the results of the same
    scene (``same_scene(saved_scene_path)`` is true), or ``overwrite`` is set. The run's
    own scene file (``scene_file``) is never replaced, even with ``overwrite``."""
    path = Path(path)
    saved = path / "scene.toml"
    if scene_file is not None and saved.exists() and saved.samefile(scene_file):
        raise InputError(
            key,
            str(path),
            "holds the scene file being run (scene.toml), which the run would replace with "
            "its validated copy; choose another folder, or give the scene file another name",
        )
    found = fefric_files(path)
    if not found or overwrite:
        return
    if saved.exists():
        if same_scene(saved):
            return
        what = "the results of another scene (its scene.toml differs)"
    else:
        what = f"files of a fefric run without its scene.toml ({', '.join(found[:3])})"
    raise InputError(
        key,
        str(path),
        f"holds {what}; --overwrite replaces them, --resume continues that run, or choose "
        "another --out",
    )


def output_file(path, key):
    """``path`` as a file to write: not a folder, in an existing, writable folder
    (checked before the work that produces it)."""
    path = Path(path)
    if path.is_dir():
        raise InputError(key, str(path), "is a folder; give a file name")
    parent = path.parent
    if not parent.is_dir():
        blocker = _first_file_above(path)
        if blocker is not None:
            raise InputError(key, str(path), f"lies under the file {blocker}, not a folder")
        raise InputError(key, str(path), f"its folder {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise InputError(key, str(path), f"its folder {parent} is not writable")
    return path
