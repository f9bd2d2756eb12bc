"""Link latency over loopback with the simulator: navdata arrival -> answering AT*PCMD, cadence,
and the whole station's sense-to-act time.

The simulator's UDP server runs on 127.0.0.2 (free ports) and streams navdata (15 Hz, demo) and
bottom-camera video (15 fps); the DroneLink decodes every picture meanwhile. An ``on_navdata``
callback answers each navdata with a new motion, which the link sends at once (``send_now``).

* answer time: from the kernel's receive timestamp of the navdata datagram (SO_TIMESTAMPNS, so
  time spent waiting for the GIL counts) to the return of ``sendto`` of the answering AT
  datagram, both on CLOCK_REALTIME;
* cadence: intervals between the periodic sends of the ``link-sender`` thread, and their p99
  deviation from the 30 ms period ("jitter").

* sense to act (``sense_to_act_ms``): the whole station, as ``ardrone-gcs --sim`` runs it — the
  Runtime with the simulator in its own process, the link decoding every picture in its child
  process, the runtime's detector searching each for tags, the estimator and the autopilot flying
  ``plans/square.yaml``, and a thread reading a snapshot every ``ui.poll_s`` (0.2 s) as the TUI
  does (each snapshot is built under the runtime's lock: a navdata arriving meanwhile waits). From the
  kernel's receive stamp of a navdata datagram to the return of ``sendto`` of the AT datagram
  carrying the PCMD computed from it (sent on the navdata's own thread, in its wake-up), both on
  CLOCK_REALTIME; measured while the autopilot flies (engaged and airborne). The navdata
  socket is the product's (``StampedUdpTransport`` where the kernel gives stamps: the link
  reads each datagram with its stamp and answers it before reading the next), and the answer
  is matched to the navdata the link's thread was handling when it sent it.

The simulator runs in its own process (as a drone would), unless ``--in-process-sim``.
Usage: ``python benchmarks/link_latency.py [--seconds 20] [--json] [--compare]``; ``--compare``
also runs with each of the link's three latency measures switched off in turn (decoding in a
child process, real-time priority of the link's threads, 1 ms GIL switch interval), and
measures the machine's own timer floor (a bare thread's wake-up lateness) for comparison.
"""

from __future__ import annotations

import argparse
import json
import socket
import struct
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ardrone_gcs.link.drone_link import DroneLink, DronePorts  # noqa: E402
from ardrone_gcs.link.stats import percentile  # noqa: E402
from ardrone_gcs.link.transport import StampedUdpTransport, UdpTransport, kernel_stamps  # noqa: E402
from ardrone_gcs.messages import DroneCommand, Motion  # noqa: E402

SO_TIMESTAMPNS = getattr(socket, "SO_TIMESTAMPNS", 35)       # Linux value
HOST = "127.0.0.2"


class StampedUdp(UdpTransport):
    """The link's UdpTransport, also recording kernel receive stamps (navdata) and the return
    times of ``sendto`` (AT), for the link-only figure (``Recorder``) and the whole station's
    (``StationRecorder``)."""

    def __init__(self, bind: tuple[str, int], recorder: "Recorder | StationRecorder",
                 kind: str) -> None:
        super().__init__(bind)
        self._sock.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
        self._rec = recorder
        self._kind = kind

    def send(self, data: bytes, addr: tuple[str, int]) -> None:
        super().send(data, addr)
        if self._kind == "at":
            self._rec.sent(data, time.time(), threading.current_thread().name)

    def _recvfrom(self) -> tuple[bytes, tuple[str, int]]:
        data, anc, _flags, addr = self._sock.recvmsg(self.MAX_DATAGRAM, socket.CMSG_SPACE(16))
        if self._kind == "navdata" and len(data) >= 12:
            for level, kind, payload in anc:
                if level == socket.SOL_SOCKET and kind == SO_TIMESTAMPNS:
                    sec, nsec = struct.unpack("qq", payload[:16])
                    self._rec.arrived(struct.unpack_from("<I", data, 8)[0], sec + nsec * 1e-9)
        return data, addr


