"""ProcessDecoder: UVLC decoding in a child process, so the link's threads never wait on its GIL.

Measured (benchmarks/link_latency.py): with ``decode_picture`` on a thread of the link's own
process, the GIL it holds between numpy calls delays the 30 ms sender and the navdata answer
by tens of milliseconds on a loaded machine; in a child process the video thread only waits on
a pipe (the GIL released) and reads the result back. The call is synchronous: the video thread
sends one datagram and blocks until the Picture (or the VideoError) comes back.

The picture crosses the pipe as its raw planes behind a small header (``pack_picture``), not
pickled: the parent's planes are read-only views of the bytes received (``unpack_picture``).
Session 8, a QCIF station picture, thread CPU: packing 54 -> 23 us and reading back 30 -> 8 us
back to back; one every 66 ms (cold caches) 0.26 -> 0.12 and 0.21 -> 0.16 ms. The child's
CPU at 15 pictures/s did not move measurably (its decode is most of it).
"""

from __future__ import annotations

import multiprocessing as mp
import pickle
import signal
import struct
import threading
from typing import TYPE_CHECKING, Any

import numpy as np

from ardrone_gcs.errors import LinkError, VideoError
from ardrone_gcs.threads import set_os_name

if TYPE_CHECKING:
    from ardrone_gcs.protocol.uvlc import Picture

#: a reply: b"P" and a picture (``pack_picture``), or b"E" and a pickled exception
PICTURE, ERROR = b"P", b"E"
#: width, height, frame number, quant, complete, GOB count, Y rows and columns, chroma rows
#: and columns (the GOB flags and quantisers follow, one byte each, then the three planes)
_HEAD = struct.Struct("<IIIIBIIIII")


def pack_picture(picture: "Picture") -> bytes:
    """A picture as one message: b"P", its header fields, then its Y, Cb and Cr bytes."""
    planes = [np.ascontiguousarray(picture.y, dtype=np.uint8),
              np.ascontiguousarray(picture.cb, dtype=np.uint8),
              np.ascontiguousarray(picture.cr, dtype=np.uint8)]
    y, cb, _ = planes
    head = _HEAD.pack(picture.width, picture.height, picture.frame_number, picture.quant,
                      bool(picture.complete), len(picture.gobs), y.shape[0], y.shape[1],
                      cb.shape[0], cb.shape[1])
    return b"".join([PICTURE, head, bytes(map(bool, picture.gobs)),
                     bytes(picture.gob_quants), *(a.data.cast("B") for a in planes)])


def unpack_picture(data: bytes) -> "Picture":
    """``pack_picture``'s message back to a Picture (its planes read-only views of ``data``)."""
    from ardrone_gcs.protocol.uvlc.picture import Picture

    width, height, frame, quant, complete, ngobs, yh, yw, ch, cw = _HEAD.unpack_from(data, 1)
    at = 1 + _HEAD.size
    gobs = tuple(bool(g) for g in data[at:at + ngobs])
    quants = tuple(data[at + ngobs:at + 2 * ngobs])
    at += 2 * ngobs
    y = np.frombuffer(data, np.uint8, yh * yw, at).reshape(yh, yw)
    at += yh * yw
    cb = np.frombuffer(data, np.uint8, ch * cw, at).reshape(ch, cw)
    cr = np.frombuffer(data, np.uint8, ch * cw, at + ch * cw).reshape(ch, cw)
    if at + 2 * ch * cw != len(data):
        raise ValueError(f"picture message of {len(data)} bytes, {at + 2 * ch * cw} expected")
    return Picture(y=y, cb=cb, cr=cr, width=width, height=height, frame_number=frame,
                   quant=quant, complete=bool(complete), gobs=gobs, gob_quants=quants)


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
            reply = pack_picture(decode_picture(data))
        except VideoError as exc:
            reply = ERROR + pickle.dumps(VideoError(str(exc)))
        except Exception as exc:           # a decoder bug: reported to the parent, not fatal
            reply = ERROR + pickle.dumps(RuntimeError(f"decoder: {type(exc).__name__}: {exc}"))
        try:
            conn.send_bytes(reply)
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
                reply = conn.recv_bytes()
            except (EOFError, OSError, BrokenPipeError) as exc:
                raise LinkError(f"decoder process lost: {type(exc).__name__}") from None
        kind = reply[:1]
        try:
            if kind == PICTURE:
                return unpack_picture(reply)
            error = pickle.loads(reply[1:]) if kind == ERROR else None
        except (ValueError, struct.error, pickle.UnpicklingError) as exc:
            raise LinkError(f"decoder process: unreadable reply ({exc})") from None
        if isinstance(error, BaseException):
            raise error
        raise LinkError("decoder process: unreadable reply")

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
