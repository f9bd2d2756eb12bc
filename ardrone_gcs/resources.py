"""Where files are: the shipped plans and tag tables (source tree or share folder), the flight logs.

``plans/`` and ``tag_tables/`` live at the top of the repository (hand-editable); ``pip install .``
also copies them to ``<prefix>/share/ardrone-gcs/`` so that an installed ``ardrone-gcs --sim``
finds its demonstration plan from any working directory.
"""

from __future__ import annotations

import datetime as _dt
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
    """``logs/2026-12-13T05-40-12-sim.gcslog``: a dated name (local time) that sorts by date."""
    stamp = (when or _dt.datetime.now()).strftime("%Y-%m-%dT%H-%M-%S")
    safe = "".join(c if c.isalnum() or c in "-_" else "-" for c in label) or "flight"
    path = folder / f"{stamp}-{safe}{LOG_SUFFIX}"
    n = 1
    while path.exists():
        n += 1
        path = folder / f"{stamp}-{safe}-{n}{LOG_SUFFIX}"
    return path
