"""The resume of a run: its folder's saved scene and checkpoint checked against the scene
being resumed, and the files of the steps after the checkpoint dropped.

A damaged file is one :class:`~fefric.errors.InputError` naming it (key ``--resume``),
never a traceback; :meth:`fefric.run_stages.Run.restore` calls these in order.
"""

import json
import xml.etree.ElementTree as ET
import zipfile

import numpy as np

from .errors import InputError
from .io.output import (
    CHECKPOINT_NAME,
    SeriesWriter,
    last_history_step,
    read_checkpoint,
    remove_stale_temporaries,
)
from .io.scene import saved_scene_matches

__all__ = [
    "damaged",
    "check_saved_scene",
    "checked_checkpoint",
    "remove_temporaries",
    "drop_steps_after",
]


def damaged(out_dir, name, reason):
    """The InputError of a damaged file ``name`` of the folder ``out_dir``."""
    return InputError(
        "--resume",
        str(out_dir),
        f"its {name} is damaged ({reason}); it cannot be resumed (run the scene again "
        "with --overwrite)",
    )


def check_saved_scene(out_dir, saved, scene):
    """InputError unless the folder's saved scene file ``saved`` (if any) is ``scene``."""
    if saved.exists() and not saved_scene_matches(saved, scene):
        raise InputError(
            "--resume",
            str(out_dir),
            f"was run with another scene ({saved}); resume with that scene (or without "
            "a scene file) or choose a new --out",
        )


def checked_checkpoint(out_dir, n_steps, expected):
    """The checkpoint's (arrays, meta), checked against this run (InputError if it is
    missing, unreadable, or not of the scene's ``n_steps`` steps and of the array shapes
    ``expected``, a dict name → shape)."""
    index = out_dir / CHECKPOINT_NAME
    if not index.exists():
        raise InputError("--resume", str(out_dir), "has no checkpoint.json to resume from")
    try:
        content = json.loads(index.read_text(encoding="utf-8"))
        arrays_name, _ = str(content["arrays"]), content["meta"]["step"]
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise damaged(out_dir, CHECKPOINT_NAME, f"{type(err).__name__}: {err}") from None
    try:
        checkpoint = read_checkpoint(out_dir)
    except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile, EOFError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else err
        raise damaged(out_dir, str(arrays_name), f"{type(err).__name__}: {reason}") from None
    arrays, meta = checkpoint
    try:
        step = meta["step"]
        if not (isinstance(step, int) and 1 <= step <= n_steps):
            raise ValueError(f"step {step!r} is not a step of this scene, 1..{n_steps}")
        for name, shape in expected.items():
            if name not in arrays:
                raise ValueError(f"it has no array {name!r}")
            got = np.shape(arrays[name])
            # the counterface's wear grid grows with the track; the rest is per node
            growing = name.startswith("counterface_")
            if got != shape and not (growing and got[1:] == shape[1:]):
                raise ValueError(f"{name} has shape {got}, not {shape}")
        float(meta["time"]), list(meta["values"])
    except (ValueError, KeyError, TypeError) as err:
        raise damaged(out_dir, "checkpoint.json", err) from None
    history_end = last_history_step(out_dir)
    if history_end is None or history_end < step:
        raise damaged(
            out_dir,
            "history.csv",
            f"its rows end at step {history_end}, before the checkpoint's {step}",
        )
    return arrays, meta


def remove_temporaries(out_dir):
    """Remove the temporary files a killed run left (block, counterface, contact face)."""
    for folder in (out_dir, out_dir / "counterface", out_dir / "contact_face"):
        if folder.is_dir():
            remove_stale_temporaries(folder)


def drop_steps_after(out_dir, history, series, first):
    """Drop the history rows and written steps after ``first`` (the checkpoint's)."""
    try:
        history.truncate_after(first)
    except (ValueError, IndexError) as err:
        raise damaged(out_dir, "history.csv", err) from None
    series.truncate_after(first)
    if (out_dir / "counterface" / "results.pvd").exists():
        try:
            track = SeriesWriter(out_dir / "counterface", np.zeros((0, 3)), [], "quad")
        except ET.ParseError as err:
            raise damaged(out_dir, "counterface/results.pvd", err) from None
        track.truncate_after(first)
