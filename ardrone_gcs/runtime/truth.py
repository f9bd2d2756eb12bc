"""TruthPoller: reads the real-time simulator's true pose off the UI's path (a pipe or a slow lock)."""

from __future__ import annotations

import threading
from collections.abc import Callable

from ardrone_gcs.runtime.protocols import TruePose

from ardrone_gcs.threads import NamedThread


class TruthPoller:
    """Calls ``read()`` every ``period_s`` in its own thread; ``latest(now)`` never blocks.

    ``read`` may block: the ``--sim`` simulator runs in a child process (``SimProcess``) and
    answers by pipe (``LinkError`` after 1 s); an in-process ``SimServer`` holds its lock while it
    renders and encodes a picture. Either way, asked from the snapshot path, it would stall the
    UI and the pipeline; ``latest`` only reads the last answer.
    """

    def __init__(self, read: Callable[[], TruePose], period_s: float = 0.2) -> None:
        self._read = read
        self._period = period_s
        self._value: TruePose | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.errors = 0

    def start(self) -> None:
        """Start polling (idempotent)."""
        if self._thread is None:
            self._thread = NamedThread(target=self._run, name="runtime-truth", daemon=True)
            self._thread.start()

    def close(self) -> None:
        """Stop polling; bounded join."""
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
            self._thread = None

    def latest(self, now: float | None = None) -> TruePose | None:
        """The last value read (None before the first read)."""
        return self._value

    def _run(self) -> None:
        while not self._stop.is_set():
            try:
                self._value = self._read()
            except Exception:                      # counted, never fatal to the loop
                self.errors += 1
            self._stop.wait(self._period)
