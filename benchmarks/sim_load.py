"""CPU load of the real-time simulator serving one loopback client: navdata + 15 fps video.

The server runs in its own process (``python -m ardrone_gcs sim`` on 127.0.0.4, free ports), so
its CPU time is measured alone: utime + stime from ``/proc/<pid>/stat`` over a window that
starts once the client is flying (after start-up and the floor raster build), divided by the
wall time of the window. The client (this process) triggers navdata and video, leaves bootstrap,
selects the camera, takes off and flies a slow turn while sending REF + PCMD every 30 ms, and
counts what it receives.

Usage: ``python benchmarks/sim_load.py [--seconds 10] [--runs 3] [--full] [--front] [--json]``.
``--full``: 200 Hz full navdata instead of 15 Hz demo; ``--front``: the QVGA front camera
instead of the bottom one. The best (lowest) run is reported, with all runs listed: other
engineers load the machine. ``--lockstep`` instead measures how many times faster than real
time the lockstep core runs a 60 s hover-and-turn flight, with and without bottom video, with
OpenCV on ``--opencv-threads`` threads (default 1: as the simulator's own process runs it,
``sim.server.serve_alone``; this process runs nothing else. 0 = OpenCV's default pool, whose
worker spins under load and makes ``lockstep_x_cpu`` swing: session 6 measured 25-40x between
equal runs).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ardrone_gcs.link.transport import UdpTransport  # noqa: E402
from ardrone_gcs.messages import Motion  # noqa: E402
from ardrone_gcs.protocol import at  # noqa: E402
from ardrone_gcs.protocol.navdata import NavdataState, decode_navdata  # noqa: E402

HOST = "127.0.0.4"
TICK = os.sysconf("SC_CLK_TCK")


def cpu_seconds(pid: int) -> float:
    """utime + stime of process ``pid`` in seconds (Linux /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def one_run(seconds: float, full: bool, front: bool) -> dict[str, float]:
    cmd = [sys.executable, "-m", "ardrone_gcs", "sim", "--bind", HOST, "--navdata-port", "0",
           "--video-port", "0", "--at-port", "0", "--duration", str(seconds + 30)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline() if proc.stdout else ""
        m = re.search(r"navdata (\d+), video (\d+), AT (\d+)", line)
        if not m:
            raise RuntimeError(f"the simulator did not report its ports: {line!r}")
        nav_port, vid_port, at_port = (int(g) for g in m.groups())
        nav, vid, cmd_t = (UdpTransport(("127.0.0.1", 0)) for _ in range(3))
        seq = 0

        def send(*makers) -> None:
            nonlocal seq
            data = b""
            for make in makers:
                seq += 1
                data += make(seq)
            cmd_t.send(data, (HOST, at_port))

        nav.send(b"\x01\x00\x00\x00", (HOST, nav_port))
        vid.send(b"\x01\x00\x00\x00", (HOST, vid_port))
        send(lambda s: at.config(s, "general:navdata_demo", not full))
        send(lambda s: at.config(s, "video:video_channel", 0 if front else 1))
        counts = {"navdata": 0, "video": 0, "video_bytes": 0}
        window: dict[str, float] = {}
        start = time.monotonic()
        warmup = 8.0                                 # floor build + take-off
        while True:
            now = time.monotonic() - start
            if now >= warmup and not window:
                window = {"cpu": cpu_seconds(proc.pid), "wall": time.monotonic()}
                counts = {k: 0 for k in counts}
            if now >= warmup + seconds:
                break
            for transport, kind in ((nav, "navdata"), (vid, "video")):
                while (got := transport.recv(0)) is not None:
                    counts[kind] += 1
                    if kind == "video":
                        counts["video_bytes"] += len(got[0])
                    else:
                        last = decode_navdata(got[0])
                        if last.has(NavdataState.COMMAND):
                            send(lambda s: at.ctrl(s, at.CTRL_ACK))
            motion = Motion(pitch=-0.1, yaw=0.2) if now > 6.0 else None
            send(lambda s: at.ref(s, takeoff=True), lambda s: at.pcmd(s, motion))
            time.sleep(0.03)
        cpu = cpu_seconds(proc.pid) - window["cpu"]
        wall = time.monotonic() - window["wall"]
        for t in (nav, vid, cmd_t):
            t.close()
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    return {"cpu_fraction": cpu / wall, "wall_s": wall, "navdata_hz": counts["navdata"] / wall,
            "video_fps": counts["video"] / wall,
            "picture_bytes": counts["video_bytes"] / max(1, counts["video"])}


def lockstep_speed(video: bool, seconds: float = 60.0) -> tuple[float, float]:
    """Simulated seconds per wall second, and per CPU second (this process's time: other
    work on the machine does not count), of a lockstep flight driven through the codecs."""
    from ardrone_gcs.sim import SimDrone, load_scenario

    drone = SimDrone(load_scenario(seed=1))
    if video:
        drone.bottom.prepare()
    start, cpu = time.perf_counter(), time.process_time()
    nav, vid, cmd = ("127.0.0.1", 1), ("127.0.0.1", 2), ("127.0.0.1", 3)
    drone.on_datagram(5554, b"\x01", nav, 0.0)
    seq, t = 0, 0.0
    if video:
        drone.on_datagram(5555, b"\x01", vid, 0.0)
        seq += 1
        drone.on_datagram(5556, at.config(seq, "video:video_channel", 1), cmd, 0.0)
    seq += 1
    drone.on_datagram(5556, at.config(seq, "general:navdata_demo", True), cmd, 0.0)
    while t < seconds:
        t = round(t + 0.03, 6)
        motion = Motion(pitch=-0.1, yaw=0.2) if t > 6.0 else None
        data = at.ref(seq + 1, takeoff=True) + at.pcmd(seq + 2, motion)
        seq += 2
        drone.on_datagram(5556, data, cmd, t)
        drone.advance(t)
        for port, payload, _ in drone.outgoing():
            if port == 5554:
                decode_navdata(payload)
    return seconds / (time.perf_counter() - start), seconds / (time.process_time() - cpu)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--full", action="store_true", help="200 Hz full navdata")
    parser.add_argument("--front", action="store_true", help="QVGA front camera")
    parser.add_argument("--json", action="store_true")
    parser.add_argument("--lockstep", action="store_true", help="lockstep speed instead")
    parser.add_argument("--opencv-threads", type=int, default=1,
                        help="--lockstep: OpenCV's threads (1: as the simulator's process; "
                             "0: OpenCV's default pool)")
    args = parser.parse_args()
    if args.lockstep:
        import cv2

        if args.opencv_threads > 0:
            cv2.setNumThreads(args.opencv_threads)
        threads = cv2.getNumThreads()
        runs = {f"{'video' if v else 'no_video'}": [lockstep_speed(v) for _ in range(args.runs)]
                for v in (False, True)}
        speeds = {k: max(r[0] for r in v) for k, v in runs.items()}
        cpu = {k: max(r[1] for r in v) for k, v in runs.items()}
        load = os.getloadavg()[0]
        if args.json:
            print(json.dumps({"lockstep_x_real_time": speeds, "lockstep_x_cpu": cpu,
                              "opencv_threads": threads, "load_average": load}))
        else:
            print(f"lockstep, 60 s flight, best of {args.runs}, OpenCV on {threads} thread(s) "
                  f"(load average {load:.1f}): "
                  f"{speeds['no_video']:.0f}x real time without video, "
                  f"{speeds['video']:.1f}x with 15 fps bottom video (render + UVLC encode); "
                  f"per CPU second {cpu['no_video']:.0f}x and {cpu['video']:.1f}x")
        return 0
    runs = [one_run(args.seconds, args.full, args.front) for _ in range(args.runs)]
    best = min(runs, key=lambda r: r["cpu_fraction"])
    result = {"mode": ("full" if args.full else "demo") + ("+front" if args.front else "+bottom"),
              "best": best, "runs": runs, "load_average": os.getloadavg()[0]}
    if args.json:
        print(json.dumps(result))
    else:
        print(f"simulator CPU, {result['mode']}, one loopback client, best of {len(runs)} runs "
              f"of {args.seconds:g} s (load average {result['load_average']:.1f}):")
        listed = ", ".join(f"{100 * r['cpu_fraction']:.1f} %" for r in runs)
        print(f"  CPU {100 * best['cpu_fraction']:.1f} % of one core (runs: {listed})")
        print(f"  received navdata {best['navdata_hz']:.1f} Hz, video {best['video_fps']:.1f} fps, "
              f"{best['picture_bytes']:.0f} bytes per picture")
    return 0


if __name__ == "__main__":
    sys.exit(main())
