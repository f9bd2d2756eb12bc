"""Key to visible effect in a real terminal: ``ardrone-gcs --sim`` in tmux, video at 15 fps.

The TUI runs in a detached tmux session (default 80x24) against the in-process UDP simulator,
so that navdata (15 Hz) and bottom-camera video (15 fps) are received, UVLC-decoded and searched
for tags the whole time. The script presses keys with ``tmux send-keys`` and polls
``tmux capture-pane`` until the screen shows the key's effect:

* ``h`` / ``f`` alternately (hover / flat trim, on the ground): the newest ``operator:`` line of
  the event log changes (the runtime path: key -> Runtime -> Snapshot -> panel -> terminal);
* ``?`` twice: the help page appears / disappears (the UI path alone; escape also closes it,
  but a lone escape waits for the terminal's escape-sequence timeout, so it is not timed);
* with ``--fly``, after the autopilot has taken off: ``w`` / ``s`` alternately (manual climb /
  descend): the autopilot panel's command line shows ``gaz +0.10`` / ``gaz -0.10``.

The time runs from just before ``tmux send-keys`` is spawned to the first capture that shows the
effect, so it includes two process spawns and tmux's own parsing: an upper bound of what a pilot
sees. ``tmux_floor`` is the same loop against ``cat`` echoing the typed keys (no app at all). Usage: ``python benchmarks/ui_latency.py [--presses 30] [--size 80x24] [--fly] [--poll-ms 10] [--json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

SESSION = f"gcs-latency-{os.getpid()}"


def tmux(*args: str) -> str:
    return subprocess.run(["tmux", *args], check=True, capture_output=True, text=True).stdout


def pane() -> str:
    return tmux("capture-pane", "-p", "-t", SESSION)


def wait_for(predicate, timeout_s: float, poll_s: float = 0.002) -> float | None:
    """Seconds until ``predicate(pane_text)`` holds, None on timeout."""
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < timeout_s:
        if predicate(pane()):
            return time.perf_counter() - t0
        time.sleep(poll_s)
    return None


def last_operator(text: str) -> str:
    lines = [line for line in text.splitlines() if "operator:" in line]
    return lines[-1].split("operator:")[1].strip(" │") if lines else ""


#: seconds between two captures while waiting for a key's effect (``--poll-ms``)
POLL_S = 0.010


#: (label, sent, seen) of every press, on time.monotonic() (the clock of ui_tracer's timeline)
PRESSES: list[tuple[str, float, float]] = []


def press(key: str, predicate, timeout_s: float = 2.0, label: str = "") -> float | None:
    t0 = time.monotonic()
    tmux("send-keys", "-t", SESSION, key)
    while time.monotonic() - t0 < timeout_s:
        if predicate(pane()):
            seen = time.monotonic()
            PRESSES.append((label or key, t0, seen))
            return seen - t0
        time.sleep(POLL_S)
    return None


def decompose(trace_file: str) -> dict[str, object]:
    """Split each press's time on the app's timeline (benchmarks/ui_tracer.py).

    Phases: ``send`` (tmux send-keys until the app's input thread has the key), ``queue`` (until
    the action runs, or for ``?`` until the next frame starts), ``draw`` (until the frame that
    shows it has been written and flushed), ``show`` (until a capture of the pane showed it).
    ``busy`` is what the event loop was doing between the key's arrival and its action: frames,
    polls and garbage collections that overlapped that wait.
    """
    events = []
    for line in open(trace_file):
        t, name, *rest = line.split()
        events.append((float(t), name, rest[0] if rest else ""))

    def first(name: str, after: float) -> float | None:
        return next((t for t, n, _ in events if n == name and t >= after), None)

    def overlap(name: str, t0: float, t1: float) -> float:
        total, start = 0.0, None
        for t, n, _ in events:
            if n == name + "+":
                start = t
            elif n == name + "-" and start is not None:
                total += max(0.0, min(t, t1) - max(start, t0))
                start = None
        return total

    rows = []
    for label, sent, seen in PRESSES:
        key = first("key", sent)
        if key is None or key > seen:
            continue
        start = first("act+", key) if label != "?" else first("frame+", key)
        if start is None or start > seen:
            start = first("frame+", key)
        done = first("act-", start) if label != "?" else start
        frame = first("frame-", done) if done is not None else None
        flush = first("flush", frame) if frame is not None else None
        if label == "?":            # a new screen takes a few frames: the last flush seen counts
            flush = max((t for t, n, _ in events if n == "flush" and t <= seen), default=None)
        if None in (start, done, frame, flush) or flush > seen:
            continue
        busy = {n: round(1000 * overlap(n, key, start), 1) for n in ("frame", "poll", "gc")}
        rows.append({"key": label, "total": round(1000 * (seen - sent), 1),
                     "send": round(1000 * (key - sent), 1), "queue": round(1000 * (start - key), 1),
                     "draw": round(1000 * (flush - start), 1), "show": round(1000 * (seen - flush), 1),
                     "busy": busy})
    rows.sort(key=lambda r: -r["total"])
    phases = {p: summary([r[p] / 1000 for r in rows]) for p in ("send", "queue", "draw", "show")}
    by_key = {}
    for key in sorted({r["key"] for r in rows}):
        mine = [r for r in rows if r["key"] == key]
        by_key[key] = {p: round(statistics.median(r[p] for r in mine), 1)
                       for p in ("total", "send", "queue", "draw", "show")}
    return {"decomposed": len(rows), "phases": phases, "median_by_key": by_key, "worst": rows[:5]}


def summary(samples: list[float]) -> dict[str, float]:
    ms = sorted(1000.0 * s for s in samples)
    p95 = ms[min(len(ms) - 1, int(round(0.95 * (len(ms) - 1))))]
    return {"n": len(ms), "min_ms": round(ms[0], 1), "median_ms": round(statistics.median(ms), 1),
            "p95_ms": round(p95, 1), "max_ms": round(ms[-1], 1)}


def floor(presses: int) -> dict[str, float]:
    """The measurement's own floor: the same send/capture loop against ``cat`` echoing a key."""
    tmux("new-session", "-d", "-s", SESSION, "-x", "80", "-y", "24", "cat")
    try:
        time.sleep(0.3)
        samples = []
        for i in range(presses):
            mark = "ab"[i % 2] * (i + 1)
            dt = press(mark, lambda t, mark=mark: mark in t.split("\n")[0] or
                       any(line.endswith(mark) for line in t.splitlines()))
            if dt is not None:
                samples.append(dt)
            tmux("send-keys", "-t", SESSION, "Enter")
            time.sleep(0.05)
        return summary(samples)
    finally:
        subprocess.run(["tmux", "kill-session", "-t", SESSION], capture_output=True)


