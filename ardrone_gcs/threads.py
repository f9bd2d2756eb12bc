"""Threads and processes that carry their name down to the operating system.

Python (before 3.14) keeps a ``threading.Thread``'s name to itself: ``top -H``, ``ps -L``,
``/proc/PID/task/TID/comm`` and the station's CPU benchmark (``benchmarks/station_cpu.py``)
all see "python3". The station's workers are named after what they own (docs/DESIGN.md, the
map of the running station); :class:`NamedThread` and :func:`set_os_name` give the
kernel the same name (its first 15 bytes, Linux's limit; best effort, nothing elsewhere).
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys
import threading
from typing import Any, Callable

_PR_SET_NAME = 15                      # prctl(2)


def _load_prctl() -> Callable[..., Any] | None:
    if not sys.platform.startswith("linux"):
        return None
    try:
        prctl: Callable[..., Any] = ctypes.CDLL(ctypes.util.find_library("c")).prctl
        return prctl
    except (OSError, AttributeError):
        return None


_prctl = _load_prctl()


def set_os_name(name: str) -> None:
    """Name the calling thread for the OS (called by a process's main thread: the process, as
    ``ps`` lists it)."""
    if _prctl is not None:
        _prctl(_PR_SET_NAME, name.encode("utf-8", "replace")[:15], 0, 0, 0)


class NamedThread(threading.Thread):
    """A ``threading.Thread`` whose OS-level name is its ``name``."""

    def run(self) -> None:
        set_os_name(self.name)
        super().run()
