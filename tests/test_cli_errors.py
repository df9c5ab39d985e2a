"""The command line: exit statuses, one-line errors, interrupts, resume checks, plot."""

import os
import signal
import subprocess
import sys
import textwrap
import time
import types
from pathlib import Path

import numpy as np
import pytest

from fefric.cli import main
from fefric.errors import ConvergenceError
from fefric.io.output import HistoryWriter, SeriesWriter, last_step, write_checkpoint

ROOT = Path(__file__).resolve().parents[1]
SCENE = ROOT / "examples" / "scenes" / "block_sliding_3d.toml"


def _fake_solver(monkeypatch, fail_at=None, error=ConvergenceError):
    """Install a fake ``fefric.run.run_scene`` that writes history + checkpoints."""
    calls = []

    def run_scene(scene, out_dir, resume=False, progress=None, **options):
        calls.append(
            {
                "scene": scene,
                "out_dir": Path(out_dir),
                "resume": resume,
                "progress": progress,
                **options,
            }
        )
        history = HistoryWriter(out_dir, ["step", "time", "newton_iterations"])
        for step in range(1, 4):
            if step == fail_at:
                raise error(f"step {step}: Newton did not converge after 6 cuts", step - 1, out_dir)
            history.append({"step": step, "time": 0.1 * step, "newton_iterations": 2})
            write_checkpoint(out_dir, {"u": np.zeros(3)}, {"step": step})
            progress.update(step, time=0.1 * step, iterations=2)

    module = types.ModuleType("fefric.run")
    module.run_scene = run_scene
    monkeypatch.setitem(sys.modules, "fefric.run", module)
    return calls


def test_run_calls_solver_with_scene_and_default_out(tmp_path, monkeypatch, capsys):
    calls = _fake_solver(monkeypatch)
    monkeypatch.chdir(tmp_path)
    assert main(["run", str(SCENE), "--quiet"]) == 0
    (call,) = calls
    assert call["out_dir"] == Path("results/block_sliding_3d") and call["resume"] is False
    assert call["scene"].total_steps == 25 and call["progress"].quiet
    assert call["blas_threads"] == 1
    assert capsys.readouterr().err == ""
    assert main(["run", "--quiet"]) == 0
    assert calls[-1]["out_dir"] == Path("results/default")


def test_convergence_error_exit_3_keeps_results(tmp_path, monkeypatch, capsys):
    _fake_solver(monkeypatch, fail_at=3)
    out = tmp_path / "out"
    assert main(["run", str(SCENE), "--out", str(out), "--quiet"]) == 3
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith("fefric: error: step 3: Newton did not converge")
    assert f"results up to step 2 kept in {out}" in err
    assert last_step(out) == 2


def test_keyboard_interrupt_exit_130(tmp_path, monkeypatch, capsys):
    _fake_solver(monkeypatch, fail_at=2, error=lambda *args: KeyboardInterrupt())
    out = tmp_path / "out"
    assert main(["run", str(SCENE), "--out", str(out), "--quiet"]) == 130
    err = capsys.readouterr().err
    assert err == f"fefric: interrupted; results up to step 1 kept in {out}\n"


def test_no_command_prints_help(capsys):
    assert main([]) == 2
    assert "run" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("options", "expected"),
    [
        (["--q", "0.5,-1"], "--q = '0.5,-1': must be comma-separated numbers > 0"),
        (["--q", "a,b"], "--q = 'a,b'"),
        (["--n-beta", "1"], "--n-beta = 1: must be an integer >= 2"),
        (["--beta", "0.1,x"], "--beta = '0.1,x': must be comma-separated numbers"),
    ],
)
def test_diagrams_bad_options(tmp_path, capsys, options, expected):
    law = tmp_path / "law.toml"
    law.write_text('[friction]\nlimit = "coulomb"\nmu = 0.3\n')
    assert main(["diagrams", str(law), "--out", str(tmp_path / "d"), *options]) == 2
    err = capsys.readouterr().err
    assert expected in err and err.count("\n") == 1


