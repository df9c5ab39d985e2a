"""Helpers of the benchmark scripts: scenes, timing, tables, CSV, the machine."""

import copy
import csv
import math
import os
import platform
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from fefric.io.history import read_history
from fefric.io.run_folder import RunFolder
from fefric.io.scene import DEFAULT_SCENE, scene_from_dict
from fefric.run import run_scene

RESULTS = Path(__file__).resolve().parent.parent / "results" / "bench"
SHM = Path("/dev/shm")


def scratch_folder():
    """A temporary run folder on tmpfs (/dev/shm) where there is one: a run fsyncs its
    history row and checkpoint every step, which on a disk measures the disk."""
    return tempfile.TemporaryDirectory(dir=SHM if SHM.is_dir() else None)


#: the Coulomb block of the peer comparisons (felupe_compare.py, getfem_compare.py):
#: its box, E, ν, μ and the top face's press
PEER_BOX, PEER_E, PEER_NU, PEER_MU = (1.0, 1.0, 0.5), 1.0, 0.3, 0.3
PEER_PRESS = (0.0, 0.0, -0.01)


def peer_block_run(cells, press_steps, slide, slide_steps, pn, pt, backend):
    """fefric on the peers' block of hex1 ``cells``: pressed by PEER_PRESS in
    ``press_steps``, slid to ``slide`` in ``slide_steps``, penalties ``pn``, ``pt`` (E/h),
    Coulomb μ, on ``backend``. {"wall": s of run_scene, "forces": (steps, 3) of the plane
    on the block, "its": Newton iterations per step, "u": the final displacement}."""
    d = copy.deepcopy(DEFAULT_SCENE)
    d["solver"] = {"backend": backend}
    d["mesh"] = {"box": list(PEER_BOX), "cells": list(cells), "element": "hex1"}
    d["material"] = {"E": PEER_E, "nu": PEER_NU}
    d["contact"] = {"method": "penalty", "penalty_normal": pn, "penalty_tangential": pt}
    d["friction"] = {"limit": "coulomb", "mu": PEER_MU}
    d["load"] = [
        {"steps": press_steps, "displacement": list(PEER_PRESS)},
        {"steps": slide_steps, "displacement": list(slide)},
    ]
    scene = scene_from_dict(d)
    with scratch_folder() as out:  # tmpfs: the peers write no files
        start = time.perf_counter()
        summary = run_scene(scene, out, write=False)
        wall = time.perf_counter() - start
        h = read_history(out)
        arrays, _ = RunFolder(out, True).read_checkpoint()
    forces = np.column_stack([h["Fx"], h["Fy"], h["Fz"]])
    u = np.asarray(arrays["displacement"]).reshape(-1, 3)
    return {"wall": wall, "forces": forces, "its": list(summary.newton_iterations), "u": u}


def block_scene(cells, press_steps=1, slide_steps=10, friction=True, **overrides):
    """The default 3D block at ``cells``: press, then slide at an angle (the issue's scene:
    20x20x10, 1 + 10 steps)."""
    d = copy.deepcopy(DEFAULT_SCENE)
    d["mesh"]["cells"] = list(cells)
    if not friction:
        d.pop("friction")
    d["load"] = [
        {"steps": press_steps, "displacement": [0.0, 0.0, -0.01]},
        {"steps": slide_steps, "displacement": [0.05, 0.02, -0.01]},
    ]
    for key, value in overrides.items():
        d[key] = value
    return d


#: the 2D Hertz press of the benchmarks (the half cylinder of meshes/make_meshes.py, R = 1):
#: E, ν, the Hertz half-width A_HERTZ, its load P per unit thickness and peak pressure
HERTZ_E, HERTZ_NU, HERTZ_R, A_HERTZ = 1.0, 0.3, 1.0, 0.1
HERTZ_E_STAR = HERTZ_E / (1.0 - HERTZ_NU**2)
HERTZ_P = A_HERTZ**2 * math.pi * HERTZ_E_STAR / (4.0 * HERTZ_R)
HERTZ_P0 = math.sqrt(HERTZ_P * HERTZ_E_STAR / (math.pi * HERTZ_R))


def hertz_scene(mesh, penalty, segments):
    """The frictionless press of the half cylinder ``mesh`` by dead loads, one segment
    per (steps, fraction of HERTZ_P), at the normal penalty ``penalty`` (E/h)."""
    return {
        "mesh": {"file": str(mesh), "contact": "contact", "loaded": "loaded"},
        "material": {"E": HERTZ_E, "nu": HERTZ_NU},
        "plane": {"point": [0.0, 0.0], "normal": [0.0, 1.0]},
        "contact": {"method": "penalty", "penalty_normal": penalty},
        "load": [
            {"steps": steps, "displacement": [0.0, "free"], "force": ["free", -f * HERTZ_P]}
            for steps, f in segments
        ],
    }


