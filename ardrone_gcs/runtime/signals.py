"""SIGINT and SIGTERM for what flies (fly, the TUI): an exception to unwind by, then land first.

``signals_raise()`` turns SIGTERM (as Python already does SIGINT) into ``Interrupted``, a
``KeyboardInterrupt`` carrying the signal, so that ``finally`` blocks run: the station lands the
drone before it leaves, and ``main`` exits with 128 + the signal's number (130 for SIGINT).
``defer_signals()`` holds further signals while the drone lands: a second Ctrl-C says that the
landing goes on (it is bounded in time) instead of abandoning a drone in the air.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Iterator
from types import FrameType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ardrone_gcs.runtime.core import Runtime

HANDLED = (signal.SIGINT, signal.SIGTERM)


class Interrupted(KeyboardInterrupt):
    """SIGINT or SIGTERM arrived: unwind (landing first), then exit 128 + ``signum``."""

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def exit_code(exc: KeyboardInterrupt) -> int:
    """128 + the signal of an ``Interrupted``; 130 for a plain Ctrl-C."""
    return exc.exit_code if isinstance(exc, Interrupted) else 128 + signal.SIGINT


def signal_name(exc: KeyboardInterrupt) -> str:
    """"SIGTERM" for an ``Interrupted`` by SIGTERM; "SIGINT" (Ctrl-C) otherwise."""
    return signal.Signals(exc.signum).name if isinstance(exc, Interrupted) else "SIGINT"


_deferred = threading.local()


def _raise(signum: int, frame: FrameType | None) -> None:
    if getattr(_deferred, "on", False):
        print(f"{signal.Signals(signum).name}: landing first (bounded in time); "
              "space/emergency in the TUI cuts the motors", file=sys.stderr, flush=True)
        return
    raise Interrupted(signum)


@contextlib.contextmanager
def signals_raise() -> Iterator[None]:
    """SIGINT and SIGTERM raise ``Interrupted`` in the main thread while inside."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.signal(s, _raise) for s in HANDLED}
    try:
        yield
    finally:
        for s, handler in old.items():
            signal.signal(s, handler)


@contextlib.contextmanager
def defer_signals() -> Iterator[None]:
    """Inside, SIGINT and SIGTERM (when ``signals_raise`` handles them) are noted, not raised."""
    before = getattr(_deferred, "on", False)
    _deferred.on = True
    try:
        yield
    finally:
        _deferred.on = before


def land_before_leaving(runtime: "Runtime", why: str) -> str | None:
    """Land first if the drone is in the air, saying so in one line on stdout (even with
    --quiet: ``why: the drone is in the air ... landed before leaving (...)``); further signals
    wait meanwhile. The outcome line, or None when the drone was not in the air."""
    with defer_signals():
        outcome = runtime.land_before_leaving(
            say=lambda line: _print(f"{why}: {line} ...", end=" "))
    if outcome is not None:
        _print(outcome)
    return outcome


def _print(line: str, end: str = "\n") -> None:
    try:
        print(line, end=end, flush=True)
    except OSError:                             # a closed stdout must not stop the landing
        pass
