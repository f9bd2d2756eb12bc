"""Thread and process names reach the OS (Linux: /proc/self/task/TID/comm), as the map of the
running station in docs/DESIGN.md names them."""

from __future__ import annotations

import sys
import threading
from pathlib import Path

import pytest

from ardrone_gcs.threads import NamedThread

pytestmark = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="Linux names only")


def _comm(tid: int) -> str:
    return Path(f"/proc/self/task/{tid}/comm").read_text().strip()


def test_a_named_thread_carries_its_name_to_the_os() -> None:
    seen: list[str] = []
    ready = threading.Event()

    def work() -> None:
        seen.append(_comm(threading.get_native_id()))
        ready.set()

    t = NamedThread(target=work, name="runtime-detector-and-more", daemon=True)
    t.start()
    assert ready.wait(5.0)
    t.join(5.0)
    assert seen == ["runtime-detecto"]          # the kernel keeps 15 bytes


def test_a_plain_thread_does_not() -> None:
    """What NamedThread is for: Python 3.11's threads all read as the process's name."""
    seen: list[str] = []
    t = threading.Thread(target=lambda: seen.append(_comm(threading.get_native_id())),
                         name="runtime-pipeline")
    t.start()
    t.join(5.0)
    if sys.version_info < (3, 14):
        assert seen and seen[0] != "runtime-pipelin"
