"""``SimProcess``: the real-time ``SimServer`` in a child process, asked for its truth by pipe.

Rendering the floor and UVLC-encoding 15 pictures a second hold the GIL for milliseconds at a
time; served in the ground station's own process, the simulator delays the UI's key handling
and the link's 30 ms command cadence. In a child process (start method 'spawn': nothing of the
parent's threads or sockets is inherited) it shares neither. The child binds its UDP (and TCP
control) ports, reports them (or the error that stopped it: a ``UserFileError`` keeps its text)
and then answers requests on its pipe: ``truth``, ``counters``, ``stop``. When the pipe closes
(the parent died, however) the child closes its server and exits: it never outlives the parent.
"""

from __future__ import annotations

import itertools
import multiprocessing as mp
import signal
import threading
import time
from typing import Any

from ardrone_gcs import errors
from ardrone_gcs.errors import ArdroneError, LinkError, UserFileError
from ardrone_gcs.link.transport import Address
from ardrone_gcs.sim.scenario import Scenario
from ardrone_gcs.threads import set_os_name

START_TIMEOUT_S = 30.0          # spawn + imports on a loaded machine, then the sockets
REPLY_TIMEOUT_S = 1.0
STOP_TIMEOUT_S = 1.0


def _error_payload(exc: BaseException) -> tuple[str, Any]:
    """An exception as plain data (UserFileError does not survive pickling as it is)."""
    if isinstance(exc, UserFileError):
        return ("UserFileError", (exc.path, exc.problems))
    name = type(exc).__name__
    if isinstance(exc, ArdroneError) and getattr(errors, name, None) is type(exc):
        return (name, str(exc))
    return ("", f"{name}: {exc}")


def _rebuild(payload: tuple[str, Any]) -> ArdroneError:
    """The parent's exception of a child's error payload (same class, same text)."""
    name, data = payload
    if name == "UserFileError":
        return UserFileError(data[0], [tuple(p) for p in data[1]])
    cls = getattr(errors, name, None) if name else None
    if isinstance(cls, type) and issubclass(cls, ArdroneError):
        return cls(data)
    return LinkError(f"simulator process: {data}")


