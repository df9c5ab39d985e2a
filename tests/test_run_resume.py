"""A real run killed in the middle and resumed matches the uninterrupted run."""

import csv
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import meshio
import numpy as np
import pytest

SCENE = """
[mesh]
box = [1.0, 1.0, 0.5]
cells = [5, 5, 3]
[material]
E = 1.0
nu = 0.3
[friction]
limit = "elliptic"
c1 = 0.4
c2 = 0.2
theta = 0.5
potential = "elliptic"
p = 0.5
[wear]
gamma = 0.01
q = 2.0
counterface_fraction = 0.3
[[load]]
steps = 3
displacement = [0.0, 0.0, -0.01]
[[load]]
steps = 40
displacement = [0.08, 0.03, -0.01]
"""


def _run(args, **kw):
    cmd = [sys.executable, "-m", "fefric", "run", *args]
    return subprocess.Popen(cmd, stderr=subprocess.PIPE, stdout=subprocess.PIPE, **kw)


def _rows(folder):
    with open(Path(folder) / "history.csv", newline="") as f:
        return list(csv.DictReader(f))


def _numbers(rows):
    keys = [k for k in rows[0] if k != "wall_s"]
    return np.array([[float(r[k]) for k in keys] for r in rows])


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_killed_run_resumes_identically(tmp_path, sig):
    scene = tmp_path / "scene.toml"
    scene.write_text(SCENE)
    full, cut = tmp_path / "full", tmp_path / "cut"
    assert _run([str(scene), "--out", str(full), "--quiet"]).wait(timeout=300) == 0

    proc = _run([str(scene), "--out", str(cut), "--quiet"])
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline:  # wait for some converged steps, then kill
        if (cut / "history.csv").exists() and len(_rows(cut)) >= 12:
            break
        time.sleep(0.05)
    os.kill(proc.pid, sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err.decode()
    kept = _rows(cut)
    assert 12 <= len(kept) < 43, "the kill must land mid-run"
    assert b"Traceback" not in err
    # what was kept is a valid, readable series up to the last converged step
    assert len(list(cut.glob("step_*.vtu"))) >= len(kept) - 1

    resumed = _run([str(scene), "--resume", str(cut), "--quiet"])
    _, err = resumed.communicate(timeout=300)
    assert resumed.returncode == 0, err.decode()

    a, b = _numbers(_rows(full)), _numbers(_rows(cut))
    assert a.shape == b.shape
    np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-15)
    last = sorted(full.glob("step_*.vtu"))[-1].name
    ma, mb = meshio.read(full / last), meshio.read(cut / last)
    assert set(ma.point_data) == set(mb.point_data)
    for name in ma.point_data:
        np.testing.assert_allclose(mb.point_data[name], ma.point_data[name], rtol=1e-12, atol=1e-15)
