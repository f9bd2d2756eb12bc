"""Fixtures of the file-safety tests: a directory nothing can be written into, a small log."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import pytest

from ardrone_gcs.record.log import Kind, LogWriter

ROOT = Path(__file__).resolve().parents[2]


def _refuses_files(d: Path) -> bool:
    try:
        fd, name = tempfile.mkstemp(dir=d)
    except OSError:
        return True
    os.close(fd)
    os.unlink(name)
    return False


@pytest.fixture
def unwritable_dir(tmp_path) -> Path:
    """A directory in which creating a file fails with "permission denied": a mode-0555 folder
    for a normal user; for root (who ignores modes) /sys, where even root may not create files."""
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    if _refuses_files(ro):
        yield ro
        ro.chmod(0o755)
        return
    ro.chmod(0o755)
    if Path("/sys").is_dir() and _refuses_files(Path("/sys")):
        yield Path("/sys")
        return
    pytest.skip("no directory here refuses new files to this user")


@pytest.fixture
def small_log(tmp_path) -> Path:
    """A short valid flight log (header, a few records)."""
    path = tmp_path / "a.gcslog"
    w = LogWriter(path, {"sim": True}, t0=0.0)
    for i in range(5):
        w.write_at(Kind.AT_TX, 0.03 * i, b"AT*REF=%d,290717696\r" % (i + 1))
    w.close()
    return path