class StampedNav(StampedUdpTransport):
    """The product's navdata transport (``StampedUdpTransport``: the link reads what waits in
    the socket with the kernel's receive stamps), also recording each navdata's stamp by
    sequence (``now - age`` a microsecond after ``receive`` computed the age)."""

    def __init__(self, bind: tuple[str, int], recorder: "Recorder | StationRecorder") -> None:
        super().__init__(bind)
        self._rec = recorder

    def receive(self) -> tuple[bytes, tuple[str, int], float] | None:
        item = super().receive()
        if item is not None and len(item[0]) >= 12:
            self._rec.arrived(struct.unpack_from("<I", item[0], 8)[0], time.time() - item[2])
        return item


def _transports(rec: "Recorder | StationRecorder") -> tuple[UdpTransport, ...]:
    """The link's three transports as the product binds them (navdata stamped where the kernel
    gives stamps), each recording what the figures need."""
    nav: UdpTransport = StampedNav(("127.0.0.1", 0), rec) if kernel_stamps() \
        else StampedUdp(("127.0.0.1", 0), rec, "navdata")
    return (nav, StampedUdp(("127.0.0.1", 0), rec, "video"), StampedUdp(("127.0.0.1", 0), rec, "at"))


class Recorder:
    """Navdata arrival stamps by sequence, answer send times, periodic send times."""

    def __init__(self) -> None:
        self.arrival: dict[int, float] = {}
        self.answering: int | None = None        # set by the callback, on the navdata thread
        self.answers: dict[int, float] = {}
        self.periodic: list[float] = []
        self.active = False

    def arrived(self, seq: int, t: float) -> None:
        self.arrival.setdefault(seq, t)

    def sent(self, data: bytes, t: float, thread: str) -> None:
        if not self.active:
            return
        if thread == "link-sender":
            self.periodic.append(t)
        elif thread == "link-navdata" and self.answering is not None:
            self.answers.setdefault(self.answering, t)


def _serve(conn) -> None:
    """Child process: a SimServer on HOST until the parent says stop."""
    from ardrone_gcs.sim.server import SimServer

    server = SimServer(bind=HOST, navdata_port=0, video_port=0, at_port=0).start()
    conn.send(server.ports)
    conn.recv()
    server.close()


class _ChildServer:
    """The simulator in its own process (like a real drone: no GIL shared with the link)."""

    def __init__(self) -> None:
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, args=(child,), name="sim-server", daemon=True)
        self._proc.start()
        self.ports = self._conn.recv()

    def close(self) -> None:
        self._conn.send("stop")
        self._proc.join(5.0)


def run(seconds: float, in_process: bool = False, **link_kwargs: object) -> dict:
    rec = Recorder()
    if in_process:
        from ardrone_gcs.sim.server import SimServer
        server = SimServer(bind=HOST, navdata_port=0, video_port=0, at_port=0).start()
    else:
        server = _ChildServer()
    ports = server.ports
    transports = _transports(rec)

    def answer(nav, t):
        rec.answering = nav.sequence
        return DroneCommand(motion=Motion(yaw=(nav.sequence % 512) / 1024.0))

    link = DroneLink(HOST, ports=DronePorts(ports["navdata"], ports["video"], ports["at"]),
                     transports=transports, on_navdata=answer,  # type: ignore[arg-type]
                     **link_kwargs)  # type: ignore[arg-type]
    try:
        link.configure("general:navdata_options", (1 << 0) | (1 << 19))   # demo + video_stream
        link.start()
        end = time.monotonic() + 5.0
        while time.monotonic() < end:            # bring-up: bootstrap -> demo, video flowing
            st = link.stats()
            if st.video.decoded >= 5 and not st.navdata.bootstrap and st.navdata.accepted > 5:
                break
            time.sleep(0.05)
        before = link.stats()
        rec.active = True
        time.sleep(seconds)
        rec.active = False
        after = link.stats()
    finally:
        link.close()
        server.close()
    answers = [1000.0 * (t - rec.arrival[s]) for s, t in rec.answers.items() if s in rec.arrival]
    gaps = [1000.0 * (b - a) for a, b in zip(rec.periodic, rec.periodic[1:])]
    period_ms = 1000.0 * link.options.period_s
    jitter = [abs(g - period_ms) for g in gaps]
    if not answers or not gaps:
        raise SystemExit("no measurements: is the simulator streaming?")
    return {
        "answer_ms": {"p50": round(percentile(answers, 50), 3),
                      "p99": round(percentile(answers, 99), 3),
                      "max": round(max(answers), 3), "n": len(answers)},
        "cadence_ms": {"mean": round(sum(gaps) / len(gaps), 3),
                       "p99_jitter": round(percentile(jitter, 99), 3),
                       "max_jitter": round(max(jitter), 3), "n": len(gaps)},
        "video": {"pictures_decoded": after.video.decoded - before.video.decoded,
                  "decode_ms_mean": round(after.video.decode_ms_mean or 0.0, 2),
                  "dropped": after.video.dropped - before.video.dropped},
        "navdata_accepted": after.navdata.accepted - before.navdata.accepted,
        "rtt_ms": None if after.sender.rtt_s is None else round(1000.0 * after.sender.rtt_s, 3),
        "seconds": seconds, "link": {k: v for k, v in link_kwargs.items()},
        "priority": dict(link.priority),
        "simulator": "in-process" if in_process else "own process",
    }


