"""Fixtures shared by the tests, and SIGINT as a terminal has it."""

import signal
import tempfile
from pathlib import Path

import pytest

# A test run started with & by a non-interactive shell (a CI script, nohup) inherits
# SIGINT ignored, and every run it starts keeps it ignored, as fefric does for a shell's
# background job: the tests of Ctrl-C need it as a terminal's job has it.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)


@pytest.fixture
def out_dir(tmp_path):
    """An output folder on tmpfs when there is one (run_scene fsyncs every step, which
    is several times slower on a disk-backed /tmp)."""
    shm = Path("/dev/shm")
    if shm.is_dir():
        with tempfile.TemporaryDirectory(dir=shm) as d:
            yield Path(d)
    else:
        yield tmp_path
