"""What every example script shares: ``main(size, out_dir)``, the ``small|full``
argument, and results/examples/NAME/SIZE/ as its folders: its own, one per size (``full``
after ``small`` ran into a folder of another scene), never a shipped scene's
results/NAME/."""

import inspect
import subprocess
import sys

import pytest
from example_loader import EXAMPLES, load_example

SCRIPTS = sorted(p.stem for p in EXAMPLES.glob("*.py") if not p.stem.startswith("_"))


def test_there_are_the_sixteen_examples():
    assert len(SCRIPTS) == 16
    named = {"wear_circle_3d", "fit_jacobs", "cattaneo_mindlin_2d", "friction_map_3d"}
    assert named | {"pin_on_disc_3d"} <= set(SCRIPTS)


@pytest.mark.parametrize("name", SCRIPTS)
def test_main_takes_size_and_out_dir_and_writes_into_its_own_folders(name):
    module = load_example(name)
    parameters = inspect.signature(module.main).parameters
    assert list(parameters)[:2] == ["size", "out_dir"]
    assert parameters["size"].default == "small" and parameters["out_dir"].default is None
    assert module.OUT == EXAMPLES.parent / "results" / "examples" / name
    source = (EXAMPLES / f"{name}.py").read_text(encoding="utf-8")
    assert f'size_from_argv("{name}")' in source and "report(" in source


def test_size_from_argv_takes_small_or_full_and_nothing_else(capsys):
    _common = load_example("_common")  # the scripts' own helpers
    assert _common.size_from_argv("x", []) == "small"
    assert _common.size_from_argv("x", ["full"]) == "full"
    for argv in (["medium"], ["small", "full"]):
        with pytest.raises(SystemExit) as exit_:
            _common.size_from_argv("x", argv)
        assert (
            exit_.value.code
            == f"usage: python examples/x.py [small|full]   (got {' '.join(argv)!r})"
        )


def test_a_script_refuses_another_size_with_the_usage():
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / "fit_jacobs.py"), "medium"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 1
    assert result.stderr == "usage: python examples/fit_jacobs.py [small|full]   (got 'medium')\n"


SHIPPED = sorted(p.stem for p in (EXAMPLES / "scenes").glob("*.toml"))


@pytest.mark.parametrize("name", sorted(set(SCRIPTS) & set(SHIPPED)))
def test_an_example_and_the_shipped_scene_of_its_name_do_not_share_a_folder(name):
    """``fefric run examples/scenes/NAME.toml`` writes into results/NAME/ (the scene
    file's name); the example NAME into results/examples/NAME/SIZE/."""
    module = load_example(name)
    shipped = EXAMPLES.parent / "results" / name
    for size in ("small", "full"):
        assert shipped not in (module.OUT / size).parents and module.OUT / size != shipped


def test_full_after_small_and_a_changed_example_rerun(tmp_path, monkeypatch):
    """Each size has its folder, and an example replaces its own folder's run even when
    its scene changed (an edited example): both failed with "holds the results of another
    scene"."""
    module = load_example("block_sliding_2d")
    monkeypatch.setattr(module, "OUT", tmp_path)
    monkeypatch.setitem(module.SIZES, "full", ([10, 3], 4))  # a quick "full"
    monkeypatch.setitem(module.SIZES, "small", ([8, 2], 3))
    assert module.main("small")["out_dir"] == tmp_path / "small"
    assert module.main("full")["out_dir"] == tmp_path / "full"
    monkeypatch.setitem(module.SIZES, "small", ([6, 2], 3))  # the example edited
    assert module.main("small")["out_dir"] == tmp_path / "small"
