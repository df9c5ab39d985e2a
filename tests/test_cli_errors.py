"""The command line: exit statuses, one-line errors, interrupts, resume checks, plot;
every bad input of a scene, an option, a data file or a folder (more than 60)."""

import copy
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
from fefric.errors import ConvergenceError, InputError
from fefric.io.output import HistoryWriter, SeriesWriter, last_step, write_checkpoint
from fefric.io.toml_writer import dumps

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
        return types.SimpleNamespace(total_steps=3, first_step=0, wall_seconds=0.0)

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
    assert err == (
        f"fefric: interrupted; results up to step 1 kept in {out}; continue with: "
        f"fefric run --resume {out}\n"
    )


def test_no_command_prints_help(capsys):
    assert main([]) == 2
    assert "run" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("options", "expected"),
    [
        (["--q", "0.5,-1"], "--q = '0.5,-1': must be comma-separated numbers > 0"),
        (["--q", "a,b"], "--q = 'a,b'"),
        (["--n-beta", "1"], "--n-beta = 1: must be an integer in [2, 100000]"),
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
    png = tmp_path / "u2.png"
    assert main(["plot", str(tmp_path / "res"), "--field", "displacement", "--out", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 1000
    # a contact field is drawn on the contact face: a series without one says so
    args = ["plot", str(tmp_path / "res"), "--field", "wear_depth"]
    assert main([*args, "--out", str(tmp_path / "w.png")]) == 2
    err = capsys.readouterr().err
    assert f"a contact field, drawn on the contact face, and {tmp_path / 'res'}/contact_face" in err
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
    args = ["plot", str(tmp_path / "res"), "--field", "wear_depth", "--step", "7"]
    args += ["--out", str(tmp_path / "b.png")]
    assert main(args) == 2
    assert "--step = 7: no such written step; written: 1, 2" in capsys.readouterr().err
    assert main(["plot", str(tmp_path / "none"), "--field", "x", "--out", "c.png"]) == 2
    assert "DIR = " in capsys.readouterr().err


FAKE_RUN = textwrap.dedent(
    """
    import sys, time, types
    import numpy as np
    from fefric.interrupts import check, recorded
    from fefric.io.output import HistoryWriter, write_checkpoint

    def run_scene(scene, out_dir, resume=False, progress=None, **options):
        with recorded():  # as the real run_scene does: a check at each step
            history = HistoryWriter(out_dir, ["step", "time"])
            for step in range(1, scene.total_steps + 1):
                check()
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
    assert err.splitlines()[-1] == (
        f"fefric: interrupted; results up to step {step} kept in {out}; continue with: "
        f"fefric run --resume {out}"
    )
    assert "Traceback" not in err
    assert "step 1/25" in err  # one progress line per step when not a terminal


# --- every bad input: exit 2, one line naming the key, the value and what is allowed ---
BASE = {
    "mesh": {"box": [1.0, 0.5], "cells": [4, 2]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "load": [{"steps": 2, "displacement": [0.0, -0.001]}],
}
ELLIPTIC = {"limit": "elliptic", "c1": 0.4, "c2": 0.2}


def _with(path, value):
    """A change of BASE: ``path`` (dotted, list indices as numbers) set to ``value``."""

    def change(d):
        keys = path.split(".")
        node = d
        for k in keys[:-1]:
            node = node[int(k)] if k.isdigit() else node.setdefault(k, {})
        last = keys[-1]
        node[int(last) if last.isdigit() else last] = value

    return change


def _all(*changes):
    def change(d):
        for c in changes:
            c(d)

    return change


# (id, change of BASE, "key = value" as shown, fragment of what is allowed)
SCENE_CASES = [
    ("limit_list", _with("friction.limit", ["elliptic"]), "friction.limit = ['elliptic']",
     "must be one of 'coulomb'"),
    ("limit_table", _with("friction.limit", {"a": 1}), "friction.limit = {...}",
     "must be one of"),
    ("c1_1e200", _with("friction", {**ELLIPTIC, "c1": 1e200}), "friction.c1 = 1e+200",
     "must be in [1e-12, 1000]"),
    ("c2_1e-200", _with("friction", {**ELLIPTIC, "c2": 1e-200}), "friction.c2 = 1e-200",
     "must be in [1e-12, 1000]"),
    ("ellipse_too_thin", _with("friction", {**ELLIPTIC, "c2": 0.003}), "friction.c2 = 0.003",
     "min f(α) / max f(α) = 0.0075 must be >= 0.01 in a scene"),
    ("n_1000", _with("friction", {**ELLIPTIC, "limit": "superelliptic", "n": 1000}),
     "friction.n = 1000", "must be in [1, 50]"),
    ("n_1e308", _with("friction", {**ELLIPTIC, "limit": "superelliptic", "n": 1e308}),
     "friction.n = 1e+308", "must be in [1, 50]"),
    ("n_1.0001", _with("friction", {**ELLIPTIC, "limit": "superelliptic", "n": 1.0001}),
     "friction.n = 1.0001", "must be >= 1.05 in a scene"),
    ("n_1", _with("friction", {**ELLIPTIC, "limit": "superelliptic", "n": 1}),
     "friction.n = 1", "must be >= 1.05 in a scene"),
    ("fourier_1e308", _with("friction", {"limit": "fourier", "a": [1e308, 1e308]}),
     "friction.a[0] = 1e+308", "must be in [-1000, 1000]"),
    ("fourier_touching_0", _with("friction", {"limit": "fourier", "a": [0.3, 0.3]}),
     "friction.a = [0.3, 0.3]", "must be in [1e-12, 1000] for every α (it is in [0, 0.6])"),
    ("superellipse_power", _with("friction", {**ELLIPTIC, "c1": 1e-5, "c2": 1e-5,
                                              "limit": "superelliptic", "n": 40}),
     "friction.n = 40", "must be <= 30 with c1 = 1e-05, c2 = 1e-05 (c^-n must stay below "
     "1e+150)"),
    ("fourier_300_terms", _with("friction", {"limit": "fourier", "a": [1.0] + [0.0] * 299}),
     "friction.a = [1.0, 0.0", "at most 256 terms"),
    ("theta_1e308", _with("friction.theta", 1e308), "friction.theta = 1e+308",
     "must be in [-1000, 1000]"),
    ("asperity_mu_1e4", _with("friction", {"limit": "asperity", "mu": 1e4, "phi": 0.1}),
     "friction.mu = 10000.0", "must be in [1e-12, 1000]"),
    ("wear_gamma_1e300", _with("wear", {"gamma": 1e300}), "wear.gamma = 1e+300",
     "must be in [0, 1e+30]"),
    ("wear_q_100", _with("wear", {"gamma": 1e-3, "q": 100}), "wear.q = 100",
     "must be in (0, 20]"),
    ("box_1e300", _with("mesh.box", [1e300, 1.0]), "mesh.box[0] = 1e+300",
     "must be in [1e-30, 1e+30]"),
    ("box_1e-300", _with("mesh.box", [1e-300, 1.0]), "mesh.box[0] = 1e-300",
     "must be in [1e-30, 1e+30]"),
    ("cells_1e6", _with("mesh.cells", [1000000, 1000000]), "mesh.cells = [1000000, 1000000]",
     "1,000,000,000,000 quad1 elements need at least 7.68e+05 GB of memory"),
    ("cells_20_digits", _with("mesh.cells", [12345678901234567890, 2]),
     "mesh.cells = [12345678901234567890, 2]", "elements need at least"),
    ("cells_3d_oversize", _all(_with("mesh.box", [1.0, 1.0, 0.5]),
                               _with("mesh.cells", [2000, 2000, 1000]),
                               _with("load", [{"steps": 1, "displacement": [0, 0, -1e-3]}])),
     "mesh.cells = [2000, 2000, 1000]", "4,000,000,000 hex1 elements need at least 1.23e+04 GB"),
    ("cells_1e308", _with("mesh.cells", [1e308, 1e308]), "mesh.cells = [1.00e+308, 1.00e+308]",
     "1.00e+616 quad1 elements need at least 7.68e+609 GB of memory"),
    ("element_a_list", _with("mesh.element", []), "mesh.element = []",
     "must be one of 'quad1', 'tri1', "),
    ("element_hex20", _all(_with("mesh.box", [1.0, 1.0, 0.5]), _with("mesh.cells", [2, 2, 1]),
                           _with("mesh.element", "hex20")),
     "mesh.element = 'hex20'", "serendipity elements have negative corner contact areas"),
    ("element_tet2", _all(_with("mesh.box", [1.0, 1.0, 0.5]), _with("mesh.cells", [2, 2, 1]),
                          _with("mesh.element", "tet2")),
     "mesh.element = 'tet2'", "face corners have zero contact area"),
    ("E_1e307", _with("material.E", 1e307), "material.E = 1e+307", "must be in [1e-30, 1e+30]"),
    ("E_1e300_penalty_1e10", _all(_with("material.E", 1e300),
                                  _with("contact.penalty_normal", 1e10)),
     "material.E = 1e+300", "must be in [1e-30, 1e+30]"),
    ("penalty_1e20", _with("contact.penalty_normal", 1e20), "contact.penalty_normal = 1e+20",
     "must be in [1e-06, 1e+12]"),
    ("contact_tolerance_1e-20", _with("contact.tolerance", 1e-20),
     "contact.tolerance = 1e-20", "must be in [1e-12, 1]"),
    ("max_augmentations_1e9", _with("contact.max_augmentations", 1e9),
     "contact.max_augmentations = 1000000000.0", "must be an integer in [1, 500]"),
    ("steps_1e9", _with("load.0.steps", 1000000000), "load[0].steps = 1000000000",
     "the run would have 1,000,000,000 steps; at most 100,000 are allowed"),
    ("steps_in_all", _with("load", [{"steps": 60000, "displacement": [0.0, -0.001]},
                                    {"steps": 50000, "displacement": [0.01, -0.001]}]),
     "load[0].steps = 60000", "the run would have 110,000 steps"),
    ("cycles_1e9", _with("cycles", {"count": 1000000000}), "cycles.count = 1000000000",
     "at most 100,000 are allowed"),
    ("cycles_1e13", _with("cycles", {"count": 10**13}), "cycles.count = 10000000000000",
     "must be an integer in [1, 1000000000000]"),
    ("cycles_in_all", _with("cycles", {"count": 60000}), "cycles.count = 60000",
     "the run would have 120,000 steps"),
    ("cycles_wrap_free_to_prescribed",
     _all(_with("load", [{"steps": 2, "displacement": [0.0, -0.001]},
                         {"steps": 2, "displacement": ["free", -0.001]}]),
          _with("cycles", {"count": 2})),
     "load[0].displacement[0] = 0.0",
     "component 0 is in free mode in load[1] (the last segment, before [cycles] repeats "
     "load[0])"),
    ("accelerate_1e300", _with("cycles", {"count": 2, "accelerate": 1e300}),
     "cycles.accelerate = 1e+300", "must be in [1, 1e+06]"),
    ("arc_turns_1e300", _with("load.0", {"steps": 2, "displacement": [0.1, -0.001],
                                         "arc": {"center": [0.0, 0.0], "turns": 1e300}}),
     "load[0].arc.turns = 1e+300", "must be in [-1e+06, 1e+06]"),
    ("arc_center_1e308", _with("load.0", {"steps": 2, "displacement": [0.1, -0.001],
                                          "arc": {"center": [1e308, 0.0]}}),
     "load[0].arc.center[0] = 1e+308", "must be in [-1e+30, 1e+30]"),
    # each coordinate within its bound, the block carried 1e30 away (exit 0)
    ("arc_center_far", _with("load.0", {"steps": 2, "displacement": [0.1, -0.001],
                                        "arc": {"center": [1e30, 1e30]}}),
     "load[0].arc.center = [1e+30, 1e+30]", "is 1.41e+30 from the origin: at most 5e+29"),
    ("duration_1e300", _with("load.0.duration", 1e300), "load[0].duration = 1e+300",
     "must be in [1e-30, 1e+30]"),
    ("duration_1e-300", _with("load.0.duration", 1e-300), "load[0].duration = 1e-300",
     "must be in [1e-30, 1e+30]"),
    ("displacement_1e308", _with("load.0.displacement", [1e308, -0.001]),
     "load[0].displacement[0] = 1e+308", "must be in [-1e+30, 1e+30]"),
    ("force_1e308", _with("load.0", {"steps": 2, "force": ["free", -1e308]}),
     "load[0].force[1] = -1e+308", "must be in [-1e+30, 1e+30]"),
    ("velocity_1e308", _with("plane.velocity", [1e308, 0.0]), "plane.velocity[0] = 1e+308",
     "must be in [-1e+30, 1e+30]"),
    ("point_1e308", _with("plane.point", [0.0, 1e308]), "plane.point[1] = 1e+308",
     "must be in [-1e+30, 1e+30]"),
    ("normal_zero", _with("plane.normal", [0.0, 0.0]), "plane.normal = [0.0, 0.0]",
     "must be a non-zero vector"),
    ("solver_tolerance_1e-20", _with("solver.tolerance", 1e-20), "solver.tolerance = 1e-20",
     "must be in [1e-15, 1)"),
    ("max_iterations_1e9", _with("solver.max_iterations", 1e9),
     "solver.max_iterations = 1000000000.0", "must be an integer in [1, 500]"),
    ("max_cuts_2000", _with("solver.max_cuts", 2000), "solver.max_cuts = 2000",
     "must be an integer in [0, 30]"),
    ("max_wear_increment_1e300", _with("solver.max_wear_increment", 1e300),
     "solver.max_wear_increment = 1e+300", "must be in (0, 1e+30]"),
]  # fmt: skip


def _scene_file(tmp_path, change, name="scene.toml"):
    d = copy.deepcopy(BASE)
    change(d)
    path = tmp_path / name
    path.write_text(dumps(d), encoding="utf-8")
    return path


def _one_line(err):
    """The one line of an error: nothing else on stderr, no traceback, no warning."""
    assert err.count("\n") == 1 and err.startswith("fefric: error: "), err
    assert "Traceback" not in err and "Warning" not in err
    return err


@pytest.mark.parametrize(("change", "shown", "allowed"),
                         [c[1:] for c in SCENE_CASES], ids=[c[0] for c in SCENE_CASES])  # fmt: skip
def test_bad_scene_exit_2_one_line_before_any_file(tmp_path, capsys, change, shown, allowed):
    scene = _scene_file(tmp_path, change)
    out = tmp_path / "out"
    assert main(["run", str(scene), "--out", str(out), "--quiet"]) == 2
    err = _one_line(capsys.readouterr().err)
    assert err.startswith(f"fefric: error: {scene}: {shown}"), err
    assert allowed in err
    assert not out.exists()  # refused before the results folder was made


def _iterative_without_pyamg(d):
    d["solver"] = {"linear": "iterative"}


def test_iterative_without_pyamg_is_an_input_error(tmp_path, capsys):
    pytest.importorskip("scipy")
    import importlib.util

    if importlib.util.find_spec("pyamg") is not None:
        pytest.skip("pyamg is installed: solver.linear = 'iterative' is allowed")
    scene = _scene_file(tmp_path, _iterative_without_pyamg)
    assert main(["run", str(scene), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = _one_line(capsys.readouterr().err)
    assert "solver.linear = 'iterative': needs pyamg, which is not installed" in err


def test_oversize_mesh_refused_before_the_model(tmp_path):
    """The memory estimate, in a real process: the [200, 200, 100] box of the issue (a
    floor of 12 GB; if the machine has more, the [2000, 2000, 1000] box) is refused
    with the estimate, before a model is built (the seconds it takes are measured by
    ``benchmarks/input_caps.py``)."""
    from fefric.fem.elasticity import assembly_bytes
    from fefric.fem.mesh import box_cell_count
    from fefric.io.scene import scene_from_dict
    from fefric.machine import available_memory
    from fefric.preflight import preflight

    cells = [200, 200, 100]
    available = available_memory()
    if available is not None and available > assembly_bytes("hex1", box_cell_count(cells, "hex1")):
        cells = [2000, 2000, 1000]
    d = _scene_dict_3d(cells)
    with pytest.raises(InputError) as info:
        preflight(scene_from_dict(d))
    assert info.value.key == "mesh.cells" and "GB of memory to assemble" in str(info.value)
    scene = tmp_path / "big.toml"
    scene.write_text(dumps(d), encoding="utf-8")
    proc = subprocess.run(
        [sys.executable, "-m", "fefric", "run", str(scene), "--out", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2 and proc.stderr.count("\n") == 1, proc.stderr
    assert f"mesh.cells = {cells}" in proc.stderr and "GB are available" in proc.stderr


def _scene_dict_3d(cells):
    return {
        "mesh": {"box": [1.0, 1.0, 0.5], "cells": cells},
        "load": [{"steps": 1, "displacement": [0.0, 0.0, -0.001]}],
    }


def test_assembly_estimate_is_a_lower_bound_of_the_assembly():
    """The memory check's estimate is below what the assembly allocates (tracemalloc's
    peak), and not by more than 4x: a meaningful floor, for every element."""
    import tracemalloc

    from fefric.fem.elasticity import assembly_bytes, stiffness_matrix
    from fefric.fem.mesh import box_cell_count, box_mesh

    for element, cells in (("hex1", [12, 12, 6]), ("tet1", [8, 8, 4]), ("quad1", [60, 30]),
                           ("tri1", [40, 20])):  # fmt: skip
        block = box_mesh([1.0, 1.0, 0.5][: len(cells)], cells, element)
        assert block.mesh.t.shape[1] == box_cell_count(cells, element)
        tracemalloc.start()
        stiffness_matrix(block, 1.0, 0.3)
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        estimate = assembly_bytes(element, box_cell_count(cells, element))
        assert estimate < peak < 4 * estimate, (element, peak / estimate)


# --- options, folders and data files of every command --------------------------------
def _law(tmp_path, text='[friction]\nlimit = "elliptic"\nc1 = 0.4\nc2 = 0.2\n'):
    path = tmp_path / "law.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _csv(tmp_path, text, name="data.csv"):
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def _folder(tmp_path, name):
    path = tmp_path / name
    path.mkdir()
    return path


TN = "beta,t_n\n0.0,0.4\n0.4,0.35\n0.8,0.26\n1.2,0.21\n1.5,0.2\n"
WEAR = "beta,t_n,wear_rate\n0.0,0.1,0.01\n0.5,0.2,0.03\n1.0,0.3,0.09\n"

# (id, argv builder (tmp_path → argv), fragment of the one error line)
OPTION_CASES = [
    ("blas_threads_0", lambda t: ["run", "--blas-threads", "0", "--out", str(t / "o")],
     "--blas-threads = 0: must be an integer in [1, 1024]"),
    ("blas_threads_1e5", lambda t: ["run", "--blas-threads", "100000", "--out", str(t / "o")],
     "--blas-threads = 100000: must be an integer in [1, 1024]"),
    ("out_is_a_file", lambda t: ["run", "--out", str(_csv(t, "x", "f"))],
     "--out = '{t}/f': is a file, not a folder"),
    ("out_under_a_file", lambda t: ["run", "--out", str(_csv(t, "x", "f") / "sub")],
     "--out = '{t}/f/sub': lies under the file {t}/f, which is not a folder"),
    ("out_cannot_be_created", lambda t: ["run", "--out", "/proc/fefric-test/out"],
     "--out = '/proc/fefric-test/out': cannot be created"),
    ("resume_a_file", lambda t: ["run", "--resume", str(_csv(t, "x", "f"))],
     "--resume = '{t}/f': is a file, not a results folder"),
    ("resume_missing", lambda t: ["run", "--resume", str(t / "none")],
     "--resume = '{t}/none': no such results folder"),
    ("resume_no_scene", lambda t: ["run", "--resume", str(t)],
     "--resume = '{t}': has no scene.toml, so it holds no fefric run to resume"),
    ("resume_other_out", lambda t: ["run", "--resume", str(t), "--out", str(t / "x")],
     "--out = '{t}/x': must be the --resume folder"),
    ("diagrams_n_beta_2e8", lambda t: ["diagrams", str(_law(t)), "--out", str(t / "d"),
                                       "--n-beta", "200000000"],
     "--n-beta = 200000000: must be an integer in [2, 100000]"),
    ("diagrams_beta_1e308", lambda t: ["diagrams", str(_law(t)), "--out", str(t / "d"),
                                       "--beta", "0,1e308"],
     "--beta = 1e+308: angles must be in [-1000, 1000] rad"),
    ("diagrams_q_100", lambda t: ["diagrams", str(_law(t)), "--out", str(t / "d"),
                                  "--q", "1,100"],
     "--q = '1,100': each q must be in (0, 20]"),
    ("diagrams_q_many", lambda t: ["diagrams", str(_law(t)), "--out", str(t / "d"),
                                   "--q", ",".join(["1"] * 9)],
     "at most 8 values"),
    ("diagrams_out_a_file", lambda t: ["diagrams", str(_law(t)), "--out", str(_law(t))],
     "--out = '{t}/law.toml': is a file, not a folder"),
    ("diagrams_limit_list", lambda t: ["diagrams", str(_law(t, '[friction]\nlimit = ["x"]\n')),
                                       "--out", str(t / "d")],
     "{t}/law.toml: friction.limit = ['x']: must be one of"),
    ("diagrams_friction_not_table", lambda t: ["diagrams", str(_law(t, "friction = 3\n")),
                                               "--out", str(t / "d")],
     "{t}/law.toml: friction = 3: must be a table"),
    ("diagrams_wear_q_0", lambda t: ["diagrams", str(_law(t, '[friction]\nlimit = "coulomb"\n'
                                                           "mu = 0.3\n[wear]\ngamma = 1.0\n"
                                                           "q = 0\n")),
                                     "--out", str(t / "d")],
     "{t}/law.toml: wear.q = 0: must be in (0, 20]"),
    ("fit_terms_0", lambda t: ["fit", "limit", str(_csv(t, TN)), "--terms", "0"],
     "--terms = 0: must be an integer in [1, 10]"),
    ("fit_terms_500", lambda t: ["fit", "limit", str(_csv(t, TN)), "--terms", "500"],
     "--terms = 500: must be an integer in [1, 10]"),
    ("fit_terms_text", lambda t: ["fit", "limit", str(_csv(t, TN)), "--terms", "two"],
     "--terms = 'two': must be an integer in [1, 10]"),
    ("fit_p_2", lambda t: ["fit", "limit", str(_csv(t, TN)), "--p", "2"],
     "--p = 2: must be in [0, 1]"),
    ("fit_limit_circle", lambda t: ["fit", "limit", str(_csv(t, TN)), "--limit", "circle"],
     "--limit = 'circle': must be one of 'fourier', 'elliptic', 'superelliptic'"),
    ("fit_binary", lambda t: ["fit", "limit", str(_bytes(t, bytes(range(256))))],
     "{t}/data.bin: data = '{t}/data.bin': is not a text (UTF-8) CSV file"),
    ("fit_same_beta", lambda t: ["fit", "limit", str(_csv(t, "beta,t_n\n" + "0.5,0.3\n" * 3))],
     "beta = 1 distinct direction: must have at least 3 distinct directions"),
    ("fit_negative_t_n", lambda t: ["fit", "limit", str(_csv(t, TN.replace("0.35", "-0.35")))],
     "{t}/data.csv: line 3: t_n = '-0.35': must be in (0, 1000]"),
    ("fit_t_n_1e308", lambda t: ["fit", "limit", str(_csv(t, TN.replace("0.35", "1e308")))],
     "{t}/data.csv: line 3: t_n = '1e308': must be in (0, 1000]"),
    ("fit_beta_1e308", lambda t: ["fit", "limit", str(_csv(t, TN.replace("0.4,", "1e308,")))],
     "{t}/data.csv: line 3: beta = '1e308': must be in [-1000, 1000]"),
    ("fit_rows", lambda t: ["fit", "limit", str(_csv(t, "beta,t_n\n" + "0.1,0.3\n" * 10001))],
     "data = '10001 rows': at most 10000 data rows"),
    ("fit_no_t_n_column", lambda t: ["fit", "limit", str(_csv(t, "beta,tn\n0,1\n1,1\n"))],
     "{t}/data.csv: columns = 'beta,tn': must include beta,t_n"),
    ("fit_missing_file", lambda t: ["fit", "limit", str(t / "none.csv")],
     "data = '{t}/none.csv': no such file"),
    ("fit_out_a_folder", lambda t: ["fit", "limit", str(_csv(t, TN)), "--out", str(t)],
     "--out = '{t}': is a folder; give a file name"),
    ("fit_out_under_a_file", lambda t: ["fit", "limit", str(_csv(t, TN)),
                                        "--out", str(_csv(t, TN) / "no" / "law.toml")],
     "--out = '{t}/data.csv/no/law.toml': lies under the file {t}/data.csv, not a folder"),
    ("fit_wear_negative_rate", lambda t: ["fit", "wear", str(_csv(t, WEAR.replace("0.03", "-3")))],
     "{t}/data.csv: line 3: wear_rate = '-3': must be in (0, 1e+30]"),
    ("plot_out_png_a_folder", lambda t: ["plot", str(t), "--field", "x",
                                         "--out", str(_folder(t, "p.png"))],
     "--out = '{t}/p.png': is a folder; give a file name"),
    ("plot_out_a_file", lambda t: ["plot", str(t), "--field", "x", "--out", str(_csv(t, "x", "f"))],
     "--out = '{t}/f': is a file; give a folder or a name ending in .png"),
    ("plot_out_under_a_file", lambda t: ["plot", str(t), "--field", "x",
                                         "--out", str(_csv(t, "x", "f") / "p.png")],
     "--out = '{t}/f/p.png': lies under the file {t}/f, not a folder"),
]  # fmt: skip


def _bytes(tmp_path, data):
    path = tmp_path / "data.bin"
    path.write_bytes(data)
    return path


@pytest.mark.parametrize(("argv", "expected"), [c[1:] for c in OPTION_CASES],
                         ids=[c[0] for c in OPTION_CASES])  # fmt: skip
def test_bad_option_exit_2_one_line(tmp_path, capsys, monkeypatch, argv, expected):
    monkeypatch.chdir(tmp_path)
    if expected.startswith("--out = '/proc") and not Path("/proc").is_dir():
        pytest.skip("no /proc")
    args = argv(tmp_path)
    created = sorted(p.name for p in tmp_path.iterdir())
    assert main(args) == 2
    captured = capsys.readouterr()
    err = _one_line(captured.err)
    assert expected.format(t=tmp_path) in err
    assert captured.out == ""  # fit prints nothing before its --out is known to be usable
    assert sorted(p.name for p in tmp_path.iterdir()) == created  # nothing written
