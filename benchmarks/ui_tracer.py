"""Run ``ardrone-gcs`` with a timeline of its event loop written to a file (for ui_latency --trace).

Usage: ``python benchmarks/ui_tracer.py TRACE_FILE [ardrone-gcs arguments...]``.

Each line of TRACE_FILE is ``<time.monotonic()> <event> [<detail>]``; the clock is the system's
monotonic clock, the same in every process, so the benchmark that presses the keys can place its
own send and capture times on it. Events (``<name>+`` starts a span, ``<name>-`` ends it):

* ``key <k>``: the input thread has parsed key ``k`` and hands it to the event loop;
* ``act+ / act-``: an operator action's panel refresh (``refresh_panels(only=...)``);
* ``poll+ / poll-``: the regular snapshot poll and panel redraw;
* ``frame+ / frame-``: Textual's screen update (layout, compositor render, ``_display``);
* ``flush``: the writer thread has written a frame to the terminal and flushed it;
* ``gc+ <generation> / gc-``: a garbage collection.

The hooks wrap methods from outside the app; nothing here changes what the app does. Writes
are buffered in memory and saved at exit, so tracing costs the loop a list append per event.
"""

from __future__ import annotations

import atexit
import gc
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

EVENTS: list[tuple[float, str, str]] = []
GC_CPU: list[float] = []
now = time.monotonic


def mark(name: str, detail: str = "") -> None:
    EVENTS.append((now(), name, detail))


def wrap(cls: type, attr: str, before: str, after: str | None = None) -> None:
    original = getattr(cls, attr)

    def wrapper(self, *args, **kwargs):
        mark(before)
        try:
            return original(self, *args, **kwargs)
        finally:
            if after:
                mark(after)

    setattr(cls, attr, wrapper)


def install() -> None:
    from textual import events
    from textual.driver import Driver
    from textual.drivers._writer_thread import WriterThread
    from textual.screen import Screen

    from ardrone_gcs.ui.app import GcsApp

    wrap(Screen, "_on_timer_update", "frame+", "frame-")
    wrap(GcsApp, "poll", "poll+", "poll-")

    refresh = GcsApp.refresh_panels

    def refresh_panels(self, only=None):
        if only is None:
            return refresh(self)
        mark("act+", ",".join(only))
        try:
            return refresh(self, only)
        finally:
            mark("act-")

    GcsApp.refresh_panels = refresh_panels

    process = Driver.process_message

    def process_message(self, message):
        if isinstance(message, events.Key):
            mark("key", message.key)
        return process(self, message)

    Driver.process_message = process_message

    class TimedFile:
        """The terminal file of the writer thread: marks each flush (the end of a frame's write)."""

        def __init__(self, file) -> None:
            self._file = file

        def write(self, text: str) -> int:
            return self._file.write(text)

        def flush(self) -> None:
            self._file.flush()
            mark("flush")

        def __getattr__(self, name: str):
            return getattr(self._file, name)

    init = WriterThread.__init__

    def writer_init(self, file) -> None:
        init(self, TimedFile(file))

    WriterThread.__init__ = writer_init

    def on_gc(phase: str, info: dict) -> None:
        if phase == "start":
            mark("gc+", f'{info["generation"]}')
            GC_CPU.append(time.thread_time())
        else:
            cpu = 1000 * (time.thread_time() - GC_CPU.pop()) if GC_CPU else -1.0
            mark("gc-", f'{info["collected"]}/{info["uncollectable"]}/cpu={cpu:.1f}')

    gc.callbacks.append(on_gc)


def main() -> int:
    trace = Path(sys.argv[1])

    def heap() -> None:
        import collections
        objs = gc.get_objects()
        kinds = collections.Counter(type(o).__module__ + "." + type(o).__qualname__ for o in objs)
        with open(str(trace) + ".heap", "w") as f:
            f.write(f"tracked {len(objs)} frozen {gc.get_freeze_count()} counts {gc.get_count()}\n")
            for gen in range(3):
                f.write(f"generation {gen}: {len(gc.get_objects(gen))}\n")
            for name, n in kinds.most_common(40):
                f.write(f"{n:8d} {name}\n")
            del objs
            gc.set_debug(gc.DEBUG_SAVEALL)
            time.sleep(0.1)
            gc.collect()
            gc.set_debug(0)
            junk = collections.Counter(type(o).__module__ + "." + type(o).__qualname__
                                       for o in gc.garbage)
            f.write(f"garbage of one collection: {len(gc.garbage)}\n")
            for name, n in junk.most_common(25):
                f.write(f"{n:8d} {name}\n")
            gc.garbage.clear()
            for _ in range(3):
                w, c = time.perf_counter(), time.thread_time()
                found = gc.collect()
                f.write(f"gc.collect(): {found} found, wall {1000 * (time.perf_counter() - w):.1f} ms, "
                        f"cpu {1000 * (time.thread_time() - c):.1f} ms\n")

    if "--heap" in sys.argv:               # the heap as it is 25 s after start
        import threading
        threading.Timer(float(os.environ.get("UI_TRACER_HEAP_AT", "25")), heap).start()

    def save() -> None:
        trace.write_text("".join(f"{t:.6f} {name} {detail}\n" for t, name, detail in EVENTS))

    atexit.register(save)
    from ardrone_gcs.cli import UI_FPS
    os.environ.setdefault("TEXTUAL_FPS", UI_FPS)     # as the command line does, before Textual
    install()
    from ardrone_gcs.cli import main as cli_main
    try:
        return cli_main([a for a in sys.argv[2:] if a != "--heap"])
    finally:
        save()


if __name__ == "__main__":
    raise SystemExit(main())