def scene(d):
    return scene_from_dict(copy.deepcopy(d))


def condensed_matrix(d):
    """(K_reg, contact DOFs, model) of scene dict ``d`` as the condensed path builds them:
    K̄ of the first segment's load modes + springs on the contact DOFs."""
    import numpy as np
    import scipy.sparse as sp

    from fefric.fem import ConstrainedSystem
    from fefric.solve.model import build_model

    model = build_model(scene(d))
    modes = tuple(d["load"][0].get("modes", ("displacement",) * model.dim))
    system = ConstrainedSystem(model.stiffness, model.dim, model.block.loaded_nodes, modes)
    K = system.reduced_stiffness
    idx = system.reduced_index(model.contact_dofs.ravel())
    k = float(np.mean(K.diagonal()[idx]))
    A = (K + sp.csr_matrix((np.full(idx.size, k), (idx, idx)), shape=K.shape)).tocsr()
    return A, idx, model


class SolverSpy:
    """Records the Newton paths run_scene builds (to read their timings and stats)."""

    def __enter__(self):
        import fefric.solve.model as model

        self.solvers = []
        self._model = model
        self._make = model.make_path

        def make(*args, **kwargs):
            self.solvers.append(self._make(*args, **kwargs))
            return self.solvers[-1]

        model.make_path = make
        return self

    def __exit__(self, *exc):
        self._model.make_path = self._make


def timed(fn, *args, **kwargs):
    t = time.perf_counter()
    out = fn(*args, **kwargs)
    return time.perf_counter() - t, out


def table(rows, columns, title=None):
    """Print a Markdown table of dict rows; return its text."""
    lines = [] if title is None else [f"\n{title}\n"]
    lines.append("| " + " | ".join(columns) + " |")
    lines.append("|" + "---|" * len(columns))
    for row in rows:
        cells = []
        for c in columns:
            v = row.get(c, "")
            cells.append(f"{v:.4g}" if isinstance(v, float) else str(v))
        lines.append("| " + " | ".join(cells) + " |")
    text = "\n".join(lines)
    print(text, flush=True)
    return text


def write_csv(name, rows, columns):
    RESULTS.mkdir(parents=True, exist_ok=True)
    path = RESULTS / name
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {path}")
    return path


def machine():
    """nproc, CPU model, BLAS threads setting, load average."""
    try:
        cpu = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        model = next(
            (
                line.split(":", 1)[1].strip()
                for line in cpu.splitlines()
                if line.startswith("Model name")
            ),
            platform.processor(),
        )
    except OSError:
        model = platform.processor()
    return {
        "nproc": os.cpu_count(),
        "cpu": model,
        "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS", "unset"),
        "loadavg": " ".join(f"{x:.2f}" for x in os.getloadavg()),
    }


def add_growth_exponents(rows, last=None, keys=("step_s", "wall_s", "peak_mb")):
    """Add ``exponent_<key>`` to each row: the slope of log(key) against log(dofs) over
    the ``last`` rows (all if None), the growth exponent of a scaling table."""
    import numpy as np

    fit = rows if last is None else rows[-last:]
    if len(fit) < 2:
        return
    for key in keys:
        known = [r for r in fit if r.get(key) is not None]  # a measurement left out
        if len(known) < 2:
            continue
        k = np.polyfit(np.log([r["dofs"] for r in known]), np.log([r[key] for r in known]), 1)[0]
        for r in rows:
            r[f"exponent_{key}"] = float(k)


def run_sizes(script, sizes, max_dofs, timeout, budget, extra=()):
    """Run ``script --child NX,NY[,NZ]`` for each mesh size in its own process (a fresh
    peak memory each), smallest first, until a size has more than ``max_dofs`` DOFs,
    takes longer than ``timeout`` or its wall time exceeds ``budget``. Each child prints
    a JSON row as its last line; returns the rows. ``extra``: more arguments of the child."""
    import json
    import sys

    import numpy as np

    rows = []
    for cells in sizes:
        if len(cells) * np.prod(np.array(cells) + 1) > max_dofs:
            break
        cmd = [sys.executable, str(script), "--child", ",".join(map(str, cells)), *extra]
        try:
            proc = subprocess.run(
                cmd, capture_output=True, text=True, cwd=Path(script).parent, timeout=timeout
            )
        except subprocess.TimeoutExpired:
            print(f"{cells}: over {timeout:.0f} s, stopped")
            break
        if proc.returncode != 0:
            print(f"{cells}: failed\n{proc.stderr[-2000:]}")
            break
        row = json.loads(proc.stdout.strip().splitlines()[-1])
        rows.append(row)
        print(row, flush=True)
        if row["wall_s"] > budget:
            break
    return rows
