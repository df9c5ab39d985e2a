"""One variant on a worker: the task that Dask runs.

Everything the run needs travels with the task: the scene as a table and the bytes of
its mesh file (if any), which the worker writes to a private temporary folder. Each
attempt writes its run folder into a scratch folder of its own, so that a rerun after a
lost worker never shares files with the attempt it replaces:

- when the worker sees the sweep's folder (same machine, or a shared filesystem mounted
  at the same path, recognised by the token file :data:`TOKEN_NAME`), the scratch folder
  is ``DIR/.scratch/<variant>.<attempt>/`` and the client moves its files into place;
- otherwise it is a local temporary folder whose files come back in the task's result.

The task never raises for a failed run: a failure is a result with its message.
"""

import os
import shutil
import socket
import tempfile
import time
import uuid
from dataclasses import dataclass, field
from pathlib import Path

from fefric.errors import ConvergenceError, InputError

__all__ = ["VariantJob", "VariantResult", "run_variant", "TOKEN_NAME", "SCRATCH_NAME"]

TOKEN_NAME = ".sweep-token"
SCRATCH_NAME = ".scratch"


@dataclass(frozen=True)
class VariantJob:
    """What a worker needs to run one variant.

    scene : the variant's scene table (``scene_to_dict``; a mesh file by its client path)
    out_dir : the sweep's folder on the client; token : the contents of its token file
    write_vtu : write the VTU series (``run_scene(write=...)``)
    """

    variant: str
    scene: dict
    out_dir: str
    token: str
    write_vtu: bool = True


@dataclass
class VariantResult:
    """What came of one attempt: status "ok" or "failed" with its message.

    ``scratch`` is the scratch folder on the shared filesystem, or None when the run
    folder's files come back in ``files`` (relative path → bytes).
    """

    variant: str
    status: str
    message: str
    wall_s: float
    worker: str
    notes: list = field(default_factory=list)
    scratch: str | None = None
    files: dict | None = None


class _Notes:
    """Collects run_scene's messages (step cuts, warnings) instead of printing them."""

    def __init__(self):
        self.lines = []

    def message(self, text):
        self.lines.append(text)

    def update(self, *args, **kwargs):
        pass


def _worker_name():
    try:
        from distributed import get_worker

        return get_worker().address
    except (ImportError, ValueError):  # not on a Dask worker (a serial run)
        return f"{socket.gethostname()}:{os.getpid()}"


def _sees_sweep_folder(job):
    try:
        return (Path(job.out_dir) / TOKEN_NAME).read_text(encoding="utf-8") == job.token
    except OSError:
        return False


def _scene(job, mesh, tmp):
    """The validated scene, its mesh file written to ``tmp``."""
    from fefric.io.scene import scene_from_dict

    doc = dict(job.scene)
    if mesh is not None:
        name, data = mesh
        local = Path(tmp) / name
        local.write_bytes(data)
        doc["mesh"] = {**doc["mesh"], "file": str(local)}
    return scene_from_dict(doc)


def _kept(err, folder):
    """A failed run's message, as ``fefric run`` prints it: what failed and what is kept
    (in the variant's folder, where the client puts the run)."""
    if not err.last_step:
        return f"{err}; no step converged, nothing kept in {folder}"
    return f"{err}; results up to step {err.last_step} kept in {folder}"


def _collect(folder):
    """The files of a run folder, relative path → bytes."""
    folder = Path(folder)
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }


def _scratch(job, shared):
    """A new scratch folder of the attempt (see the module docstring)."""
    attempt = f"{job.variant}.{uuid.uuid4().hex[:12]}"
    if shared:
        scratch = Path(job.out_dir) / SCRATCH_NAME / attempt
        scratch.mkdir(parents=True)
        return scratch
    return Path(tempfile.mkdtemp(prefix=f"fefric-{attempt}-"))


def run_variant(job, mesh=None):
    """Run one variant; return a :class:`VariantResult` (never raises for the run).

    ``mesh`` is (file name, bytes) of the scene's mesh file, or None for a generated
    box (a separate argument, so that Dask can send it to each worker once).
    """
    from fefric.preflight import preflight
    from fefric.run import run_scene

    start = time.perf_counter()
    shared = _sees_sweep_folder(job)
    notes = _Notes()
    status, message, scratch = "ok", "", None
    with tempfile.TemporaryDirectory(prefix="fefric-mesh-") as tmp:
        try:
            scene = _scene(job, mesh, tmp)
            preflight(scene)  # what this worker must have, before its scratch folder
            scratch = _scratch(job, shared)
            run_scene(scene, scratch, progress=notes, write=job.write_vtu)
        except ConvergenceError as err:
            status, message = "failed", _kept(err, Path(job.out_dir) / job.variant)
        except InputError as err:
            status, message = "failed", str(err)
        except Exception as err:  # recorded as the variant's failure
            status, message = "failed", f"{type(err).__name__}: {err}"
    result = VariantResult(
        job.variant, status, message, time.perf_counter() - start, _worker_name(), notes.lines
    )
    if scratch is None:  # refused before its run
        pass
    elif shared:
        result.scratch = str(scratch)
    else:
        try:
            result.files = _collect(scratch)
        finally:
            shutil.rmtree(scratch, ignore_errors=True)
    return result
