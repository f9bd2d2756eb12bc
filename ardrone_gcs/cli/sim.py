"""``ardrone-gcs sim``: serve the simulated AR.Drone 1.0 over UDP on a loopback address."""

from __future__ import annotations

import argparse
import ipaddress
import signal
import sys
import time
from typing import TYPE_CHECKING

from ardrone_gcs.cli import _options
from ardrone_gcs.config import resolve_station_config
from ardrone_gcs.errors import ArdroneError
from ardrone_gcs.protocol.wire import AT_PORT, CONTROL_PORT, NAVDATA_PORT, VIDEO_PORT

if TYPE_CHECKING:
    from ardrone_gcs.sim.drone import Truth

HELP = "serve the simulated AR.Drone 1.0 over UDP (navdata, video, AT) on a loopback address"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--bind", metavar="ADDR", default="127.0.0.2",
                        help="address to serve on (default 127.0.0.2, loopback); any address "
                             "outside 127.0.0.0/8 needs --allow-non-loopback")
    parser.add_argument("--allow-non-loopback", action="store_true",
                        help="permit --bind outside loopback (e.g. 0.0.0.0: every interface)")
    parser.add_argument("--navdata-port", type=_options.port, default=None, metavar="PORT",
                        help=f"navdata port (default: the configuration's, {NAVDATA_PORT}; 0 "
                             "picks a free one)")
    parser.add_argument("--video-port", type=_options.port, default=None, metavar="PORT",
                        help=f"video port (default: the configuration's, {VIDEO_PORT}; 0 picks "
                             "a free one)")
    parser.add_argument("--at-port", type=_options.port, default=None, metavar="PORT",
                        help=f"AT command port (default: the configuration's, {AT_PORT}; 0 "
                             "picks a free one)")
    parser.add_argument("--control-port", type=_options.port, default=None, metavar="PORT",
                        help=f"TCP control port of the configuration dump (default {CONTROL_PORT} "
                             "with the default UDP ports, else a free one)")
    parser.add_argument("--sim-config", metavar="FILE", default=argparse.SUPPRESS,
                        help="scenario (YAML: seed, start, wind, odometry_scale, ...)")
    parser.add_argument("--seed", type=_options.seed, default=None,
                        help="override the scenario's seed (0..2^32-1)")
    parser.add_argument("--config", dest="sim_station_config", metavar="FILE", default=None,
                        help="the station's configuration: its link section's ports are the "
                             "simulator's defaults (the options above override them)")
    parser.add_argument("--duration", type=_options.duration, default=None, metavar="S",
                        help="stop after S seconds (default: run until Ctrl-C)")
    parser.add_argument("--status", type=_options.duration, default=None, metavar="S",
                        help="print the true state every S seconds (default: never)")
    parser.add_argument("--quiet", action="store_true",
                        help="do not print the drone's flight-state changes (take-off, landed "
                             "at x y, emergency) as they happen")


def _check_bind(addr: str, allowed: bool) -> None:
    try:
        ip = ipaddress.ip_address(addr)
    except ValueError:
        raise ArdroneError(f"--bind {addr!r} is not an IP address") from None
    if not ip.is_loopback and not allowed:
        raise ArdroneError(f"--bind {addr} is not a loopback address; the simulator serves "
                           "loopback only unless --allow-non-loopback is given")


def _port(given: int | None, configured: int) -> int:
    return configured if given is None else given


def run(args: argparse.Namespace) -> int:
    from ardrone_gcs.sim import SimServer, load_scenario
    from ardrone_gcs.sim.server import serve_alone

    _check_bind(args.bind, args.allow_non_loopback)
    scenario = load_scenario(getattr(args, "sim_config", None), seed=args.seed)
    link = resolve_station_config(args.sim_station_config or getattr(args, "config", None)).link
    try:
        server = SimServer(scenario, bind=args.bind,
                           navdata_port=_port(args.navdata_port, link.navdata_port),
                           video_port=_port(args.video_port, link.video_port),
                           at_port=_port(args.at_port, link.at_port),
                           control_port=args.control_port)
    except OSError as exc:
        from ardrone_gcs.outputs import reason

        raise ArdroneError(f"cannot serve on {args.bind}: {reason(exc)}") from None
    ports = server.ports
    print(f"simulated AR.Drone 1.0 on {args.bind}: navdata {ports['navdata']}, "
          f"video {ports['video']}, AT {ports['at']}, control {ports.get('control', '-')} "
          f"(seed {scenario.seed})", flush=True)
    serve_alone()
    server.start()
    start = time.monotonic()
    next_status = start + args.status if args.status is not None else None
    state = None
    try:
        signal.signal(signal.SIGTERM, _stop)       # SIGTERM ends it as Ctrl-C does: cleanly
        while args.duration is None or time.monotonic() - start < args.duration:
            time.sleep(0.05)
            t = server.truth()
            name = flight_state(t)
            if name != state and not args.quiet:
                print(f"t={t.time_s - start:7.1f}s {name} at x={t.x:.0f} y={t.y:.0f} "
                      f"z={t.z:.0f} mm, yaw {t.yaw_deg:.1f} deg", flush=True)
            state = name
            if next_status is not None and time.monotonic() >= next_status:
                next_status += args.status
                print(f"t={t.time_s - start:7.1f}s x={t.x:7.0f} y={t.y:7.0f} z={t.z:5.0f} "
                      f"yaw={t.yaw_deg:6.1f} state={t.control_state} "
                      f"battery={t.battery_pct:5.1f}%", flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
    counters = server.counters()
    print(f"served {counters['navdata_sent']} navdata and {counters['video_sent']} video "
          f"datagrams; received {counters['at_datagrams']} AT datagrams "
          f"({counters['at_commands']} commands)", flush=True)
    if server.errors:
        print(f"{server.errors} errors, last: {server.last_error}", file=sys.stderr)
    return 0


def _stop(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def flight_state(t: "Truth") -> str:
    """The simulated drone's flight state in a pilot's words (the true one, not the navdata's)."""
    if t.emergency:
        return "EMERGENCY (motors cut)"
    if t.on_ground or not t.flying:
        return "landed"
    return "flying"