def _serve(conn: Any, scenario: Scenario | None, options: dict[str, Any]) -> None:
    """Child: a SimServer until told to stop or until the parent's end of the pipe closes."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)       # Ctrl-C is the parent's to handle
    set_os_name("gcs-sim")
    from ardrone_gcs.sim.server import SimServer, serve_alone

    try:
        serve_alone()
        server = SimServer(scenario, **options)
        server.start()
    except BaseException as exc:  # noqa: BLE001 - every start-up error goes to the parent
        try:
            conn.send(("error", _error_payload(exc)))
        except (OSError, ValueError):
            pass
        return
    try:
        conn.send(("ready", server.ports))
        while True:
            try:
                request = conn.recv()
            except (EOFError, OSError):                 # the parent is gone
                return
            if not isinstance(request, tuple) or request[1] == "stop":
                return
            rid, what = request
            try:
                reply: Any = ("ok", _answer(server, what))
            except Exception as exc:  # noqa: BLE001 - reported, the server goes on
                reply = ("error", _error_payload(exc))
            conn.send((rid, reply))
    except (EOFError, OSError):
        return
    finally:
        server.close()


def _answer(server: Any, what: str) -> Any:
    if what == "truth":
        return server.truth()
    if what == "counters":
        return server.counters()
    if what == "errors":
        return (server.errors, server.last_error)
    raise errors.InternalError(f"unknown request {what!r}")


class SimProcess:
    """The ``SimServer`` of ``scenario`` served from a child process on ``bind``.

    Same keyword arguments as ``SimServer`` (ports 0 = free ones, the default here). ``start()``
    returns once the child serves (or raises its error); ``truth()`` and ``counters()`` ask the
    child (bounded by ``REPLY_TIMEOUT_S``); ``close()`` stops and joins it within ~1 s.
    """

    def __init__(self, scenario: Scenario | None = None, *, bind: str = "127.0.0.2",
                 navdata_port: int = 0, video_port: int = 0, at_port: int = 0,
                 control_port: int | None = None, start_timeout_s: float = START_TIMEOUT_S,
                 host: str | None = None) -> None:
        self.host = host if host is not None else bind
        self._scenario = scenario
        self._options = dict(bind=self.host, navdata_port=navdata_port, video_port=video_port,
                             at_port=at_port, control_port=control_port)
        self._start_timeout = start_timeout_s
        self._ctx = mp.get_context("spawn")
        self._lock = threading.Lock()                   # process and pipe handles
        self._call = threading.Lock()                   # one request and its reply at a time
        self._ids = itertools.count(1)
        self._proc: Any = None
        self._conn: Any = None
        self._ports: dict[str, int] = {}
        self._closed = False

    # -- life cycle ------------------------------------------------------------------------
    def start(self) -> "SimProcess":
        """Spawn the child and wait until it serves; its start-up error is raised here."""
        if self._proc is not None:
            return self
        if self._closed:
            raise LinkError("simulator process closed")
        parent, child = self._ctx.Pipe()
        proc = self._ctx.Process(target=_serve, args=(child, self._scenario, self._options),
                                 name="sim-server", daemon=True)
        proc.start()
        child.close()                  # the child's end lives in the child only: EOF if it dies
        self._proc, self._conn = proc, parent
        try:
            kind, data = self._first_message()
        except BaseException:
            self.close()
            raise
        if kind != "ready":
            self.close()
            raise _rebuild(data)
        self._ports = dict(data)
        return self

    def _first_message(self) -> tuple[str, Any]:
        end = time.monotonic() + self._start_timeout
        while time.monotonic() < end:
            try:
                if self._conn.poll(0.1):
                    return self._conn.recv()
            except (EOFError, OSError):
                break
            if not self._proc.is_alive() and not self._conn.poll(0):
                break
        self._proc.join(1.0)                            # gone (or going): its exit code
        code = self._proc.exitcode
        if code is None:
            raise LinkError(f"simulator process not serving after {self._start_timeout:.0f} s")
        raise LinkError(f"simulator process exited (code {code}) before serving")

    def close(self) -> None:
        """Ask the child to stop, join it (terminated if it does not stop in time); idempotent."""
        with self._lock:
            self._closed = True
            proc, conn = self._proc, self._conn
            self._proc = None
        if proc is None:
            return
        asking = self._call.acquire(timeout=0.2)        # a request in flight: do not interleave
        try:
            conn.send((0, "stop"))
        except (OSError, ValueError):
            pass
        finally:
            if asking:
                self._call.release()
        proc.join(STOP_TIMEOUT_S * 0.7)
        if proc.is_alive():
            proc.terminate()
            proc.join(STOP_TIMEOUT_S * 0.3)
        if proc.is_alive():
            proc.kill()
            proc.join(1.0)
        conn.close()

    def __enter__(self) -> "SimProcess":
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.close()

    @property
    def pid(self) -> int | None:
        """The child's process id (None before start and after close)."""
        return None if self._proc is None else self._proc.pid

    # -- like SimServer --------------------------------------------------------------------
    @property
    def ports(self) -> dict[str, int]:
        """The child's bound ports: {"navdata", "video", "at"} and "control" when open."""
        return dict(self._ports)

    def address(self, name: str) -> Address:
        """(host, port) of the "navdata", "video" or "at" endpoint."""
        return (self.host, self._ports[name])

    def truth(self) -> Any:
        """The simulated drone's true state now, from the child (LinkError if it is gone)."""
        return self._ask("truth")

    def counters(self) -> dict[str, int]:
        """The child's counters (as ``SimServer.counters()``)."""
        return dict(self._ask("counters"))

    def server_errors(self) -> tuple[int, str | None]:
        """The child server's error count and last error."""
        count, last = self._ask("errors")
        return int(count), last

    def _ask(self, what: str) -> Any:
        with self._call:
            with self._lock:
                if self._proc is None:
                    raise LinkError("simulator process not running")
                conn = self._conn
            rid = next(self._ids)
            end = time.monotonic() + REPLY_TIMEOUT_S
            try:
                conn.send((rid, what))
                while True:
                    left = end - time.monotonic()
                    if left <= 0 or not conn.poll(left):
                        raise LinkError(f"simulator process: no answer to {what!r}")
                    got, reply = conn.recv()
                    if got == rid:               # a late answer to a timed-out request: skip
                        break
            except (EOFError, OSError, ValueError) as exc:     # ValueError: closed meanwhile
                raise LinkError(f"simulator process lost: {type(exc).__name__}") from None
        kind, data = reply
        if kind != "ok":
            raise _rebuild(data)
        return data
