"""The ``ardrone-gcs`` command line: the TUI by default, and one subcommand per module here.

Each subcommand lives in its own module of this package, named in ``SUBCOMMANDS``, and provides
``HELP`` (one line), ``add_arguments(parser)`` and ``run(args) -> int``.
"""

from __future__ import annotations

import argparse
import errno
import importlib
import os
import sys
from types import ModuleType

from ardrone_gcs import __version__
from ardrone_gcs.cli._options import OneLineParser
from ardrone_gcs.errors import ArdroneError, UserFileError
from ardrone_gcs.protocol.wire import DRONE_ADDRESS

#: subcommand name -> module under ardrone_gcs.cli
SUBCOMMANDS: dict[str, str] = {
    "sim": "sim",            # serve the simulated drone over UDP on a loopback address
    "fly": "fly",            # fly a plan without the TUI
    "tags": "tags",          # print tags (PDF/PNG) and write grid tag tables
    "check": "check",        # validate tag tables and flight plans
    "inspect": "inspect",    # decode captured navdata / video / images
    "diaspec": "diaspec",    # check and draw the autopilot's architecture
    "replay": "replay",      # replay a flight log
    "report": "report",      # post-flight report of a flight log
    "config": "config",      # print the default or the effective configuration
    "calibrate": "calibrate",  # camera model from chessboard pictures
    "identify": "identify",  # the drone's response fitted from flight logs
    "survey": "survey",      # survey plans and tag tables surveyed from flight logs
}


def _load(name: str) -> ModuleType:
    return importlib.import_module(f"ardrone_gcs.cli.{name}")


def add_session_arguments(parser: argparse.ArgumentParser) -> None:
    """The options that choose what to talk to: a real drone or the built-in simulator."""
    parser.add_argument("--drone", metavar="ADDR", default=None,
                        help=f"the drone's address (default: the configuration's link.address, "
                             f"{DRONE_ADDRESS}, the AR.Drone's own Wi-Fi address); use --sim to "
                             "fly the built-in simulator")
    parser.add_argument("--config", metavar="FILE", default=None,
                        help="the station's configuration (YAML; 'ardrone-gcs config --default' "
                             "writes one); default: $ARDRONE_GCS_CONFIG, else "
                             "~/.config/ardrone-gcs/config.yaml if it exists")
    parser.add_argument("--sim", action="store_true",
                        help="fly the built-in simulated AR.Drone 1.0 instead of a real drone")
    parser.add_argument("--sim-config", metavar="FILE", default=None,
                        help="simulator scenario (YAML: seed, start, wind, odometry_scale, ...)")
    parser.add_argument("--plan", metavar="FILE", default=None, help="flight plan (plans/*.yaml)")
    parser.add_argument("--tags", metavar="FILE", default=None,
                        help="tag table (tag_tables/*.yaml); default: the plan's own table")
    add_record_arguments(parser)


def add_record_arguments(parser: argparse.ArgumentParser) -> None:
    """``--record FILE`` / ``--no-record``: the flight log (default: a dated file in logs/)."""
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--record", metavar="FILE", default=None,
                       help="write the flight log here (default: logs/<date>-<sim|drone>.gcslog)")
    group.add_argument("--no-record", action="store_true",
                       help="do not record this flight")


def build_parser() -> tuple[argparse.ArgumentParser, dict[str, ModuleType]]:
    """The argument parser with every subcommand that exists."""
    parser = OneLineParser(
        prog="ardrone-gcs",
        description="Ground-control station and autopilot for the Parrot AR.Drone 1.0. "
                    "Without a subcommand it opens the terminal UI; 'ardrone-gcs --sim' flies "
                    "the built-in simulator, no drone needed.",
    )
    parser.add_argument("--version", action="version", version=f"ardrone-gcs {__version__}")
    parser.add_argument("--debug", action="store_true",
                        help="on an internal error, print the full traceback (give it first: "
                             "ardrone-gcs --debug COMMAND ...)")
    parser.add_argument("--force", action="store_true",
                        help="TUI: let --record replace an existing file")
    add_session_arguments(parser)
    modules: dict[str, ModuleType] = {}
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module_name in SUBCOMMANDS.items():
        module = _load(module_name)
        modules[name] = module
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
    return parser, modules


#: Textual's frame cap (its TEXTUAL_FPS, default 60), read once when Textual is imported. A frame
#: requested just after another waits for the next slot of this grid, so at 60 a key that comes
#: during a poll's frame showed ~17 ms later than it could; at 120 operator keys at 200x50 went
#: from a median of 36-48 ms to 21-22 ms (benchmarks/ui_latency.py). Frames are only drawn when
#: something changed, so the higher cap costs nothing while nothing does. A TEXTUAL_FPS of the
#: user's own is kept.
UI_FPS = "120"


