"""Test-suite guards: no socket may send to or connect to an address outside 127.0.0.0/8."""

from __future__ import annotations

import os
import sys
from pathlib import Path

# One worker thread for OpenBLAS and OpenCV, in this process and (inherited) in every child
# process a test starts (``ardrone-gcs sim --bind``, ``fly``, ...). Set before numpy or cv2 is
# imported (no plugin imports them earlier). The suite runs on 2 shared cores: the libraries'
# own thread pools (2 threads each) for a QCIF picture's DCT, a 176x144 detection or the
# camera's warp cost more in waking and waiting than they save, and on a loaded machine a
# pool waits for a core another process holds (test_lockstep's flight: 10.5 s -> 3.7 s at
# load 4.5). The same calls compute the same results; only the number of threads differs.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OPENCV_FOR_THREADS_NUM", "1")

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import netguard  # noqa: E402  (the guard lives in tests/netguard.py)

#: the fixtures the tests read (real navdata captures, SDK-decoded video vectors), kept in the
#: repository: see tests/fixtures/README.md
FIXTURES = Path(__file__).resolve().parent / "fixtures"


def pytest_configure(config):
    """Install the guard before any test module is imported; the built-in configuration, not
    a developer's own file ($ARDRONE_GCS_CONFIG empty = the defaults)."""
    netguard.install()
    os.environ["ARDRONE_GCS_CONFIG"] = ""


def pytest_unconfigure(config):
    netguard.uninstall()


@pytest.fixture(scope="session")
def fixtures_dir() -> Path:
    """``tests/fixtures``: the navdata captures and video vectors (see its README.md)."""
    if not FIXTURES.is_dir():
        pytest.fail(f"{FIXTURES} is missing: the test fixtures live there")
    return FIXTURES
