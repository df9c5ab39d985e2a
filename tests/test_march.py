"""The march apart from the folder: a frozen state, a pure step, a plan asked with the
state, one checkpoint serializer and its inverse."""

import json
import os
from dataclasses import FrozenInstanceError, dataclass, replace

import numpy as np
import pytest

from fefric.cli import main
from fefric.io.codec import CodecError, decode, encode
from fefric.io.output import read_checkpoint
from fefric.io.scene import scene_from_dict
from fefric.io.toml_writer import dumps
from fefric.run import run_scene
from fefric.solve.march import MarchState, advance, initial_state, march
from fefric.solve.model import build_model
from fefric.solve.plan import SchedulePlan, scene_plan
from fefric.solve.schedule import schedule
from fefric.solve.stepping import StepSolver, Trend

WEAR_2D = {
    "mesh": {"box": [1.0, 0.5], "cells": [8, 4]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "wear": {"gamma": 0.01, "counterface_fraction": 0.4},
    "load": [
        {"steps": 2, "displacement": [0.0, -0.001]},
        {"steps": 4, "displacement": [0.02, -0.001]},
    ],
}


def _parts(d):
    scene = scene_from_dict(d)
    model = build_model(scene)
    stepper = StepSolver(model, scene.solver, scene.contact, scene.wear_law)
    return scene, model, stepper, scene_plan(scene, model.dim)


def _equal(a, b):
    """Two encodings hold the same tree and the same arrays, bit for bit."""
    (arrays_a, tree_a), (arrays_b, tree_b) = encode(a), encode(b)
    return (
        tree_a == tree_b
        and arrays_a.keys() == arrays_b.keys()
        and all(np.array_equal(arrays_a[k], arrays_b[k], equal_nan=True) for k in arrays_a)
    )


def test_advance_is_pure_and_the_march_is_the_run(tmp_path, monkeypatch):
    """advance touches no file and leaves its input state as it was; the same step from
    the same state gives the same state (evaluating twice gives the same thing); the
    march without a folder gives the rows of run_scene's history."""
    monkeypatch.chdir(tmp_path)
    scene, model, stepper, plan = _parts(WEAR_2D)
    start = initial_state(model, scene.contact, scene.wear_law)
    before = encode(start)
    step = plan.next_step(start)
    state, report = advance(model, stepper, start, step)
    assert os.listdir(tmp_path) == []
    assert encode(start)[1] == before[1]
    for key, value in before[0].items():
        np.testing.assert_array_equal(encode(start)[0][key], value)
    with pytest.raises(FrozenInstanceError):
        state.step = 5
    again, _ = advance(model, stepper, start, step)
    assert _equal(state, again) and state.step == 1 and report.iterations >= 1
    states = [s for s, _, _ in march(model, stepper, plan, start, every=1)]
    assert os.listdir(tmp_path) == []
    run_scene(scene, tmp_path / "run", write=False)
    rows = np.genfromtxt(tmp_path / "run" / "history.csv", delimiter=",", names=True)
    np.testing.assert_array_equal(rows["step"], [s.step for s in states])
    np.testing.assert_allclose(rows["wear_volume"], [s.wear_volume for s in states], rtol=1e-13)
    assert states[-1].wear_volume > 0.0


def test_schedule_plan_is_asked_with_the_state():
    scene, model, _, plan = _parts(WEAR_2D)
    steps = schedule(scene.loads, 2)
    state = initial_state(model, scene.contact, scene.wear_law)
    assert plan.total_steps(state) == len(steps) == 6
    asked = []
    while (step := plan.next_step(state)) is not None:
        asked.append(step)
        state = replace(state, step=step.number, time=step.time)
    assert [s.number for s in asked] == list(range(1, 7))
    assert [plan.is_last(s) for s in asked] == [False] * 5 + [True]
    assert SchedulePlan([]).next_step(state) is None


@dataclass(frozen=True)
class _Jumps:
    """A field of the shape the cycle controller adds: arrays and scalars."""

    rates: np.ndarray
    size: float
    accepted: int
    label: str
    sizes: tuple


@dataclass(frozen=True)
class _Extended:
    march: MarchState
    cycles: _Jumps | None = None
    flag: bool = False


def test_codec_round_trips_a_march_state_with_a_new_field():
    scene, model, stepper, plan = _parts(WEAR_2D)
    start = initial_state(model, scene.contact, scene.wear_law)
    state, _ = advance(model, stepper, start, plan.next_step(start))
    assert isinstance(state.trend, Trend) and state.contact.counterface_keys is not None
    jumps = _Jumps(np.array([1.0, np.nan, 3.0]), 0.25, 3, "cycles", (1, 2.5, None))
    for value in (state, start, _Extended(state, jumps, True), _Extended(start)):
        arrays, tree = encode(value)
        json_tree = json.loads(json.dumps(tree))  # as the checkpoint stores it
        back = decode(type(value), arrays, json_tree)
        assert _equal(back, value) and type(back) is type(value)
    back = decode(_Extended, *encode(_Extended(state, jumps)))
    assert back.cycles.sizes == (1, 2.5, None) and back.cycles.accepted == 3
    assert back.march.trend.segment == state.trend.segment


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda a, t: t["contact"].pop("wear"), "contact has no field 'wear'"),
        (lambda a, t: t.update(extra=1), "the state has an unknown field 'extra'"),
        (lambda a, t: t.update(time="soon"), "time is not a number (found 'soon')"),
        (lambda a, t: t.update(step=2.5), "step is not an integer (found 2.5)"),
        (lambda a, t: a.pop("displacement"), "displacement is not one of the arrays"),
        (lambda a, t: t.update(contact=[1]), "contact is not a table of ContactState"),
    ],
)
def test_codec_names_the_field_that_does_not_fit(change, message):
    scene, model, stepper, plan = _parts(WEAR_2D)
    state = initial_state(model, scene.contact, scene.wear_law)
    arrays, tree = encode(state)
    change(arrays, tree)
    with pytest.raises(CodecError) as info:
        decode(MarchState, arrays, tree)
    assert str(info.value).startswith(message), info.value


def test_codec_refuses_what_it_cannot_restore():
    @dataclass(frozen=True)
    class Holder:
        value: object

    with pytest.raises(TypeError, match="value: a dict cannot be encoded"):
        encode(Holder({"a": 1}))


def test_a_checkpoint_of_the_wrong_shape_is_one_line(tmp_path, capsys):
    """A checkpoint without a field of the state, or of another mesh, is named as damaged
    in one line, and nothing is touched."""
    scene_file = tmp_path / "scene.toml"
    scene_file.write_text(dumps(WEAR_2D))
    out = tmp_path / "out"
    assert main(["run", str(scene_file), "--out", str(out), "--quiet"]) == 0
    index = out / "checkpoint.json"
    good = index.read_text()
    content = json.loads(good)
    del content["meta"]["contact"]["wear"]
    index.write_text(json.dumps(content))
    before = {p: p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert main(["run", "--resume", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"fefric: error: --resume = '{out}': its checkpoint.json is damaged (contact has "
        "no field 'wear'); it cannot be resumed (run the scene again with --overwrite)\n"
    )
    assert {p: p.read_bytes() for p in out.rglob("*") if p.is_file()} == before
    index.write_text(good)
    arrays, _ = read_checkpoint(out)
    npz = out / json.loads(good)["arrays"]
    np.savez(npz, **{**arrays, "displacement": arrays["displacement"][:-2]})
    assert main(["run", "--resume", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    n = arrays["displacement"].size
    assert f"(displacement has shape ({n - 2},), not ({n},))" in err and err.count("\n") == 1
