"""Fixtures shared by the tests."""

import tempfile
from pathlib import Path

import pytest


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
