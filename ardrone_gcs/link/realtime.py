"""Real-time helpers of the link's threads: scheduling priority and the GIL switch interval."""

from __future__ import annotations

import os
import sys
import threading

#: SCHED_FIFO priority asked for (low in the 1..99 range: above every normal thread, below
#: the kernel's own real-time threads)
FIFO_PRIORITY = 10


def raise_thread_priority(*, realtime: bool = True, nice: int | None = -10) -> str:
    """Best effort for the calling thread: SCHED_FIFO, else ``nice``; returns what it got.

    Meant for threads that sleep almost all the time (the sender does ~0.1 ms of work per
    30 ms): they cannot starve anything, but they run as soon as they wake. Where the system
    refuses (no CAP_SYS_NICE, not Linux) the thread stays as it was: "normal".
    """
    tid = threading.get_native_id()
    if realtime and hasattr(os, "sched_setscheduler"):
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(FIFO_PRIORITY))
            return "fifo"
        except OSError:
            pass
    if nice is not None and hasattr(os, "setpriority"):
        try:
            os.setpriority(os.PRIO_PROCESS, tid, nice)
            return f"nice {nice}"
        except OSError:
            pass
    return "normal"


class SwitchInterval:
    """Lower CPython's GIL switch interval while a link runs; ``restore`` puts it back."""

    def __init__(self, seconds: float | None) -> None:
        self._seconds = seconds
        self._old: float | None = None

    def apply(self) -> None:
        """Set the interval (no-op when None or already applied)."""
        if self._seconds is not None and self._old is None:
            self._old = sys.getswitchinterval()
            sys.setswitchinterval(self._seconds)

    def restore(self) -> None:
        """Put the previous interval back (no-op when not applied)."""
        if self._old is not None:
            sys.setswitchinterval(self._old)
            self._old = None
