"""Results on disk, written so that a kill at any moment leaves a readable series.

Every file is written to a temporary file in the same folder and moved into place
with ``os.replace`` (atomic on POSIX and Windows), after ``fsync``:

- ``step_00012.vtu``: the fields of one step (VTK XML, arrays appended raw:
  :mod:`fefric.io.vtu`);
- ``results.pvd``: the ParaView collection of the written steps and their times;
- ``history.csv``: one row per converged step, flushed per row and fsynced with each
  checkpoint;
- ``checkpoint.json`` + ``checkpoint_00012.npz``: the state to resume from. The JSON
  is written last and names its npz, so it is the commit point of a checkpoint.
"""

import csv
import io
import json
import os
import secrets
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from .folder import (
    CHECKPOINT_ARRAYS,
    CHECKPOINT_FILE,
    HISTORY_FILE,
    RESULT_PATTERNS,
    SERIES_FILE,
    SERIES_FOLDERS,
    TEMPORARY_PREFIX,
    checkpoint_arrays_file,
    step_file,
    step_of,
)
from .vtu import COMPRESSORS, VtuMesh

__all__ = [
    "COMPRESSIONS",
    "SeriesWriter",
    "HistoryWriter",
    "write_checkpoint",
    "read_checkpoint",
    "read_series",
    "read_pvd",
    "last_step",
    "last_history_step",
    "history_steps",
    "atomic_write",
    "remove_stale_temporaries",
    "clear_results",
    "step_file",
]

#: compression of the VTU data arrays (``output.compression``); "none" writes them raw
COMPRESSIONS = tuple(COMPRESSORS)


def _fsync_dir(folder):
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:  # e.g. Windows: directories cannot be opened
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def atomic_write(path, write, sync_folder=True):
    """Write ``path`` atomically: ``write(tmp_path)`` writes a temporary file, then it
    is fsynced and moved over ``path``, and the folder is fsynced (unless
    ``sync_folder`` is False: a later atomic write into the same folder does it for
    both). A leftover temporary file after a kill is named ``.tmp-*`` and is ignored by
    every reader.
    """
    path = Path(path)
    tmp = _new_temporary(path)
    try:
        write(tmp)
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException as err:
        if os.path.exists(tmp):
            os.remove(tmp)
        if isinstance(err, OSError) and err.errno is not None and not err.filename:
            # e.g. a full disk while numpy or meshio wrote the file: name the file
            raise OSError(err.errno, err.strerror or str(err), str(path)) from err
        raise
    if sync_folder:
        _fsync_dir(path.parent)


def _new_temporary(path):
    """A new empty file ``.tmp-<name>.<random>`` beside ``path``, with the permissions of
    an ordinary file (0666 less the umask, applied by the system), unlike mkstemp's 0600."""
    while True:
        tmp = path.parent / f"{TEMPORARY_PREFIX}{path.name}.{secrets.token_hex(4)}"
        try:
            os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            return str(tmp)
        except FileExistsError:
            continue


def _atomic_text(path, text):
    def write(tmp):
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            f.write(text)

    atomic_write(path, write)


def remove_stale_temporaries(out_dir):
    """Delete temporary files left by a killed run."""
    for p in Path(out_dir).glob(TEMPORARY_PREFIX + "*"):
        p.unlink(missing_ok=True)


def clear_results(out_dir):
    """Delete the files of an earlier run in ``out_dir`` and its series folders
    (``counterface/``, ``contact_face/``): only fefric's own names,
    :data:`fefric.io.folder.RESULT_PATTERNS`, and temporaries."""
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        return
    for folder in (out_dir, *(out_dir / name for name in SERIES_FOLDERS)):
        for pattern in (*RESULT_PATTERNS, TEMPORARY_PREFIX + "*"):
            for p in folder.glob(pattern):
                p.unlink(missing_ok=True)


def _pad3(points):
    points = np.asarray(points, dtype=float)
    if points.shape[1] == 3:
        return points
    return np.hstack([points, np.zeros((points.shape[0], 3 - points.shape[1]))])


def _pad_field(values, dim):
    """Arrays as ParaView reads them: 2D vectors (n, 2) → (n, 3); tensors (n, d, d) →
    (n, 9) row-major with zeros out of plane (ParaView's tensor layout)."""
    a = np.asarray(values)
    if dim == 2 and a.ndim == 2 and a.shape[1] == 2:
        return np.hstack([a, np.zeros((a.shape[0], 1), dtype=a.dtype)])
    if a.ndim == 3 and a.shape[1] == a.shape[2] and a.shape[1] in (2, 3):
        out = np.zeros((a.shape[0], 3, 3), dtype=a.dtype)
        out[:, : a.shape[1], : a.shape[2]] = a
        return out.reshape(a.shape[0], 9)
    return a


