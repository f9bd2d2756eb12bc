"""The field path: a drone served by a separate process, reached with ``--drone ADDR``.

``field_drone`` starts ``ardrone-gcs sim --bind ADDR`` as a child process on a loopback address
of its own, on the drone's standard ports (navdata 5554, video 5555, AT 5556, control 5559),
exactly as a real AR.Drone serves them on its own Wi-Fi address; the station under test reaches it through
the same sockets and code as a real drone. At teardown the drone process is stopped (SIGTERM)
and must report that it received AT commands: a test marked ``field`` really flew that path.
"""

from __future__ import annotations

import os
import random
import re
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HOP = ROOT / "plans" / "hop.yaml"

#: the runtime paths a user can reach; each must be flown against a separate drone process
FIELD_PATHS = ("tui", "fly", "replay")


def station(*args: str, **kwargs) -> subprocess.Popen:
    """``python -m ardrone_gcs ARGS`` as a child process, output as text lines."""
    return subprocess.Popen([sys.executable, "-m", "ardrone_gcs", *args], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, bufsize=1, **kwargs)


@dataclass
class Output:
    """The lines a child process printed so far, read by a thread as they come."""

    proc: subprocess.Popen
    lines: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._changed = threading.Condition()
        self.closed = False                  # the process closed its output (it ended)
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            with self._changed:
                self.lines.append(line.rstrip("\n"))
                self._changed.notify_all()
        with self._changed:
            self.closed = True
            self._changed.notify_all()

    def wait_for(self, pattern: str, timeout_s: float, start: int = 0) -> re.Match | None:
        """The first match of ``pattern`` in a line from ``start`` on, waiting up to ``timeout_s``."""
        end = time.monotonic() + timeout_s
        with self._changed:
            while True:
                for line in self.lines[start:]:
                    if m := re.search(pattern, line):
                        return m
                left = end - time.monotonic()
                if left <= 0 or self.closed:
                    return None
                self._changed.wait(min(left, 0.2))

    def wait_closed(self, timeout_s: float) -> bool:
        """Wait until the process has closed its output."""
        end = time.monotonic() + timeout_s
        with self._changed:
            while not self.closed and time.monotonic() < end:
                self._changed.wait(0.2)
            return self.closed

    @property
    def text(self) -> str:
        return "\n".join(self.lines)


@dataclass
class FieldDrone:
    """A simulated AR.Drone 1.0 in its own process at ``address``."""

    address: str
    out: Output

    def landed_at(self, after: int = 0, timeout_s: float = 15.0) -> tuple[float, float] | None:
        """Where the drone process says the drone landed (a line printed after line ``after``)."""
        m = self.out.wait_for(r"landed at x=(-?\d+) y=(-?\d+)", timeout_s, start=max(after, 2))
        return (float(m[1]), float(m[2])) if m else None


def _free_loopback() -> str:
    rng = random.Random(os.getpid() * 7919 + time.monotonic_ns())
    return f"127.{rng.randint(1, 254)}.{rng.randint(0, 254)}.{rng.randint(2, 254)}"


@pytest.fixture
def field_drone():
    """A drone process on a loopback address of its own (see the module's docstring)."""
    for _ in range(5):
        address = _free_loopback()
        proc = station("sim", "--bind", address, "--duration", "300")
        out = Output(proc)
        if out.wait_for(r"^simulated AR\.Drone 1\.0 on .*: navdata 5554, video 5555, AT 5556",
                        20.0):
            break
        proc.kill()
        proc.wait(5)
    else:
        pytest.fail(f"the drone process did not start: {out.text}")
    drone = FieldDrone(address, out)
    try:
        yield drone
    finally:
        proc.send_signal(signal.SIGTERM)
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(5)
    served = out.wait_for(r"received (\d+) AT datagrams", 5.0)
    assert served is not None, out.text
    assert int(served[1]) > 0, "the station sent nothing to the drone process:\n" + out.text
    assert "Traceback" not in out.text, out.text


def pytest_configure(config):
    config.addinivalue_line("markers", "field(path): flies runtime path PATH (tui, fly, replay) "
                                       "against a separate drone process (--drone ADDR)")