class StationRecorder:
    """Navdata arrival stamps by sequence and, for each, the send time of the first AT datagram
    with a PCMD sent on the navdata's own thread while it was being handled (its answer)."""

    def __init__(self) -> None:
        self.arrival: dict[int, float] = {}
        self.handling: int | None = None     # the navdata the link-navdata thread handles now
        self.answers: dict[int, float] = {}
        self.grid_pcmds = 0
        self.active = False

    def arrived(self, seq: int, t: float) -> None:
        self.arrival.setdefault(seq, t)

    def sent(self, data: bytes, t: float, thread: str) -> None:
        if not self.active or b"AT*PCMD" not in data:
            return
        if thread == "link-navdata" and self.handling is not None:
            self.answers.setdefault(self.handling, t)
        elif thread == "link-sender":
            self.grid_pcmds += 1


def sense_to_act(seconds: float) -> dict:
    """The whole station flying a plan on the simulator: navdata on the wire -> its answer."""
    from ardrone_gcs.link.drone_link import DroneLink as _Link
    from ardrone_gcs.runtime import PartsFactory, Runtime, RuntimeConfig

    rec = StationRecorder()

    class Factory(PartsFactory):
        def make_drone_link(self, cfg, on_navdata):      # the product's link, stamped sockets
            link = _Link.from_config(cfg, on_navdata=on_navdata, transports=_transports(rec))
            session = link.navdata
            take = session.on_datagram

            def handled(data, addr, t):              # the navdata the thread answers now
                if len(data) >= 12:
                    rec.handling = struct.unpack_from("<I", data, 8)[0]
                return take(data, addr, t)

            session.on_datagram = handled            # type: ignore[method-assign]
            return link

    plan = Path(__file__).resolve().parents[1] / "plans" / "square.yaml"
    rt = Runtime(RuntimeConfig(mode="realtime", sim=True, sim_address=HOST, plan=plan), Factory())
    polls = 0
    try:
        rt.start()
        end = time.monotonic() + 20.0
        while not rt.start_autopilot():              # the checklist: navdata, video, a tag...
            if time.monotonic() > end:
                raise SystemExit("the autopilot did not start within 20 s")
            time.sleep(0.2)
        end = time.monotonic() + 15.0
        while rt.snapshot().navdata.control_state not in ("FLYING", "HOVERING"):
            if time.monotonic() > end:
                raise SystemExit("the drone did not take off within 15 s")
            time.sleep(0.05)
        before = rt.pipe.bundle.link.stats()
        rec.active = True
        stop = time.monotonic() + seconds
        poll_s = rt.config.station.ui.poll_s
        while time.monotonic() < stop:               # the TUI's poll (ui.poll_s)
            snap = rt.snapshot()
            polls += 1
            if not snap.autopilot.engaged:
                break
            time.sleep(poll_s)
        rec.active = False
        flown = seconds - max(0.0, stop - time.monotonic())
        after = rt.pipe.bundle.link.stats()
        detect = rt.snapshot().link.detect_fps
        errors = rt.snapshot().errors
    finally:
        rt.close()
    lat = [1000.0 * (t - rec.arrival[s]) for s, t in rec.answers.items() if s in rec.arrival]
    if not lat:
        raise SystemExit("no answers measured: did the autopilot fly?")
    return {"p50": round(percentile(lat, 50), 3), "p99": round(percentile(lat, 99), 3),
            "max": round(max(lat), 3), "n": len(lat),
            "navdata_accepted": after.navdata.accepted - before.navdata.accepted,
            "pictures_decoded": after.video.decoded - before.video.decoded,
            "detect_fps": detect, "grid_pcmds": rec.grid_pcmds, "snapshots": polls,
            "seconds_flown": round(flown, 1), "pipeline_errors": errors}