def read_pvd(out_dir):
    """The entries ``[(time, file name), ...]`` of ``out_dir/results.pvd`` ([] if none)."""
    path = Path(out_dir) / SERIES_FILE
    if not path.exists():
        return []
    root = ET.parse(path).getroot()
    return [(float(e.get("timestep")), e.get("file")) for e in root.iter("DataSet")]


def _pvd_text(entries):
    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
        "  <Collection>",
    ]
    for time, name in entries:
        lines.append(f'    <DataSet timestep="{time!r}" group="" part="0" file="{name}"/>')
    lines += ["  </Collection>", "</VTKFile>", ""]
    return "\n".join(lines)


class SeriesWriter:
    """A time series of VTU files with a ParaView collection (``results.pvd``).

    Parameters
    ----------
    out_dir : str or Path
        Folder (created if missing). An existing ``results.pvd`` is continued.
    mesh_points : (n, dim) array
        Undeformed node coordinates; 2D points are written with z = 0.
    cells : (n_cells, k) int array
        Connectivity of the cells.
    cell_type : str
        meshio cell type, e.g. ``"hexahedron"``, ``"quad"``, ``"tetra"``.
    compression : one of :data:`COMPRESSIONS`
        Of the data arrays, appended raw (:class:`fefric.io.vtu.VtuMesh`: the mesh is
        encoded once, a step encodes its point data only).
    """

    def __init__(self, out_dir, mesh_points, cells, cell_type, compression="zlib"):
        if compression not in COMPRESSIONS:
            raise ValueError(f"compression must be one of {COMPRESSIONS}, got {compression!r}")
        self.compression = compression
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        remove_stale_temporaries(self.out_dir)
        self.dim = np.asarray(mesh_points).shape[1]
        self.vtu = VtuMesh(_pad3(mesh_points), cells, cell_type, compression)
        self.entries = read_pvd(self.out_dir)

    def write_step(self, step, time, point_data, cell_data=None):
        """Write ``step_NNNNN.vtu`` with ``point_data`` and ``cell_data`` (name → one row
        per point, per cell) and add (or replace) it in ``results.pvd``."""
        name = step_file(step)
        data = self.vtu.encode(
            {k: _pad_field(v, self.dim) for k, v in point_data.items()},
            {k: _pad_field(v, self.dim) for k, v in (cell_data or {}).items()},
        )
        # the collection's write below fsyncs the folder for both files
        atomic_write(self.out_dir / name, lambda tmp: Path(tmp).write_bytes(data), False)
        self.entries = [e for e in self.entries if e[1] != name] + [(float(time), name)]
        _atomic_text(self.out_dir / SERIES_FILE, _pvd_text(self.entries))

    def drop(self, names):
        """Drop the entries of the files ``names`` from ``results.pvd`` (files a resume
        found gone or cut short, :mod:`fefric.io.series_check`)."""
        names = set(names)
        self.entries = [e for e in self.entries if e[1] not in names]
        _atomic_text(self.out_dir / SERIES_FILE, _pvd_text(self.entries))

    def truncate_after(self, step):
        """Drop the entries of steps after ``step`` (on resume) and their files."""
        keep = []
        for time, name in self.entries:
            s = step_of(name)
            if s is not None and s > step:
                (self.out_dir / name).unlink(missing_ok=True)
            else:
                keep.append((time, name))
        self.entries = keep
        _atomic_text(self.out_dir / SERIES_FILE, _pvd_text(self.entries))


def read_series(out_dir):
    """The written series as ``[(time, meshio.Mesh), ...]``, in the order of the PVD."""
    import meshio

    out_dir = Path(out_dir)
    return [(t, meshio.read(out_dir / name)) for t, name in read_pvd(out_dir)]


