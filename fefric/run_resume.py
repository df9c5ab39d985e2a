"""The resume of a run: its folder's saved scene and checkpoint checked against the scene
being resumed, the march state and the solvers' warm state restored from it, and the
files of the steps after it dropped.

A damaged file is one :class:`~fefric.errors.InputError` naming it (key ``--resume``),
never a traceback (:func:`fefric.io.run_folder.damaged`).
"""

import json
import zipfile

from .errors import InputError
from .io.codec import array_shapes, decode
from .io.folder import CHECKPOINT_FILE, HISTORY_FILE
from .io.output import last_history_step
from .io.run_folder import damaged
from .io.scene import saved_scene_matches
from .solve.march import MarchState

__all__ = ["check_saved_scene", "restore"]


def check_saved_scene(folder, scene):
    """InputError unless the folder's saved scene (if any) is ``scene``."""
    saved = folder.scene_file
    if saved.exists() and not saved_scene_matches(saved, scene):
        raise InputError(
            "--resume",
            str(folder.path),
            f"was run with another scene ({saved}); resume with that scene (or without "
            "a scene file) or choose a new --out",
        )


def restore(folder, scene, model, total_steps, start):
    """The march state of the folder's checkpoint, with the solvers' warm state given to
    ``model``; ``start`` is the state before the first step (the shapes the checkpoint's
    arrays must have), ``total_steps`` the plan's (estimated) number of steps. The caller
    then reopens the folder after the state's step (:meth:`fefric.io.run_folder.RunFolder.
    reopen`)."""
    check_saved_scene(folder, scene)
    arrays, tree = _read(folder)
    state = _checked_state(folder, arrays, tree, total_steps, start)
    model.restore_solvers(arrays)  # the same preconditioners: the same iterates
    return state


def _read(folder):
    """The checkpoint's (arrays, tree); InputError if it is missing or unreadable."""
    out_dir = folder.path
    if not folder.checkpoint_file.exists():
        raise InputError("--resume", str(out_dir), f"has no {CHECKPOINT_FILE} to resume from")
    try:
        content = json.loads(folder.checkpoint_file.read_text(encoding="utf-8"))
        arrays_name, _ = str(content["arrays"]), content["meta"]["step"]
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise damaged(out_dir, CHECKPOINT_FILE, f"{type(err).__name__}: {err}") from None
    try:
        return folder.read_checkpoint()
    except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile, EOFError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else err
        raise damaged(out_dir, arrays_name, f"{type(err).__name__}: {reason}") from None


def _checked_state(folder, arrays, tree, total_steps, start):
    """The MarchState of (arrays, tree), checked against this run: a step of the plan, the
    shapes of ``start``'s arrays, and history rows up to its step."""
    try:
        step = tree["step"]
        if not (isinstance(step, int) and 1 <= step <= total_steps):
            raise ValueError(f"step {step!r} is not a step of this scene, 1..{total_steps}")
        state = decode(MarchState, arrays, tree)
        _check_shapes(array_shapes(state), array_shapes(start))
    except (ValueError, KeyError, TypeError) as err:  # CodecError is a ValueError
        raise damaged(folder.path, CHECKPOINT_FILE, err) from None
    history_end = last_history_step(folder.path)
    if history_end is None or history_end < step:
        raise damaged(
            folder.path,
            HISTORY_FILE,
            f"its rows end at step {history_end}, before the checkpoint's {step}",
        )
    return state


def _check_shapes(found, expected):
    """ValueError unless each array of ``expected`` (path → shape) is in ``found`` with
    its shape; the counterface's wear grid grows with the track (its length is free)."""
    for name, shape in expected.items():
        if name not in found:
            raise ValueError(f"it has no array {name!r}")
        got = found[name]
        growing = name.rsplit(".", 1)[-1].startswith("counterface_")
        if got != shape and not (growing and got[1:] == shape[1:]):
            raise ValueError(f"{name} has shape {got}, not {shape}")
