"""What every example script shares: ``main(size, out_dir)``, the ``small|full``
argument, and results/NAME/ as its folder."""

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
def test_main_takes_size_and_out_dir_and_writes_into_results_name(name):
    module = load_example(name)
    parameters = inspect.signature(module.main).parameters
    assert list(parameters)[:2] == ["size", "out_dir"]
    assert parameters["size"].default == "small" and parameters["out_dir"].default is None
    assert module.OUT == EXAMPLES.parent / "results" / name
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