class HistoryWriter:
    """``history.csv``: one row per step, each flushed (and by default fsynced) before
    returning.

    Parameters
    ----------
    out_dir : str or Path
        Folder (created if missing).
    columns : sequence of str
        Column names; ``"step"`` should be one of them for :meth:`truncate_after`.
        An existing file must have the same header; its rows are kept.
    """

    def __init__(self, out_dir, columns):
        self.out_dir = Path(out_dir)
        self.out_dir.mkdir(parents=True, exist_ok=True)
        self.path = self.out_dir / HISTORY_FILE
        self.columns = list(columns)
        if self.path.exists() and self.path.stat().st_size > 0:
            with open(self.path, newline="", encoding="utf-8") as f:
                header = next(csv.reader(f), [])
            if header != self.columns:
                raise ValueError(
                    f"{self.path}: header {header} differs from the columns {self.columns}"
                )
        else:
            _atomic_text(self.path, self._line(self.columns))

    @staticmethod
    def _line(values):
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerow(values)
        return buf.getvalue()

    @staticmethod
    def _format(v):
        if isinstance(v, float | np.floating):
            return repr(float(v))
        if isinstance(v, np.integer):
            return str(int(v))
        return v

    def append(self, row, sync=True):
        """Append ``row`` (a dict; missing columns are left empty). The row reaches the
        operating system before this returns, so it survives a kill of the process;
        ``sync`` also fsyncs the file (it then survives a crash of the machine)."""
        unknown = set(row) - set(self.columns)
        if unknown:
            raise KeyError(f"history row has unknown columns {sorted(unknown)}")
        line = self._line([self._format(row.get(c, "")) for c in self.columns])
        try:
            with open(self.path, "a", encoding="utf-8", newline="") as f:
                f.write(line)
                f.flush()
                if sync:
                    os.fsync(f.fileno())
        except OSError as err:
            if err.filename or err.errno is None:
                raise
            raise OSError(err.errno, err.strerror, str(self.path)) from err

    def rows(self):
        """The rows as a list of dicts of strings."""
        with open(self.path, newline="", encoding="utf-8") as f:
            return list(csv.DictReader(f))

    def truncate_after(self, step):
        """Keep the header and the rows with ``step <= step`` (rewritten atomically).

        A last line cut short by a kill is dropped too.
        """
        with open(self.path, encoding="utf-8", newline="") as f:
            lines = f.read().splitlines(keepends=True)
        keep = [lines[0]]
        i_step = self.columns.index("step")
        for line in lines[1:]:
            if not line.endswith("\n"):
                break
            values = next(csv.reader([line]))
            if len(values) == len(self.columns) and int(values[i_step]) <= step:
                keep.append(line)
        _atomic_text(self.path, "".join(keep))


def write_checkpoint(out_dir, arrays, meta):
    """Write the arrays (npz) and ``meta`` (JSON, must contain ``"step"``) atomically.

    The npz is ``checkpoint_NNNNN.npz``; ``checkpoint.json`` names it and is replaced
    last, so a kill leaves the previous checkpoint intact. Older npz files are removed.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    step = int(meta["step"])
    name = checkpoint_arrays_file(step)
    arrays = {k: np.asarray(v) for k, v in arrays.items()}

    def write_npz(tmp):
        with open(tmp, "wb") as f:
            np.savez(f, **arrays)

    atomic_write(out_dir / name, write_npz)
    _atomic_text(out_dir / CHECKPOINT_FILE, json.dumps({"arrays": name, "meta": meta}, indent=1))
    for old in out_dir.glob(CHECKPOINT_ARRAYS):
        if old.name != name:
            old.unlink(missing_ok=True)


def read_checkpoint(out_dir):
    """``(arrays, meta)`` of the last checkpoint in ``out_dir``, or None if there is none."""
    path = Path(out_dir) / CHECKPOINT_FILE
    if not path.exists():
        return None
    index = json.loads(path.read_text(encoding="utf-8"))
    with np.load(Path(out_dir) / index["arrays"], allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    return arrays, index["meta"]


def last_step(out_dir):
    """The step a resume of ``out_dir`` starts after (its checkpoint, else the last row
    of history.csv), or None."""
    try:
        checkpoint = Path(out_dir) / CHECKPOINT_FILE
        if checkpoint.exists():
            return int(json.loads(checkpoint.read_text(encoding="utf-8"))["meta"]["step"])
    except (OSError, ValueError, KeyError, TypeError):  # TypeError: JSON of another shape
        return None
    return last_history_step(out_dir)


def history_steps(out_dir):
    """The step numbers of the rows of ``out_dir``'s history.csv, in the file's order
    (a row cut short, or without a step number, is not a step); [] if none."""
    try:
        history = Path(out_dir) / HISTORY_FILE
        if history.exists():
            lines = history.read_text(encoding="utf-8").splitlines(keepends=True)
            if lines and not lines[-1].endswith("\n"):
                lines.pop()  # a row cut short (a kill, a full disk) is not a step
            rows = csv.DictReader(lines)
            return [int(r["step"]) for r in rows if (r.get("step") or "").strip().isdigit()]
    except (OSError, ValueError, KeyError, UnicodeDecodeError):
        return []
    return []


def last_history_step(out_dir):
    """The last step with a row in ``out_dir``'s history.csv, or None. It may be after
    the checkpoint: checkpoints are written with the output steps only."""
    steps = history_steps(out_dir)
    return steps[-1] if steps else None