def test_diagrams_bad_law_names_file(tmp_path, capsys):
    pytest.importorskip("fefric.laws")
    law = tmp_path / "law.toml"
    law.write_text('[friction]\nlimit = "elliptic"\nc1 = 0.4\nc2 = 0.0\n')
    assert main(["diagrams", str(law), "--out", str(tmp_path / "d")]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"fefric: error: {law}: friction.c2 = 0.0") and "Traceback" not in err


def test_diagrams_syntax_error(tmp_path, capsys):
    law = tmp_path / "law.toml"
    law.write_text("[friction\n")
    assert main(["diagrams", str(law), "--out", str(tmp_path / "d")]) == 2
    assert "TOML syntax error" in capsys.readouterr().err


def _series(out):
    x, y, z = np.meshgrid([0.0, 1.0], [0.0, 1.0], [0.0, 0.5], indexing="ij")
    points = np.column_stack([x.ravel(), y.ravel(), z.ravel()])
    w = SeriesWriter(out, points, np.array([[0, 4, 6, 2, 1, 5, 7, 3]]), "hexahedron")
    for step in (1, 2):
        u = np.zeros_like(points)
        u[:, 0] = 0.05 * step * points[:, 2]
        w.write_step(step, 0.5 * step, {"displacement": u, "wear_depth": points[:, 0] * step})


def test_plot_writes_png(tmp_path, capsys):
    pytest.importorskip("pyvista")
    _series(tmp_path / "res")
    png = tmp_path / "wear.png"
    assert main(["plot", str(tmp_path / "res"), "--field", "wear_depth", "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 1000
    png2 = tmp_path / "u.png"
    args = ["plot", str(tmp_path / "res"), "--field", "displacement", "--step", "1"]
    assert main([*args, "--out", str(png2)]) == 0 and png2.exists()


def test_plot_unknown_field_lists_fields(tmp_path, capsys):
    pytest.importorskip("pyvista")
    _series(tmp_path / "res")
    args = ["plot", str(tmp_path / "res"), "--field", "wear", "--out", str(tmp_path / "a.png")]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "--field = 'wear': no such field; available: displacement, wear_depth" in err
    args = ["plot", str(tmp_path / "res"), "--field", "wear_depth", "--step", "7", "--out", "b"]
    assert main(args) == 2
    assert "--step = 7: no such written step; written: 1, 2" in capsys.readouterr().err
    assert main(["plot", str(tmp_path / "none"), "--field", "x", "--out", "c.png"]) == 2


FAKE_RUN = textwrap.dedent(
    """
    import signal, sys, time, types
    import numpy as np
    from fefric.io.output import HistoryWriter, write_checkpoint

    def run_scene(scene, out_dir, resume=False, progress=None, **options):
        def interrupt(signum, frame):  # as the real run_scene does
            raise KeyboardInterrupt

        signal.signal(signal.SIGTERM, interrupt)
        history = HistoryWriter(out_dir, ["step", "time"])
        for step in range(1, scene.total_steps + 1):
            history.append({"step": step, "time": 0.1 * step})
            write_checkpoint(out_dir, {"u": np.zeros(2)}, {"step": step})
            progress.update(step, time=0.1 * step, iterations=1)
            time.sleep(0.1)

    module = types.ModuleType("fefric.run")
    module.run_scene = run_scene
    sys.modules["fefric.run"] = module
    from fefric.cli import main
    sys.exit(main(sys.argv[1:]))
    """
)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_in_subprocess_keeps_results(tmp_path, signum):
    script = tmp_path / "fake_run.py"
    script.write_text(FAKE_RUN)
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen(
        [sys.executable, str(script), "run", str(SCENE), "--out", str(out)],
        stderr=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        env=env,
    )
    deadline = time.monotonic() + 60
    while (last_step(out) or 0) < 2 and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    step = last_step(out)
    assert 2 <= step < 25
    assert err.splitlines()[-1] == f"fefric: interrupted; results up to step {step} kept in {out}"
    assert "Traceback" not in err
    assert "step 1/25" in err  # one progress line per step when not a terminal