def timer_floor(seconds: float) -> dict:
    """Lateness of a bare thread (same priority as the sender) waking every 30 ms on
    ``Event.wait``, alone in the process: what the machine itself allows."""
    from ardrone_gcs.link.realtime import raise_thread_priority

    late: list[float] = []
    got: list[str] = []

    def body() -> None:
        got.append(raise_thread_priority())
        event = threading.Event()
        deadline = time.monotonic()
        end = deadline + seconds
        while deadline < end:
            deadline += 0.03
            event.wait(max(0.0, deadline - time.monotonic()))
            late.append(1000.0 * (time.monotonic() - deadline))

    thread = threading.Thread(target=body, name="timer-floor")
    thread.start()
    thread.join()
    return {"p50": round(percentile(late, 50), 3), "p99": round(percentile(late, 99), 3),
            "max": round(max(late), 3), "n": len(late), "priority": got[0]}


#: --compare: the link's defaults against each of its three measures switched off
VARIANTS = {
    "decode on a thread of the link's process": {"decode_in_process": False},
    "no thread priority": {"realtime": False, "nice": None},
    "CPython's 5 ms switch interval": {"switch_interval_s": None},
}


def _print(name: str, r: dict) -> None:
    a, c, v = r["answer_ms"], r["cadence_ms"], r["video"]
    print(f"{name}: {r['seconds']:.0f} s, {r['navdata_accepted']} navdata, "
          f"{v['pictures_decoded']} pictures decoded ({v['decode_ms_mean']} ms each), "
          f"simulator {r['simulator']}, priority {r['priority']}")
    print(f"  answer navdata -> AT*PCMD: p50 {a['p50']:.3f} ms, p99 {a['p99']:.3f} ms, "
          f"max {a['max']:.3f} ms (n={a['n']})")
    print(f"  cadence: mean {c['mean']:.3f} ms, p99 jitter {c['p99_jitter']:.3f} ms, "
          f"max jitter {c['max_jitter']:.3f} ms (n={c['n']})")
    print(f"  round trip REF -> navdata reporting it (link's estimate): {r['rtt_ms']} ms")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument("--in-process-sim", action="store_true",
                        help="run the simulator's server in this process (shares the GIL)")
    parser.add_argument("--compare", action="store_true",
                        help="also run with each of the link's latency measures switched off")
    args = parser.parse_args(argv)
    result = run(args.seconds, args.in_process_sim)
    result["sense_to_act_ms"] = sense_to_act(args.seconds)
    if args.compare:
        result["variants"] = {name: run(args.seconds, args.in_process_sim, **kw)
                              for name, kw in VARIANTS.items()}
        result["timer_floor_ms"] = timer_floor(min(args.seconds, 10.0))
    if args.json:
        print(json.dumps(result))
        return 0
    _print("link defaults", result)
    s = result["sense_to_act_ms"]
    print(f"whole station, navdata on the wire -> the autopilot's PCMD on the wire: p50 "
          f"{s['p50']:.3f} ms, p99 {s['p99']:.3f} ms, max {s['max']:.3f} ms (n={s['n']}, "
          f"{s['seconds_flown']} s flown, {s['pictures_decoded']} pictures decoded, detector "
          f"{s['detect_fps']} fps)")
    for name, r in result.get("variants", {}).items():
        _print(name, r)
    if "timer_floor_ms" in result:
        f = result["timer_floor_ms"]
        print(f"timer floor (a bare {f['priority']} thread waking every 30 ms, nothing else in "
              f"the process): lateness p50 {f['p50']:.3f} ms, p99 {f['p99']:.3f} ms, "
              f"max {f['max']:.3f} ms (n={f['n']})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
