"""Setup on any Python >= 3.11: the interpreter the Makefile picks (tools/find-python),
and, slow, a fresh venv built by ``make run`` with each Python 3.12 / 3.13 on the PATH."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FIND_PYTHON = ROOT / "tools" / "find-python"


def _fake_interpreters(folder, versions):
    """Shell scripts named like interpreters that answer the version check as a Python
    of that version would (exit 0 for >= 3.11)."""
    folder.mkdir(exist_ok=True)
    for name, version in versions.items():
        ok = tuple(int(x) for x in version.split(".")) >= (3, 11)
        script = folder / name
        script.write_text(f"#!/bin/sh\nexit {0 if ok else 1}\n")
        script.chmod(0o755)
    return folder


def _find(path_dirs):
    env = {**os.environ, "PATH": os.pathsep.join(str(d) for d in path_dirs)}
    return subprocess.run(
        ["/bin/sh", str(FIND_PYTHON)], env=env, capture_output=True, text=True, check=False
    )


def _shell_dir(tmp_path):
    """A folder with the sh that find-python needs and no python at all."""
    tools = tmp_path / "tools"
    tools.mkdir()
    (tools / "sh").symlink_to(shutil.which("sh"))
    return tools


@pytest.mark.parametrize(
    ("versions", "picked"),
    [
        ({"python3": "3.12"}, "python3"),  # Ubuntu 24.04: python3 only
        ({"python3": "3.13"}, "python3"),  # Debian 13
        ({"python3": "3.10", "python3.12": "3.12"}, "python3.12"),  # old default python3
        ({"python3": "3.9", "python3.13": "3.13", "python3.11": "3.11"}, "python3.13"),
        ({"python3": "3.11", "python3.13": "3.13"}, "python3"),  # python3 is the choice
    ],
)
def test_find_python_picks_python3_or_the_newest_suitable(tmp_path, versions, picked):
    fake = _fake_interpreters(tmp_path / "bin", versions)
    result = _find([fake, _shell_dir(tmp_path)])
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == picked


def test_find_python_without_a_suitable_python_fails_with_one_line(tmp_path):
    fake = _fake_interpreters(tmp_path / "bin", {"python3": "3.10", "python3.11": "3.9"})
    result = _find([fake, _shell_dir(tmp_path)])
    assert result.returncode == 1 and result.stdout == ""
    assert result.stderr.count("\n") == 1 and "Python >= 3.11" in result.stderr


@pytest.mark.skipif(shutil.which("make") is None, reason="make is not installed")
def test_the_makefile_builds_the_venv_with_the_picked_python(tmp_path):
    fake = _fake_interpreters(tmp_path / "bin", {"python3": "3.10", "python3.12": "3.12"})
    env = {**os.environ, "PATH": os.pathsep.join([str(fake), "/usr/bin", "/bin"])}
    venv = tmp_path / "venv"
    result = subprocess.run(
        ["make", "-n", "-C", str(ROOT), f"VENV={venv}", "setup"],
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    assert f"python3.12 -m venv {venv}" in result.stdout


def _real_interpreters():
    """The Python 3.12 / 3.13 executables of this machine: on the PATH, or installed by
    pyenv (whose shims answer only for the selected version)."""
    pyenv = Path(os.environ.get("PYENV_ROOT", Path.home() / ".pyenv")) / "versions"
    found = {}
    for minor in ("3.12", "3.13"):
        name = f"python{minor}"
        for candidate in [shutil.which(name), *sorted(pyenv.glob(f"{minor}*/bin/{name}"))]:
            if candidate is None or minor in found:
                continue
            probe = subprocess.run(
                [str(candidate), "-c", "import sys; print(sys.executable)"],
                capture_output=True,
                text=True,
            )
            if probe.returncode == 0:
                found[minor] = pytest.param(Path(probe.stdout.strip()), id=name)
    no_python = pytest.param(None, marks=pytest.mark.skip(reason="no Python 3.12 or 3.13"))
    return list(found.values()) or [no_python]


@pytest.mark.slow
@pytest.mark.parametrize("python", _real_interpreters())
def test_make_run_on_a_clean_copy_with_only_that_python3(tmp_path, python):
    """A copy of the tracked files, ``python3`` on the PATH being Python 3.12 (3.13):
    ``make run`` builds the venv with it and writes the default run."""
    listed = subprocess.run(
        ["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True, check=True
    ).stdout.decode()
    copy = tmp_path / "fefric"
    for name in filter(None, listed.split("\0")):
        if (ROOT / name).is_file():
            (copy / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, copy / name)
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    (bin_dir / "python3").symlink_to(python)
    env = {**os.environ, "PATH": os.pathsep.join([str(bin_dir), "/usr/bin", "/bin"])}
    env.pop("VIRTUAL_ENV", None)
    result = subprocess.run(
        ["make", "-C", str(copy), "run"], env=env, capture_output=True, text=True, timeout=900
    )
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    version = subprocess.run(
        [str(copy / ".venv" / "bin" / "python"), "-c", "import sys; print(sys.version_info[:2])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    expected = subprocess.run(
        [str(python), "-c", "import sys; print(sys.version_info[:2])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    assert version == expected
    history = (copy / "results" / "default" / "history.csv").read_text().splitlines()
    assert len(history) > 2 and history[0].startswith("step,time,")
