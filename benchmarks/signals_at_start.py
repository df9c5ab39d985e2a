"""What a Ctrl-C or SIGTERM does to ``fefric run`` (or ``fefric sweep``) while it starts:
the exit statuses of many real processes, each signalled a given time after numpy's
library is loaded (the imports of the solver, the scene, the model, the first steps).

A signal is right when the process ends with exit status 130 and the one line
"fefric: interrupted ..." (a sweep stopped before its first variant: "interrupted
before the sweep started; nothing written"). Anything else is counted, by exit status
and what stderr held (one line, more lines, a traceback): 0 (the signal was lost and the
run went on to its end), 1 (an error), −15 (killed by the signal's default action).

    python benchmarks/signals_at_start.py [--trials N] [--signal SIGTERM] [--parallel 2]
        [--command sweep]   (a sweep of 2 variants of the scene, on 1 local worker)
        [--delays 0,0.1,0.2,0.3,0.4,0.5]
        [--group]   (to the process group, as Ctrl-C on a terminal: its children too)
"""

import argparse
import collections
import os
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from _common import table, write_csv

from fefric.io.toml_writer import dumps

DELAYS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5)
#: 2D Coulomb, a press and 60 sliding steps: running for seconds after the signals
SCENE = {
    "mesh": {"box": [1.0, 0.5], "cells": [8, 4]},
    "friction": {"limit": "coulomb", "mu": 0.3},
    "load": [
        {"steps": 3, "displacement": [0.0, -0.001]},
        {"steps": 60, "displacement": [0.02, -0.001]},
    ],
    "output": {"every": 2},
}


def _write_input(folder, command):
    """The scene file, or a sweep file of two variants of it."""
    if command == "run":
        path = Path(folder) / "scene.toml"
        path.write_text(dumps(SCENE), encoding="utf-8")
        return [str(path)]
    path = Path(folder) / "sweep.toml"
    sweep = {"mode": "grid", "scene": SCENE, "parameters": {"friction": {"mu": [0.2, 0.3]}}}
    path.write_text(dumps(sweep), encoding="utf-8")
    return [str(path), "--workers", "1"]


def _loaded(pid, library="_multiarray_umath"):
    try:
        return library in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


def _one(delay, signum, command, group=False):
    """The exit status of one run signalled ``delay`` s after numpy loaded (``group``:
    its process group), and whether its stderr was the one line of an interrupt."""
    with tempfile.TemporaryDirectory() as folder:
        arguments = _write_input(folder, command)
        argv = [sys.executable, "-m", "fefric", command, *arguments]
        argv += ["--out", str(Path(folder) / "out"), "--quiet"]
        proc = subprocess.Popen(
            argv, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, start_new_session=True
        )
        while not _loaded(proc.pid):
            time.sleep(0.001)
        time.sleep(delay)
        if group:
            os.killpg(proc.pid, signum)
        else:
            proc.send_signal(signum)
        _, err = proc.communicate(timeout=300)
    if "Traceback" in err:
        return proc.returncode, "traceback"
    if err.count("\n") == 1 and err.startswith("fefric: interrupted"):
        return proc.returncode, "one line"
    return proc.returncode, "more lines"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=50, help="runs per delay")
    parser.add_argument("--signal", default="SIGTERM", choices=["SIGTERM", "SIGINT"])
    parser.add_argument("--parallel", type=int, default=2, help="runs at a time")
    parser.add_argument("--command", default="run", choices=["run", "sweep"])
    parser.add_argument(
        "--delays", default=",".join(f"{d:g}" for d in DELAYS), help="seconds, comma-separated"
    )
    parser.add_argument("--group", action="store_true", help="signal the process group")
    args = parser.parse_args()
    # a command started with & by a non-interactive shell ignores SIGINT, and so would
    # every run it starts (fefric keeps a signal ignored): take it as a terminal's
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signum = getattr(signal, args.signal)
    delays = [float(d) for d in args.delays.split(",")]
    jobs = [d for d in delays for _ in range(args.trials)]
    with ThreadPoolExecutor(args.parallel) as pool:
        outcomes = list(pool.map(lambda d: _one(d, signum, args.command, args.group), jobs))
    rows = []
    for delay in delays:
        counts = collections.Counter(o for d, o in zip(jobs, outcomes, strict=True) if d == delay)
        right = counts.pop((130, "one line"), 0)
        other = [f"{status} ({kind}): {n}" for (status, kind), n in counts.items()]
        rows.append(
            {
                "delay s": delay,
                "signal": args.signal,
                "runs": args.trials,
                "130, one line": right,
                "other (exit status: runs)": ", ".join(sorted(other)) or "none",
            }
        )
    columns = ["delay s", "signal", "runs", "130, one line", "other (exit status: runs)"]
    to = "its process group" if args.group else "its process"
    title = f"fefric {args.command} signalled ({to}) while it starts ({args.parallel} at a time)"
    table(rows, columns, title)
    name = f"{args.command}_{args.signal}{'_group' if args.group else ''}"
    write_csv(f"signals_at_start_{name}.csv", rows, columns)


if __name__ == "__main__":
    main()
