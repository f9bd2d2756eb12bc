"""outputs.py: an output is checked before any work and written atomically; logs never overwritten."""

from __future__ import annotations

import os
import threading
import datetime as dt

import pytest

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.outputs import atomic_write, check_output, check_output_dir
from ardrone_gcs.record.log import LogWriter
from ardrone_gcs.record.recorder import default_log_path


def test_an_input_is_never_an_output(tmp_path):
    """The same file as an input (os.path.samefile, so also through a link) is refused."""
    plan = tmp_path / "p.yaml"
    plan.write_text("name: x\n")
    os.symlink(plan, tmp_path / "link.yaml")
    for out in (plan, tmp_path / "link.yaml", tmp_path / "." / "p.yaml"):
        with pytest.raises(UserFileError, match="is also an input of this command"):
            check_output(out, inputs=[plan])
    assert plan.read_text() == "name: x\n"


def test_an_existing_flight_log_is_refused_unless_forced(small_log):
    """A flight log is never replaced by another output, unless --force."""
    with pytest.raises(UserFileError, match="is an existing flight log"):
        check_output(small_log)
    assert check_output(small_log, force=True) == small_log


def test_unwritable_and_missing_places_are_found_before_any_work(tmp_path, unwritable_dir):
    """A directory, a missing folder, a folder refusing files: each a one-line error naming it."""
    with pytest.raises(UserFileError, match="is a directory"):
        check_output(tmp_path)
    with pytest.raises(UserFileError, match="does not exist"):
        check_output(tmp_path / "none" / "r.json")
    with pytest.raises(UserFileError, match="cannot write here: permission denied"):
        check_output(unwritable_dir / "r.json")
    with pytest.raises(UserFileError, match=r"pngs: cannot (create the directory|write here)"):
        check_output_dir(unwritable_dir / "pngs")


def test_atomic_write_replaces_whole_or_not_at_all(tmp_path, monkeypatch):
    """A failed write leaves the old file as it was and no temporary file behind."""
    target = tmp_path / "r.json"
    target.write_text("old")
    atomic_write(target, "new")
    assert target.read_text() == "new"

    def full(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(UserFileError, match="no space left on the device"):
        atomic_write(target, "newer")
    assert target.read_text() == "new"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]


def test_a_full_device_is_a_user_file_error():
    """Writing to /dev/full: "no space left", naming the path, never a traceback."""
    if not os.path.exists("/dev/full"):
        pytest.skip("no /dev/full here")
    with pytest.raises(UserFileError, match="/dev/full: cannot write: no space left"):
        atomic_write("/dev/full", b"x" * 10)


def test_a_flight_log_never_replaces_a_file(tmp_path, small_log):
    """LogWriter refuses a file with something in it (it truncated it); --force allows it."""
    before = small_log.read_bytes()
    with pytest.raises(UserFileError, match="already exists"):
        LogWriter(small_log)
    assert small_log.read_bytes() == before
    LogWriter(small_log, overwrite=True).close()
    assert small_log.read_bytes() != before


def test_default_log_names_cannot_collide(tmp_path):
    """Flights started in the same instant, in parallel, get different logs (names had 1 s
    resolution and two `fly --fast` in the same second wrote one file)."""
    when = dt.datetime(2026, 12, 13, 5, 40, 12, 5000)
    got: list = []
    threads = [threading.Thread(target=lambda: got.append(default_log_path("sim", when, tmp_path)))
               for _ in range(16)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(set(got)) == 16 and all(p.exists() for p in got)
    a = default_log_path("sim", folder=tmp_path)
    b = default_log_path("sim", folder=tmp_path)
    assert a != b
