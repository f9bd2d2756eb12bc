"""The whole station's CPU in flight: ``ardrone-gcs --sim`` in tmux, the TUI, decoder and simulator.

The TUI runs in a detached tmux session (default 120x40) against the UDP simulator served from a
child process, as a pilot runs it (navdata 15 Hz, bottom video 15 fps, recording to a temporary
log). Once the autopilot flies (``p``, the status line says FLYING) and after ``--settle`` s,
the CPU time (user + system, ``/proc/PID/stat``) of the app's process and of every process below
it (the video decoder, the simulator) is read twice, ``--seconds`` apart: ``station_cpu_percent``
is their sum in percent of one core (100 = one core busy). tmux itself is not counted.

Used by ``benchmarks/tui_cost.py --json`` (keys ``station_cpu_percent`` and ``station``);
``python benchmarks/station_cpu.py [--size 120x40] [--seconds 10] [--runs N] [--no-camera] [--json]``.
Runs differ by a few points (one 10-15 s window): ``--runs N`` flies N times and reports the
median run (``station_cpu_percent``) with every run's figure (``runs``). The machine may be
shared: read ``loadavg`` beside the figure.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TICK = os.sysconf("SC_CLK_TCK")


def _tmux(*args: str) -> str:
    return subprocess.run(["tmux", *args], check=True, capture_output=True, text=True).stdout


def _stat(pid: int) -> tuple[int, str, float] | None:
    """(parent pid, name, CPU seconds) of a process, None when it is gone."""
    try:
        raw = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    name = raw[raw.index("(") + 1: raw.rindex(")")]
    fields = raw[raw.rindex(")") + 2:].split()
    return int(fields[1]), name, (int(fields[11]) + int(fields[12])) / TICK


def _tree(root: int) -> dict[int, tuple[str, float]]:
    """Every process at or below ``root``: pid -> (name, CPU seconds)."""
    table = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit() and (s := _stat(int(entry))) is not None:
            table[int(entry)] = s
    out, todo = {}, [root]
    while todo:
        pid = todo.pop()
        if pid in table:
            out[pid] = (table[pid][1], table[pid][2])
            todo += [p for p, s in table.items() if s[0] == pid]
    return out


def _threads(pid: int) -> dict[int, tuple[str, float]]:
    """The threads of a process: tid -> (name, CPU seconds)."""
    out = {}
    try:
        tids = os.listdir(f"/proc/{pid}/task")
    except OSError:
        return out
    for tid in tids:
        try:
            raw = Path(f"/proc/{pid}/task/{tid}/stat").read_text()
            name = Path(f"/proc/{pid}/task/{tid}/comm").read_text().strip()
        except OSError:
            continue
        fields = raw[raw.rindex(")") + 2:].split()
        out[int(tid)] = (name, (int(fields[11]) + int(fields[12])) / TICK)
    return out


def _cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()[:80]
    except OSError:
        return "?"


def measure(size: str = "120x40", seconds: float = 10.0, settle: float = 3.0,
            camera: bool = True) -> dict[str, object]:
    """Fly the simulator from the TUI in tmux and measure the station's CPU (see the docstring)."""
    if shutil.which("tmux") is None:
        raise SystemExit("tmux is needed")
    session = f"gcs-cpu-{os.getpid()}"
    w, h = size.split("x")
    log = Path(tempfile.mkdtemp(prefix="gcs-cpu-")) / "flight.gcslog"
    env = f"PYTHONPATH={os.environ.get('PYTHONPATH', str(ROOT))}"
    cmd = f"exec env {env} {sys.executable} -m ardrone_gcs --sim --record {log}"
    _tmux("new-session", "-d", "-s", session, "-x", w, "-y", h, cmd)
    try:
        pid = int(_tmux("display-message", "-p", "-t", session, "#{pane_pid}").strip())

        def screen() -> str:
            return _tmux("capture-pane", "-p", "-t", session)

        def wait(pred, timeout: float) -> bool:
            end = time.monotonic() + timeout
            while time.monotonic() < end:
                if pred(screen()):
                    return True
                time.sleep(0.2)
            return False

        if not wait(lambda s: "READY" in s, 30.0):
            raise SystemExit(f"the checklist never got ready:\n{screen()}")
        if not camera:
            _tmux("send-keys", "-t", session, "v")          # fold the camera panel away
        _tmux("send-keys", "-t", session, "p")
        if not wait(lambda s: "FLYING" in s.splitlines()[0], 30.0):
            raise SystemExit(f"the autopilot did not fly:\n{screen()}")
        time.sleep(settle)
        load = os.getloadavg()
        before, t0, th0 = _tree(pid), time.monotonic(), _threads(pid)
        time.sleep(seconds)
        after, t1, th1 = _tree(pid), time.monotonic(), _threads(pid)
        shown = screen()
        wall = t1 - t0
        procs = []
        total = 0.0
        for p, (name, cpu) in after.items():
            if p in before:
                pct = 100.0 * (cpu - before[p][1]) / wall
                total += pct
                procs.append({"pid": p, "name": name, "cmd": _cmdline(p), "cpu_percent": round(pct, 1)})
        procs.sort(key=lambda d: -d["cpu_percent"])
        threads = sorted(((round(100.0 * (cpu - th0[t][1]) / wall, 1), "main" if t == pid else name)
                          for t, (name, cpu) in th1.items() if t in th0), reverse=True)
        still_flying = "FLYING" in shown.splitlines()[0] or "HOVERING" in shown.splitlines()[0]
        return {"station_cpu_percent": round(total, 1), "size": size, "seconds": round(wall, 1),
                "camera_panel": camera and "Camera" in shown, "flying_at_end": still_flying,
                "loadavg_before": [round(x, 2) for x in load], "processes": procs,
                "app_threads": [{"name": n, "cpu_percent": c} for c, n in threads if c > 0],
                "screen": shown}
    finally:
        try:
            _tmux("send-keys", "-t", session, "C-q")
            time.sleep(0.3)
            _tmux("send-keys", "-t", session, "C-q")
            time.sleep(0.5)
            _tmux("send-keys", "-t", session, "y")
            time.sleep(1.0)
        except subprocess.CalledProcessError:
            pass
        subprocess.run(["tmux", "kill-session", "-t", session], capture_output=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="120x40")
    parser.add_argument("--seconds", type=float, default=10.0)
    parser.add_argument("--settle", type=float, default=3.0)
    parser.add_argument("--no-camera", action="store_true", help="fold the camera panel away (v)")
    parser.add_argument("--screen", action="store_true", help="print the last screen too")
    parser.add_argument("--runs", type=int, default=1,
                        help="fly this many times, report the median run and every figure")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    if args.runs < 1:
        parser.error("--runs must be at least 1")
    results = [measure(args.size, args.seconds, args.settle, camera=not args.no_camera)
               for _ in range(args.runs)]
    results.sort(key=lambda r: float(r["station_cpu_percent"]))   # type: ignore[arg-type]
    result = results[len(results) // 2]
    if args.runs > 1:
        result["runs"] = [r["station_cpu_percent"] for r in results]
    screen = result.pop("screen")
    if args.json:
        print(json.dumps(result))
    else:
        for key, value in result.items():
            print(f"{key}: {value}")
    if args.screen:
        print(screen)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
