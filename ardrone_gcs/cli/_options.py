"""Option values checked as argparse reads them: ports, seeds, durations, speeds, finite numbers.

Each function here is an argparse ``type=``: a bad value becomes the parser's one-line error
(``ardrone-gcs fly: error: argument --timeout: ...``) and exit status 2, before anything runs.
``refuse`` is the same one-line error for an option that does not go with the others given.
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Callable

#: the largest seed: ``sim.scenario.SEED_MAX`` (not imported: it would load the simulator into
#: every command; tests/test_cli_errors.py checks the two agree)
SEED_MAX = 2**32 - 1

#: the longest run any duration option accepts (s): a week
DURATION_MAX_S = 7 * 24 * 3600.0
#: the fastest replay (times recorded time); --fast replays as fast as the machine can
SPEED_MAX = 10_000.0


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr (no usage block), exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message} (see {self.prog} --help)\n")
        raise SystemExit(2)


def _float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"{text!r}: expected a finite number")
    return value


def number(lo: float, hi: float, *, lo_open: bool = False, unit: str = "") -> Callable[[str], float]:
    """A finite float in ``lo..hi`` (``lo`` itself excluded with ``lo_open``)."""
    def parse(text: str) -> float:
        value = _float(text)
        if value < lo or value > hi or (lo_open and value == lo):
            low = f"> {lo:g}" if lo_open else f">= {lo:g}"
            raise argparse.ArgumentTypeError(f"{text!r}: expected a number {low} and <= {hi:g}{unit}")
        return value
    parse.__name__ = "number"
    return parse


def whole(lo: int, hi: int, what: str = "a whole number") -> Callable[[str], int]:
    """An int in ``lo..hi``."""
    def parse(text: str) -> int:
        try:
            value = int(text, 10)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{text!r}: expected {what} {lo}..{hi}")
        return value
    parse.__name__ = "whole"
    return parse


#: a UDP/TCP port; 0 asks the system for a free one
port = whole(0, 65535, "a port")
#: a simulator seed: the range a scenario file accepts
seed = whole(0, SEED_MAX, "a seed")
#: a duration in seconds: > 0, at most a week
duration = number(0.0, DURATION_MAX_S, lo_open=True, unit=" s")
#: a replay speed (times recorded time)
speed = number(0.0, SPEED_MAX, lo_open=True)


def refuse(parser_prog: str, message: str) -> int:
    """Print ``prog: error: message`` (one line) and return exit status 2."""
    sys.stderr.write(f"{parser_prog}: error: {message}\n")
    return 2
