"""The sweep's folder on the client: one ordinary run folder per variant.

``DIR/`` holds ``sweep.toml`` (the sweep, its base scene inlined), ``summary.csv`` and
one folder per variant, ``DIR/<variant>/``, with the run's files (history.csv, VTU
series, checkpoint, ``scene.toml``) and ``sweep.json``: the variant's summary row,
written last, when its run has been published. Only the client writes these folders;
workers write into scratch folders (:mod:`fefric.sweeps.task`).

A variant is finished when its ``sweep.json`` says "ok" and its ``scene.toml`` is the
variant's scene; ``--resume`` skips exactly those.
"""

import json
import os
import shutil
import uuid
from pathlib import Path

from fefric.errors import InputError
from fefric.io.folder import CHECKPOINT_FILE, SCENE_FILE
from fefric.io.output import atomic_write, clear_results
from fefric.io.scene import scene_from_dict, scene_to_dict
from fefric.io.toml_writer import dumps
from fefric.validate import read_toml

from .task import SCRATCH_NAME, TOKEN_NAME

__all__ = [
    "check_free",
    "prepare",
    "is_finished",
    "start_variant",
    "publish",
    "write_record",
    "read_record",
    "RECORD_NAME",
]

RECORD_NAME = "sweep.json"
SUMMARY_NAME = "summary.csv"
SPEC_NAME = "sweep.toml"


def _write_text(path, text):
    def write(tmp):
        Path(tmp).write_text(text, encoding="utf-8")

    atomic_write(path, write)


def check_free(out_dir, resume, record=None):
    """Refuse (InputError) a new sweep into a folder that holds an earlier one: nothing
    is overwritten; ``resume`` continues it, if it is the same sweep (``record``, the
    sweep table of :func:`prepare`, is the folder's ``sweep.toml``)."""
    out_dir = Path(out_dir)
    earlier = [n for n in (SUMMARY_NAME, SPEC_NAME) if (out_dir / n).exists()]
    if earlier and not resume:
        raise InputError(
            "--out",
            str(out_dir),
            f"holds an earlier sweep ({earlier[0]}); add --resume to continue it "
            "(finished variants are kept), or choose another folder",
        )
    saved = out_dir / SPEC_NAME
    if resume and record is not None and saved.exists() and not _same_sweep(saved, record):
        raise InputError(
            "--out",
            str(out_dir),
            f"holds another sweep ({saved} differs from this one: its base scene, mode or "
            "parameters); resume it with its own sweep file, or choose another folder",
        )


def _same_sweep(saved, record):
    """Whether the folder's ``sweep.toml`` is the sweep table ``record``."""
    try:
        return read_toml(saved) == json.loads(json.dumps(record))
    except InputError:
        return False


def prepare(out_dir, record):
    """Make ``out_dir`` ready for a sweep; return the token workers recognise it by.

    ``record`` is the sweep table saved as ``sweep.toml``.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    # attempts interrupted in an earlier session are rerun from their start
    shutil.rmtree(out_dir / SCRATCH_NAME, ignore_errors=True)
    token = uuid.uuid4().hex
    _write_text(out_dir / TOKEN_NAME, token)
    _write_text(out_dir / SPEC_NAME, dumps(record))
    return token


def read_record(folder):
    """The ``sweep.json`` of a variant folder, or None."""
    try:
        record = json.loads((Path(folder) / RECORD_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    # a record of another shape (damaged) is no record: the variant runs again
    if not isinstance(record, dict) or not isinstance(record.get("row"), dict):
        return None
    return record


def write_record(folder, record):
    """Write ``sweep.json`` (atomically): the variant is published."""
    _write_text(Path(folder) / RECORD_NAME, json.dumps(record, indent=1) + "\n")


def is_finished(out_dir, variant):
    """Whether ``DIR/<variant>`` holds a finished run of the variant's scene."""
    folder = Path(out_dir) / variant.id
    record = read_record(folder)
    if record is None or record.get("row", {}).get("status") != "ok":
        return False
    try:
        saved = scene_from_dict(read_toml(folder / SCENE_FILE))
    except InputError:
        return False
    return saved == variant.scene


def start_variant(out_dir, variant):
    """Before a variant is submitted: drop its old record, save its ``scene.toml``."""
    folder = Path(out_dir) / variant.id
    folder.mkdir(parents=True, exist_ok=True)
    (folder / RECORD_NAME).unlink(missing_ok=True)
    _write_text(folder / SCENE_FILE, dumps(scene_to_dict(variant.scene)))
    return folder


def _commit_order(paths):
    """The checkpoint's JSON last: it is the commit point of a checkpoint."""
    return sorted(paths, key=lambda p: Path(p).name == CHECKPOINT_FILE)


def publish(out_dir, result):
    """Move an attempt's run folder into ``DIR/<variant>/`` (replacing an earlier run's
    files there). Returns the variant's folder.

    The attempt's own ``scene.toml`` is left out: the client saved the variant's before
    submitting it, with the mesh file where the client has it (the worker's names its
    temporary copy).
    """
    folder = Path(out_dir) / result.variant
    folder.mkdir(parents=True, exist_ok=True)
    clear_results(folder)
    if result.scratch is not None:
        scratch = Path(result.scratch)
        files = [
            p.relative_to(scratch)
            for p in scratch.rglob("*")
            if p.is_file() and p.relative_to(scratch) != Path(SCENE_FILE)
        ]
        for rel in _commit_order(files):
            (folder / rel).parent.mkdir(parents=True, exist_ok=True)
            os.replace(scratch / rel, folder / rel)
        shutil.rmtree(scratch, ignore_errors=True)
    elif result.files:
        for rel in _commit_order(f for f in result.files if Path(f) != Path(SCENE_FILE)):
            data = result.files[rel]
            (folder / rel).parent.mkdir(parents=True, exist_ok=True)

            def write(tmp, data=data):
                Path(tmp).write_bytes(data)

            atomic_write(folder / rel, write)
    return folder


def finish(out_dir):
    """At the end of a sweep: the token and the scratch folders go."""
    out_dir = Path(out_dir)
    (out_dir / TOKEN_NAME).unlink(missing_ok=True)
    shutil.rmtree(out_dir / SCRATCH_NAME, ignore_errors=True)
