"""Every code block of the README, run as a user would: the shell blocks with bash and
the Python blocks saved as scripts, in a fresh copy of the repository (its tracked files,
with this checkout's .venv), the file fragments read as fefric reads its files, the
command synopsis against the parser, the sample outputs reproduced. A block the README
gains without a way to run it here fails :func:`test_every_block_is_run`."""

import os
import re
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path

import pytest

from fefric.cli import build_parser
from fefric.io.scene import scene_from_dict
from fefric.validate import read_toml

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
_FENCE = re.compile(r"^( *)```(\w*)\n(.*?)^\1```", re.S | re.M)


def _blocks():
    """The blocks, (language, text without the fence's indent), in the README's order."""
    found = []
    for m in _FENCE.finditer(README):
        indent = len(m.group(1))
        text = "".join(line[indent:] + "\n" for line in m.group(3).splitlines())
        found.append((m.group(2), text))
    return found


BLOCKS = _blocks()
#: the first line of every block and how it is run here (the tests below)
HANDLED = {
    "make run": "test_make_run_in_a_fresh_copy (make test: this suite itself)",
    "sudo apt-get install": "skipped: system packages, as root (.ci/run installs them)",
    "fefric run [SCENE.toml]": "test_the_synopsis_is_the_parsers",
    "import fefric\n\nscene": "test_the_api_example_runs_as_a_script",
    "[mesh]\nbox": "test_the_scene_file_fragments_are_scenes",
    "[mesh]\nshape": "test_the_scene_file_fragments_are_scenes",
    "[cycles]": "test_the_scene_file_fragments_are_scenes",
    ".venv/bin/fefric sweep examples/sweeps/quick.toml": "test_the_quick_sweep_runs",
    'scene = "../scenes/block_sliding_3d.toml"': "test_the_sweep_file_is_a_sweep",
    "fefric: error: study.toml: variant v004": "test_the_sweep_error_line_is_fefrics",
    "fefric: interrupted; 4 of 36 variants": "output sample: tests/test_sweep_cluster.py",
    "v003 ok  2.4 s on tcp://": "output sample: the sweep's progress (tests/test_sweep_cluster.py)",
    "# on one machine: the scheduler": "test_the_dask_recipe_on_one_machine",
    "DASK_CONFIG=examples/dask dask worker": "test_the_dask_recipe_on_one_machine",
    "import fefric\n\nif __name__": "test_the_python_sweep_runs_as_a_script",
    "fefric/errors.py, fefric/validate.py": "test_the_layout_names_existing_paths",
}


def _block(start):
    """The text of the one block that starts with ``start``."""
    found = [text for _, text in BLOCKS if text.startswith(start)]
    assert len(found) == 1, (start, len(found))
    return found[0]


def test_every_block_is_run():
    for _, text in BLOCKS:
        assert any(text.startswith(start) for start in HANDLED), text.splitlines()[0]


@pytest.fixture
def fresh(tmp_path):
    """A fresh copy of the repository (its tracked files, their times kept so that make
    does not reinstall), with this checkout's .venv; no results/ yet."""
    files = subprocess.run(
        ["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True
    ).stdout.split(b"\0")
    copy = tmp_path / "fefric"
    for name in filter(None, files):
        source = ROOT / os.fsdecode(name)
        if source.is_file():
            target = copy / os.fsdecode(name)
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, target)
    (copy / ".venv").symlink_to(ROOT / ".venv")
    # this checkout's .venv is set up: make must not redo it for an older stamp
    stamp = (ROOT / ".venv" / ".installed").stat().st_mtime
    os.utime(copy / "pyproject.toml", (stamp - 1, stamp - 1))
    return copy


