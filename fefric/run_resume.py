"""The resume of a run: its folder's saved scene and checkpoint checked against the scene
being resumed, the march state and the solvers' warm state restored from it, and the
files of the steps after it dropped. A scene that is the saved one with further load
segments after its last (:func:`extends`) continues it: a finished run extended.

A damaged file is one :class:`~fefric.errors.InputError` naming it (key ``--resume``),
never a traceback (:func:`fefric.io.run_folder.damaged`).
"""

import json
import math
import re
import zipfile
from dataclasses import replace

from .errors import InputError
from .io.codec import array_shapes, decode
from .io.folder import CHECKPOINT_ARRAYS, CHECKPOINT_FILE, HISTORY_FILE
from .io.output import history_steps, last_history_step
from .io.run_folder import damaged
from .io.scene import load_scene, saved_scene_matches
from .run_history import columns
from .solve.march import MarchState

__all__ = ["check_saved_scene", "extends", "restore", "starts_again"]


def check_saved_scene(folder, scene):
    """Whether ``scene`` extends the folder's saved scene (:func:`extends`); InputError
    unless it is that scene (or there is none) or extends it."""
    saved = folder.scene_file
    if not saved.exists() or saved_scene_matches(saved, scene):
        return False
    try:
        earlier = load_scene(saved)
    except InputError as err:
        if err.key == "mesh.sha256":  # its mesh changed: clearer than "another scene"
            raise
        earlier = None
    if earlier is not None and extends(scene, earlier, folder.path):
        return True
    raise InputError(
        "--resume",
        str(folder.path),
        f"was run with another scene ({saved}); resume with that scene (or without a "
        "scene file), with that scene and further [[load]] segments after its last, or "
        "choose a new --out",
    )


def extends(scene, earlier, path):
    """Whether ``scene`` is ``earlier`` with further load segments after its last (its
    other tables the same): its steps begin with all of ``earlier``'s, so a run of
    ``earlier`` continues into them. InputError (naming the run's folder ``path``) for a
    scene with ``[cycles]`` (a segment
    added joins the cycle, which changes every computed cycle) and for segments whose
    history has other columns (a counterface that turns)."""
    n = len(earlier.loads)
    if len(scene.loads) <= n or replace(scene, loads=scene.loads[:n]) != earlier:
        return False
    if scene.cycles is not None:
        raise InputError(
            "--resume",
            str(path),
            "has a run of a scene with [cycles]; [[load]] segments after its last would "
            "join its cycle and change every computed cycle: run the longer scene in a new "
            "--out",
        )
    if columns(scene) != columns(earlier):
        added = sorted(set(columns(scene)) - set(columns(earlier)))
        raise InputError(
            "--resume",
            str(path),
            f"the [[load]] segments added need history columns the run has not "
            f"({', '.join(added)}): run the longer scene in a new --out",
        )
    return True


def starts_again(folder, scene):
    """Whether a resume of ``folder`` starts the run from its first step: the run stopped
    before its first checkpoint (an interrupt in the first steps), so nothing could be
    continued and nothing is lost by computing its steps again. The saved scene, if
    any, must be ``scene``."""
    if folder.checkpoint_file.exists():
        return False
    check_saved_scene(folder, scene)
    return True


def restore(folder, scene, model, total_steps, start):
    """(The march state of the folder's checkpoint, whether ``scene`` extends the saved
    one), the solvers' warm state given to ``model``; ``start`` is the state before the
    first step (the shapes the checkpoint's arrays must have), ``total_steps`` the plan's
    (estimated) number of steps. The caller then reopens the folder after the state's
    step (:meth:`fefric.io.run_folder.RunFolder.reopen`) and, for an extended scene, saves
    it as the run's."""
    extended = check_saved_scene(folder, scene)
    arrays, tree = _read(folder)
    state = _checked_state(folder, arrays, tree, total_steps, start)
    model.restore_solvers(arrays)  # the same preconditioners: the same iterates
    return state, extended


def _read(folder):
    """The checkpoint's (arrays, tree); InputError if it is missing or unreadable."""
    out_dir = folder.path
    if not folder.checkpoint_file.exists():
        raise InputError("--resume", str(out_dir), f"has no {CHECKPOINT_FILE} to resume from")
    try:
        content = json.loads(folder.checkpoint_file.read_text(encoding="utf-8"))
        arrays_name = _index_arrays(content)
    except (OSError, ValueError, KeyError, TypeError) as err:
        raise damaged(out_dir, CHECKPOINT_FILE, f"{type(err).__name__}: {err}") from None
    try:
        return folder.read_checkpoint()
    except (OSError, ValueError, KeyError, TypeError, zipfile.BadZipFile, EOFError) as err:
        reason = err.strerror if isinstance(err, OSError) and err.strerror else err
        raise damaged(out_dir, arrays_name, f"{type(err).__name__}: {reason}") from None


#: a checkpoint's arrays file of the folder (a name, not a path elsewhere)
_ARRAYS_NAME = re.escape(CHECKPOINT_ARRAYS).replace(r"\*", r"\d+")


def _index_arrays(content):
    """The npz file named by the checkpoint's index ``content`` (its JSON), checked: a
    table of ``arrays`` (a checkpoint file of this folder) and ``meta`` (a table)."""
    if not isinstance(content, dict) or not isinstance(content.get("meta"), dict):
        raise ValueError(f"not a table of 'arrays' and 'meta' (found {type(content).__name__})")
    name = content.get("arrays")
    if not (isinstance(name, str) and re.fullmatch(_ARRAYS_NAME, name)):
        raise ValueError(f"arrays = {name!r} is not a checkpoint file of the folder")
    return name


def _checked_state(folder, arrays, tree, total_steps, start):
    """The MarchState of (arrays, tree), checked against this run: a step of the plan, the
    shapes of ``start``'s arrays, and history rows up to its step."""
    try:
        step = tree["step"]
        if not (isinstance(step, int) and 1 <= step <= total_steps):
            raise ValueError(f"step {step!r} is not a step of this scene, 1..{total_steps}")
        state = decode(MarchState, arrays, tree)
        _check_shapes(array_shapes(state), array_shapes(start))
        if not math.isfinite(state.time):
            raise ValueError(f"its time {state.time!r} is not a number")
    except (ValueError, KeyError, TypeError) as err:  # CodecError is a ValueError
        raise damaged(folder.path, CHECKPOINT_FILE, err) from None
    _check_history_rows(folder, step)
    return state


def _check_history_rows(folder, step):
    """history.csv holds the rows of steps 1 … ``step`` (the checkpoint's), each once and
    in order (the rows after it are dropped by the resume); else it is damaged."""
    history_end = last_history_step(folder.path)
    if history_end is None or history_end < step:
        raise damaged(
            folder.path,
            HISTORY_FILE,
            f"its rows end at step {history_end}, before the checkpoint's {step}",
        )
    steps = [s for s in history_steps(folder.path) if s <= step]
    if steps != list(range(1, step + 1)):
        wrong = next((i for i, s in enumerate(steps) if s != i + 1), len(steps))
        shown = ", ".join(map(str, steps[max(wrong - 2, 0) : wrong + 3]))
        raise damaged(
            folder.path,
            HISTORY_FILE,
            f"its rows up to the checkpoint's step {step} are not steps 1 to {step}, each "
            f"once in order (… {shown} …)",
        )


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
