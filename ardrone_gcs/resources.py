"""Where files are: the shipped plans and tag tables (source tree or share folder), the flight logs.

``plans/`` and ``tag_tables/`` live at the top of the repository (hand-editable); ``pip install .``
also copies them to ``<prefix>/share/ardrone-gcs/`` so that an installed ``ardrone-gcs --sim``
finds its demonstration plan from any working directory.
"""

from __future__ import annotations

import datetime as _dt
import os
import sys
import sysconfig
from pathlib import Path

SHARE_NAME = "ardrone-gcs"
DEMO_PLAN = "square.yaml"
DEMO_TABLE = "demo.yaml"


def _candidates(kind: str) -> list[Path]:
    here = Path(__file__).resolve().parents[1] / kind               # a source checkout
    prefixes = {Path(sys.prefix), Path(sysconfig.get_paths()["data"])}
    return [here] + [p / "share" / SHARE_NAME / kind for p in sorted(prefixes)]


def shipped_dir(kind: str) -> Path | None:
    """The folder of shipped ``plans`` or ``tag_tables``, or None if neither place has it."""
    if kind not in ("plans", "tag_tables"):
        raise ValueError(f"unknown resource folder {kind!r}")
    for candidate in _candidates(kind):
        if candidate.is_dir():
            return candidate
    return None


def shipped_file(kind: str, name: str) -> Path | None:
    """A shipped file (``shipped_file("plans", "square.yaml")``), or None if it is not there."""
    folder = shipped_dir(kind)
    if folder is None:
        return None
    path = folder / name
    return path if path.is_file() else None


def demo_plan() -> Path | None:
    """The demonstration plan ``ardrone-gcs --sim`` flies when no ``--plan`` is given."""
    return shipped_file("plans", DEMO_PLAN)


def demo_table() -> Path | None:
    """The demonstration tag table of the simulator's floor and the shipped plans."""
    return shipped_file("tag_tables", DEMO_TABLE)


#: the folder of the automatic flight logs, relative to the working directory
LOG_DIR = Path("logs")
LOG_SUFFIX = ".gcslog"


def default_log_path(label: str, when: _dt.datetime | None = None, folder: Path = LOG_DIR) -> Path:
    """``logs/2026-12-13T05-40-12-345-sim.gcslog``: a dated name (local time, milliseconds) that
    sorts by date, reserved at once by creating it empty (``O_EXCL``).

    Two flights started in the same millisecond, by this process or another, get ``-2``,
    ``-3``...: the creation itself decides, so no two flights ever share a log. A folder that
    cannot be made or written is left to the LogWriter to report.
    """
    now = when or _dt.datetime.now()
    stamp = now.strftime("%Y-%m-%dT%H-%M-%S") + f"-{now.microsecond // 1000:03d}"
    safe = "".join(c if c.isalnum() or c in "-_" else "-" for c in label) or "flight"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return folder / f"{stamp}-{safe}{LOG_SUFFIX}"
    n = 1
    while True:
        path = folder / (f"{stamp}-{safe}{LOG_SUFFIX}" if n == 1 else f"{stamp}-{safe}-{n}{LOG_SUFFIX}")
        try:
            os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            return path
        except FileExistsError:
            n += 1
        except OSError:
            return path