def _env(fresh):
    """The user's shell with the .venv activated (the README's bare ``dask``)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST")}
    env["PATH"] = f"{fresh / '.venv' / 'bin'}{os.pathsep}{env['PATH']}"
    env["OPENBLAS_NUM_THREADS"] = "1"
    return env


def _bash(script, fresh, timeout=600):
    done = subprocess.run(
        ["bash", "-e", "-c", script],
        cwd=fresh,
        env=_env(fresh),
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return done


def _python(text, fresh, name="snippet.py", timeout=600):
    (fresh / name).write_text(text, encoding="utf-8")
    done = subprocess.run(
        [str(fresh / ".venv" / "bin" / "python"), name],
        cwd=fresh,
        env=_env(fresh),
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return done


def test_make_run_in_a_fresh_copy(fresh):
    lines = [line for line in _block("make run").splitlines() if not line.startswith("make test")]
    _bash("\n".join(lines), fresh)
    history = (fresh / "results" / "default" / "history.csv").read_text().splitlines()
    assert len(history) > 2 and (fresh / "results" / "default" / "results.pvd").exists()


def test_the_api_example_runs_as_a_script(fresh):
    done = _python(_block("import fefric\n\nscene"), fresh)
    assert float(done.stdout.split()[-1]) == pytest.approx(0.3, rel=1e-6)  # Coulomb's mu


def test_the_scene_file_fragments_are_scenes(tmp_path):
    """The [mesh] blocks (a box, a curved body), with the loads of a 3D press, are
    scenes; the [cycles] block repeats its segments."""
    press = "\n[[load]]\nsteps = 1\ndisplacement = [0.0, 0.0, -0.01]\n"
    mesh = tmp_path / "mesh.toml"
    mesh.write_text(_block("[mesh]\nbox") + press, encoding="utf-8")
    scene = scene_from_dict(read_toml(mesh), file=mesh)
    assert scene.mesh.box == (1.0, 1.0, 0.5) and scene.mesh.cells == (16, 16, 8)
    shape = tmp_path / "shape.toml"
    shape.write_text(_block("[mesh]\nshape") + press, encoding="utf-8")
    scene = scene_from_dict(read_toml(shape), file=shape)
    assert scene.mesh.shape is not None and scene.mesh.element == "tet1"
    cycles = tmp_path / "cycles.toml"
    slide = "\n[[load]]\nsteps = 2\ndisplacement = [0.1, 0.0, -0.01]\n"
    # the tolerance bounds the error of the wear, which the friction drives
    wear = '\n[friction]\nlimit = "coulomb"\nmu = 0.3\n\n[wear]\ngamma = 0.02\n'
    cycles.write_text(press + slide + wear + _block("[cycles]"), encoding="utf-8")
    scene = scene_from_dict(read_toml(cycles), file=cycles)
    assert scene.cycles.count == 100_000 and scene.cycles.first == 2


def test_the_synopsis_is_the_parsers():
    """Each line of the command synopsis names a subcommand and only its options."""
    parser = build_parser()
    commands = next(a for a in parser._actions if getattr(a, "choices", None)).choices
    for line in _block("fefric run [SCENE.toml]").splitlines():
        words = line.split()
        if words[1].startswith("--"):
            options = {o for a in parser._actions for o in a.option_strings}
        else:
            sub = commands[words[1]]
            if words[1] == "fit":
                sub = next(a for a in sub._actions if getattr(a, "choices", None)).choices[words[2]]
            options = {o for a in sub._actions for o in a.option_strings}
        for option in re.findall(r"--[a-z-]+", line):
            assert option in options, (line, option)


def test_the_quick_sweep_runs(fresh):
    _bash(_block(".venv/bin/fefric sweep examples/sweeps/quick.toml"), fresh)
    rows = (fresh / "results" / "sweeps" / "quick" / "summary.csv").read_text().splitlines()
    assert len(rows) == 1 + 6 and all(",ok," in row for row in rows[1:])


def test_the_sweep_file_is_a_sweep(fresh):
    from fefric.sweeps.spec import read_sweep

    sweep = fresh / "examples" / "sweeps" / "readme.toml"  # its base scene is ../scenes/
    sweep.write_text(_block('scene = "../scenes/block_sliding_3d.toml"'), encoding="utf-8")
    spec = read_sweep(sweep)
    assert [parameter.key for parameter in spec.parameters] == [
        "friction.theta",
        "contact.penalty_normal",
        "load.1.direction",
        "mesh.cells",
    ]


def test_the_sweep_error_line_is_fefrics(fresh):
    """The README's sample error, made by a study whose fifth variant has p = 1.4."""
    study = fresh / "study.toml"
    study.write_text(
        'scene = "examples/scenes/block_sliding_3d.toml"\n[parameters]\n'
        "friction.p = [0.0, 0.2, 0.4, 0.6, 1.4]\n",
        encoding="utf-8",
    )
    done = subprocess.run(
        [str(fresh / ".venv" / "bin" / "fefric"), "sweep", "study.toml", "--out", "x"],
        cwd=fresh,
        env=_env(fresh),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 2
    assert done.stderr == _block("fefric: error: study.toml: variant v004")


def test_the_layout_names_existing_paths():
    for line in _block("fefric/errors.py, fefric/validate.py").splitlines():
        for path in re.findall(r"[\w/.]+(?:\.py|/)", line.split("  ")[0]):
            assert (ROOT / path).exists() or (ROOT / "fefric" / path).exists(), (line, path)


@pytest.mark.slow
def test_the_python_sweep_runs_as_a_script(fresh):
    """Saved to a file and run: it needs its __main__ guard (it crashed with "Nanny
    failed to start" without one)."""
    done = _python(_block("import fefric\n\nif __name__"), fresh, timeout=1200)
    ratio, folder = done.stdout.split()[-2:]
    assert -1.0 < float(ratio) < 0.0 and Path(folder).name == "v000"
    rows = (fresh / "results" / "theta_p" / "summary.csv").read_text().splitlines()
    assert len(rows) == 1 + 6


def _free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.slow
def test_the_dask_recipe_on_one_machine(fresh):
    """The scheduler, the workers (the README's and those of examples/dask) and the
    sweep, on this machine: HOST is 127.0.0.1, the study the quick sweep, one worker
    each; the scheduler and the workers in the background, as in their own shells."""
    port = _free_port()
    address = f"127.0.0.1:{port}"
    recipe = _block("# on one machine: the scheduler").replace("HOST:8786", address)
    own = _block("DASK_CONFIG=examples/dask dask worker").replace("HOST:8786", address)
    lines = [line.split("#")[0].strip() for line in recipe.splitlines()]
    scheduler, worker, sweep = (line for line in lines if line)
    scheduler += f" --port {port} --host 127.0.0.1 --no-dashboard"
    worker, own = (w.replace("--nworkers -1", "--nworkers 1") for w in (worker, own))
    sweep = sweep.replace("study.toml", "examples/sweeps/quick.toml")
    background = []
    try:
        for command in (scheduler, worker, own):
            background.append(
                subprocess.Popen(
                    ["bash", "-c", f"exec {command}"],
                    cwd=fresh,
                    env=_env(fresh),
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                    start_new_session=True,
                )
            )
            time.sleep(2.0)
        _bash(sweep, fresh, timeout=1200)
    finally:
        for process in background:
            os.killpg(process.pid, signal.SIGTERM)
            process.wait(timeout=60)
    rows = (fresh / "results" / "study" / "summary.csv").read_text().splitlines()
    assert len(rows) == 1 + 6 and all(",ok," in row for row in rows[1:])