def video_fps(text: str) -> float:
    for line in text.splitlines():
        if "vid" in line and "fps" in line:
            try:
                return float(line.split("vid")[1].split("fps")[0])
            except ValueError:
                pass
    return 0.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--presses", type=int, default=30)
    parser.add_argument("--size", default="80x24")
    parser.add_argument("--fly", action="store_true", help="also measure in flight (autopilot)")
    parser.add_argument("--poll-ms", type=float, default=10.0,
                        help="pause between two screen captures while waiting (default 10 ms). "
                             "Each capture spawns a tmux client: polling every 2 ms keeps about a "
                             "core busy and loads the machine under test; a pause of P ms adds at "
                             "most P ms (plus one capture) to each figure")
    parser.add_argument("--trace", metavar="FILE",
                        help="run the app under benchmarks/ui_tracer.py, write its timeline to FILE "
                             "and split each press into send / queue / draw / show")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    global POLL_S
    POLL_S = args.poll_ms / 1000.0
    if shutil.which("tmux") is None:
        print("tmux is needed", file=sys.stderr)
        return 2
    w, h = args.size.split("x")
    results: dict[str, object] = {"size": args.size, "poll_ms": args.poll_ms,
                                  "tmux_floor": floor(args.presses)}
    cmd = f"{sys.executable} -m ardrone_gcs --sim"
    if args.trace:
        tracer = os.path.join(os.path.dirname(os.path.abspath(__file__)), "ui_tracer.py")
        cmd = f"{sys.executable} {tracer} {os.path.abspath(args.trace)} --sim"
    tmux("new-session", "-d", "-s", SESSION, "-x", w, "-y", h, cmd)
    try:
        if wait_for(lambda t: video_fps(t) >= 14.0, 20.0, 0.1) is None:
            raise SystemExit(f"video never reached 14 fps:\n{pane()}")
        fps_seen = []
        operator, help_open, help_close = [], [], []
        for i in range(args.presses):
            key, want = ("h", "hover") if i % 2 == 0 else ("f", "flat trim")
            dt = press(key, lambda t, want=want: last_operator(t) == want, label=key)
            fps_seen.append(video_fps(pane()))
            if dt is not None:
                operator.append(dt)
            time.sleep(0.15)
        for i in range(args.presses // 2):
            dt = press("?", lambda t: "Press escape (q, ?) to close" in t, label="?")
            if dt is not None:
                help_open.append(dt)
            time.sleep(0.1)
            # "?" closes it too; escape would add the terminal's escape-sequence wait (~100 ms)
            dt = press("?", lambda t: "Press escape (q, ?) to close" not in t, label="?")
            if dt is not None:
                help_close.append(dt)
            time.sleep(0.1)
        results["operator_key"] = summary(operator) | {"missed": args.presses - len(operator)}
        results["help_open"] = summary(help_open)
        results["help_close"] = summary(help_close)
        results["video_fps_on_screen"] = {"min": min(fps_seen), "max": max(fps_seen)}
        if args.fly:
            tmux("send-keys", "-t", SESSION, "p")
            if wait_for(lambda t: "FLYING" in t.splitlines()[0], 30.0, 0.1) is None:
                raise SystemExit(f"the autopilot did not fly:\n{pane()}")
            time.sleep(3.0)
            manual = []
            for i in range(args.presses):
                key, want = ("w", "gaz +0.10") if i % 2 == 0 else ("s", "gaz -0.10")
                dt = press(key, lambda t, want=want: f"cmd {want}" in t, label=key)
                if dt is not None:
                    manual.append(dt)
                time.sleep(0.6)        # let the dead-man release between presses
            results["manual_key_in_flight"] = summary(manual) | {"missed": args.presses - len(manual)}
            results["video_fps_in_flight"] = video_fps(pane())
    finally:
        try:
            tmux("send-keys", "-t", SESSION, "C-q")     # in flight the first one only warns
            time.sleep(0.3)
            tmux("send-keys", "-t", SESSION, "C-q")
            time.sleep(2.0 if args.trace else 1.0)
        finally:
            subprocess.run(["tmux", "kill-session", "-t", SESSION], capture_output=True)
    if args.trace:
        results["trace"] = decompose(args.trace)
    if args.json:
        print(json.dumps(results))
    else:
        for name, value in results.items():
            print(f"{name}: {value}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
