"""The navdata answer's CPU with cold caches, offline: a lockstep flight of plans/square.yaml
with a buffer written over (``--thrash-mb``, 48 MB: more than the machine's L2 and L3) before
each navdata datagram, so that the answer (``Runtime._on_navdata``: the estimator, the
CurrentData, the autopilot's step and the PCMD's send) runs as it does live.

Why: live, the answer runs once every 67 ms and the simulator, the decoder and the detector run
in between; on this project's 2-core VM it costs about 5x its hot time (session 7). Measured in
session 8: the live callback 0.96 ms (instrumented, ``link_latency`` station), this harness
0.69-0.96 ms; the autopilot's step 0.58 ms live, 0.43-0.60 ms here, 0.13 ms hot. So a change to
the answer can be compared here in seconds and without the live run's noise (run base and new
alternately, several times: the machine's load still moves the figures).

The garbage collector is held off during the flight (collected between steps): live, no
collection ran in the navdata thread during an answer (0 of 418, session 8).

Usage: ``python benchmarks/answer_cold.py [--seconds 40] [--thrash-mb 48] [--split] [--json]``;
``--split`` also times the answer's parts (each wrapped: the wrappers cost a few us each);
``--thrash-mb 0`` writes nothing over (the lockstep's own simulator, decoding and detection still
run between two answers: not a hot figure).
JSON keys: ``callback_us`` and, with ``--split``, ``take_navdata_us``, ``update_current_us``,
``autopilot_step_us``, ``send_now_us``, each ``{p50, p90, n}``; ``thrash_mb``, ``seconds``.
"""

from __future__ import annotations

import argparse
import gc
import json
import sys
import time
from collections import defaultdict
from pathlib import Path
from typing import Any, Callable

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ardrone_gcs.autopilot import autopilot as autopilot_module  # noqa: E402
from ardrone_gcs.link import navdata_session, session_link  # noqa: E402
from ardrone_gcs.runtime import Runtime, core, pipeline  # noqa: E402

PLAN = Path(__file__).resolve().parents[1] / "plans" / "square.yaml"


def _percentile(values: list[float], p: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(p / 100.0 * len(ordered)))]


def measure(seconds: float = 40.0, thrash_mb: int = 48, split: bool = False) -> dict[str, Any]:
    """Fly, thrash before each navdata, time the answer (and its parts); us figures."""
    junk = np.zeros(max(1, thrash_mb * 1024 * 1024 // 8))
    times: dict[str, list[float]] = defaultdict(list)
    on = [False]
    inside = [False]                   # the parts are timed inside the answer only
    saved: list[tuple[Any, str, Callable[..., Any]]] = []

    def wrap(owner: Any, name: str, key: str) -> None:
        """Time ``owner.name``: the callback, and each part only inside it."""
        fn = getattr(owner, name)
        saved.append((owner, name, fn))
        outer = key == "callback"

        def timed(*args: Any, **kwargs: Any) -> Any:
            if not on[0] or not (outer or inside[0]):
                return fn(*args, **kwargs)
            inside[0] = True
            start = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                times[key].append(time.perf_counter() - start)
                if outer:
                    inside[0] = False
        setattr(owner, name, timed)

    on_datagram = navdata_session.NavdataSession.on_datagram
    saved.append((navdata_session.NavdataSession, "on_datagram", on_datagram))

    def thrashed(*args: Any, **kwargs: Any) -> Any:
        """Each navdata datagram after the caches were written over (the answer follows it)."""
        if on[0] and thrash_mb:
            junk.__iadd__(1.0)
        return on_datagram(*args, **kwargs)

    navdata_session.NavdataSession.on_datagram = thrashed  # type: ignore[method-assign]
    wrap(core.Runtime, "_on_navdata", "callback")
    if split:
        wrap(pipeline.Pipeline, "_take_navdata", "take_navdata")
        wrap(pipeline.Pipeline, "_update_current", "update_current")
        wrap(autopilot_module.Autopilot, "step", "autopilot_step")
        wrap(session_link.SessionLink, "send_now", "send_now")
    rt = Runtime.lockstep(plan=PLAN, seed=7)
    try:
        for _ in range(400):
            rt.step(0.05)
            if rt.start_autopilot():
                break
        for _ in range(400):
            rt.step(0.05)
            nav = rt.snapshot().navdata
            if nav is not None and nav.control_state in ("FLYING", "HOVERING"):
                break
        else:
            raise SystemExit("the drone did not take off")
        gc.disable()
        on[0] = True
        flown = 0.0
        while flown < seconds:
            rt.step(0.05)
            flown += 0.05
            gc.collect(0)
        on[0] = False
    finally:
        gc.enable()
        rt.close()
        for owner, name, fn in reversed(saved):
            setattr(owner, name, fn)
    out: dict[str, Any] = {"thrash_mb": thrash_mb, "seconds": seconds}
    for key in ("callback", "take_navdata", "update_current", "autopilot_step", "send_now"):
        v = times.get(key)
        if v:
            out[f"{key}_us"] = {"p50": round(1e6 * _percentile(v, 50), 1),
                                "p90": round(1e6 * _percentile(v, 90), 1), "n": len(v)}
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--seconds", type=float, default=40.0, help="simulated flight (s)")
    parser.add_argument("--thrash-mb", type=int, default=48,
                        help="buffer written over before each navdata (MB); 0 = hot")
    parser.add_argument("--split", action="store_true", help="also time the answer's parts")
    parser.add_argument("--json", action="store_true", help="one JSON object")
    args = parser.parse_args(argv)
    result = measure(args.seconds, args.thrash_mb, args.split)
    if args.json:
        print(json.dumps(result))
        return 0
    print(f"navdata answer, lockstep square flight, {args.thrash_mb} MB written over before "
          f"each navdata ({args.seconds:.0f} s):")
    for key, value in result.items():
        if key.endswith("_us"):
            print(f"  {key[:-3]:16s} p50 {value['p50']:7.1f} us  p90 {value['p90']:7.1f} us  "
                  f"(n {value['n']})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
