"""ProcessDecoder: UVLC decoding in a child process, so the link's threads never wait on its GIL.

Measured (benchmarks/link_latency.py): with ``decode_picture`` on a thread of the link's own
process, the GIL it holds between numpy calls delays the 30 ms sender and the navdata answer
by tens of milliseconds on a loaded machine; in a child process the video thread only waits on
a pipe (the GIL released) and unpickles the result. The call is synchronous: the video thread
sends one datagram and blocks until the Picture (or the VideoError) comes back.
"""

from __future__ import annotations

import multiprocessing as mp
import signal
import threading
from typing import Any

from ardrone_gcs.errors import LinkError, VideoError
from ardrone_gcs.threads import set_os_name


def _worker(conn: Any) -> None:
    """Child: decode each datagram received, reply with the Picture or the error.

    It ignores SIGINT, as the simulator's child does: a Ctrl-C in the terminal reaches the
    whole process group, and the station, landing the drone before it leaves, still decodes
    meanwhile; the parent ends the child when it closes (SIGTERM as a last resort).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    set_os_name("gcs-decoder")
    from ardrone_gcs.protocol.uvlc import decode_picture

    while True:
        try:
            data = conn.recv_bytes()
        except (EOFError, OSError):
            return
        if not data:
            return
        try:
            reply: Any = decode_picture(data)
        except VideoError as exc:
            reply = VideoError(str(exc))
        except Exception as exc:           # a decoder bug: reported to the parent, not fatal
            reply = RuntimeError(f"decoder: {type(exc).__name__}: {exc}")
        try:
            conn.send(reply)
        except (EOFError, OSError):
            return


class ProcessDecoder:
    """A callable ``bytes -> Picture`` backed by one child process (restarted if it dies)."""

    def __init__(self) -> None:
        self._ctx = mp.get_context("spawn")
        self._lock = threading.Lock()          # process and pipe handles
        self._call_lock = threading.Lock()
        self._proc: Any = None
        self._conn: Any = None
        self._closed = False
        self.restarts = 0

    def start(self) -> None:
        """Spawn the child (it imports the decoder while the link comes up)."""
        with self._lock:
            self._spawn()

    def _spawn(self) -> None:
        if self._closed:
            raise LinkError("decoder process closed")
        if self._proc is not None and self._proc.is_alive():
            return
        if self._proc is not None:
            self.restarts += 1
        parent, child = self._ctx.Pipe()
        proc = self._ctx.Process(target=_worker, args=(child,), name="link-video-decoder",
                                 daemon=True)
        proc.start()
        child.close()
        self._proc, self._conn = proc, parent

    def __call__(self, data: bytes) -> Any:
        """Decode one datagram in the child; raises VideoError like ``decode_picture``."""
        with self._call_lock:                  # one request and its reply at a time
            with self._lock:
                self._spawn()
                conn = self._conn
            try:
                conn.send_bytes(bytes(data))
                reply = conn.recv()
            except (EOFError, OSError, BrokenPipeError) as exc:
                raise LinkError(f"decoder process lost: {type(exc).__name__}") from None
        if isinstance(reply, BaseException):
            raise reply
        return reply

    def close(self, timeout_s: float = 0.3) -> None:
        """Stop the child (asked, then terminated); a blocked call then fails with LinkError."""
        with self._lock:
            self._closed = True
            proc, conn = self._proc, self._conn
        if proc is None:
            return
        try:
            conn.send_bytes(b"")
        except (OSError, ValueError):
            pass
        proc.join(timeout_s)
        if proc.is_alive():
            proc.terminate()
            proc.join(timeout_s)
        conn.close()