def _run_tui(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    os.environ.setdefault("TEXTUAL_FPS", UI_FPS)        # before Textual is first imported
    if args is not None:                 # the runtime publishes, the recorder subscribes
        from ardrone_gcs.record.recorder import FlightRecorder

        args.recorder = FlightRecorder.attach
    from ardrone_gcs.ui.app import run_app

    return run_app(args)


#: the options before COMMAND that belong to the TUI (dest -> how the user wrote it)
TUI_OPTIONS = {"drone": "--drone", "sim": "--sim", "sim_config": "--sim-config", "plan": "--plan",
               "tags": "--tags", "record": "--record", "no_record": "--no-record",
               "force": "--force"}
#: subcommands that read the TUI's options as their own (``fly`` takes --sim, --record...)
TAKES_TUI_OPTIONS = {"fly": {"drone", "sim", "sim_config", "record", "no_record", "force"},
                     "sim": {"sim_config"}}


def _current_log() -> str | None:
    """The flight log this process wrote last (named when an internal error stops us)."""
    recorder = sys.modules.get("ardrone_gcs.record.recorder")
    paths = getattr(recorder, "LOGS_WRITTEN", None)
    return str(paths[-1]) if paths else None


def _misplaced_options(args: argparse.Namespace) -> list[str]:
    allowed = TAKES_TUI_OPTIONS.get(args.command, set())
    return [flag for dest, flag in TUI_OPTIONS.items()
            if dest not in allowed and getattr(args, dest, None) not in (None, False)]


def _quiet_broken_pipe() -> int:
    """The reader of our output went away (``| head``): stop quietly, as Unix tools do."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())       # no second error when Python flushes at exit
    except (OSError, ValueError):
        pass
    return 128 + 13                                 # what a shell shows for a tool killed by SIGPIPE


def _os_error_line(exc: OSError) -> str:
    from ardrone_gcs.outputs import reason

    if exc.filename is None and exc.errno not in (errno.ENOSPC, errno.EIO, errno.EFBIG):
        return f"error: {reason(exc)}"
    where = exc.filename if exc.filename is not None else "standard output"
    if exc.errno == errno.EISDIR:
        return f"{where}: is a directory, not a file"
    return f"{where}: {reason(exc)}"


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``ardrone-gcs`` console script.

    Whatever goes wrong ends in one line naming the file and the problem, never a traceback:
    a bad option exits 2, a bad file or an OS error (full disk, permission denied, a directory
    where a file was expected, a missing path) exits 1, a closed pipe exits quietly (141), an
    internal error prints a short message and the flight log path (the traceback with
    ``--debug``).
    """
    parser, modules = build_parser()
    args = parser.parse_args(argv)
    if args.command is not None:
        misplaced = _misplaced_options(args)
        if misplaced:
            parser.error(f"{', '.join(misplaced)} before '{args.command}' "
                         f"{'is an option' if len(misplaced) == 1 else 'are options'} of the TUI; "
                         f"'{args.command}' does not take {'it' if len(misplaced) == 1 else 'them'}")
    try:
        if args.command is None:
            code = _run_tui(args, parser)
        else:
            code = int(modules[args.command].run(args) or 0)
        sys.stdout.flush()                          # a full disk shows here, not at exit
        return code
    except UserFileError as exc:
        for line in exc.lines():
            print(line, file=sys.stderr)
        return 1
    except ArdroneError as exc:
        print(f"ardrone-gcs: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt as exc:           # Ctrl-C or SIGTERM, after landing first
        from ardrone_gcs.runtime.signals import exit_code

        return exit_code(exc)
    except BrokenPipeError:
        return _quiet_broken_pipe()
    except OSError as exc:
        if args.debug:
            raise
        print(f"ardrone-gcs: {_os_error_line(exc)}", file=sys.stderr)
        _drop_stdout()
        return 1
    except Exception as exc:                        # our bug: short, with what lets us find it
        if args.debug:
            raise
        log = f"; the flight log is {_current_log()}" if _current_log() else ""
        print(f"ardrone-gcs: internal error: {type(exc).__name__}: {str(exc)[:200]}{log} "
              "(run again with --debug first for the traceback)", file=sys.stderr)
        return 70                                   # EX_SOFTWARE


def _drop_stdout() -> None:
    """After a failed write to stdout, drop what is still buffered (no error again at exit)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass
