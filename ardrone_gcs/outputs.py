"""Output files that lose nothing: checked before any work starts, written atomically.

``check_output`` is called by every command for every file it will write, before it reads its
inputs or flies: the path must not be a directory, must not be one of the command's inputs
(``os.path.samefile``), must not be an existing flight log unless ``force`` and its directory
must accept a new file (probed by creating and removing one: as root, permission bits say
nothing). ``atomic_write`` writes a temporary file beside the target and renames it over the
target, so that a reader sees the old file or the whole new one, never half of it; a failure
(a full disk, a read-only directory) leaves the old file as it was. Every failure is a
``UserFileError`` naming the path: one line, never a traceback.
"""

from __future__ import annotations

import errno
import os
import stat
import tempfile
from collections.abc import Iterable
from pathlib import Path

from ardrone_gcs.errors import UserFileError

#: the first bytes of a flight log (``record.log.MAGIC``; kept here so that checking an output
#: does not import the recorder)
LOG_MAGIC = b"ARDRONE-GCS-LOG\n"


def is_flight_log(path: str | Path) -> bool:
    """True when ``path`` is a regular file that starts like a flight log (or ends in .gcslog)."""
    p = Path(path)
    try:
        if not p.is_file():
            return False
        if p.suffix == ".gcslog":
            return True
        with open(p, "rb") as f:
            return f.read(len(LOG_MAGIC)) == LOG_MAGIC
    except OSError:
        return False


def _same(a: Path, b: Path) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:                     # one of them does not exist (yet)
        return False


def reason(exc: OSError) -> str:
    """A short human phrase for an OSError (its strerror, lower case)."""
    text = exc.strerror or str(exc)
    if exc.errno == errno.ENOSPC:
        text = "no space left on the device"
    return text[:1].lower() + text[1:]


def _probe_directory(directory: Path, shown: str) -> None:
    if not directory.exists():
        raise UserFileError.single(shown, None, f"cannot write: the directory {directory} does not "
                                                "exist")
    if not directory.is_dir():
        raise UserFileError.single(shown, None, f"cannot write: {directory} is not a directory")
    try:
        fd, probe = tempfile.mkstemp(prefix=".ardrone-gcs-probe-", dir=directory)
    except OSError as exc:
        raise UserFileError.single(shown, None, f"cannot write here: {reason(exc)}") from None
    os.close(fd)
    os.unlink(probe)


def check_output(path: str | Path, *, inputs: Iterable[str | Path | None] = (), force: bool = False,
                 what: str = "output", make_parents: bool = False) -> Path:
    """``path`` as a Path once it is safe to write there (see the module's docstring).

    ``make_parents`` creates missing directories (the default ``logs/`` of flight logs).
    """
    p = Path(path)
    shown = str(path)
    if p.is_dir():
        raise UserFileError.single(shown, None, f"is a directory; the {what} is a file")
    for inp in inputs:
        if inp is not None and _same(p, Path(inp)):
            raise UserFileError.single(shown, None, f"is also an input of this command ({inp}): "
                                                    f"refusing to overwrite it with the {what}")
    if p.exists() and not force and is_flight_log(p):
        raise UserFileError.single(shown, None, "is an existing flight log: refusing to overwrite "
                                                "it (another name, or --force)")
    if p.exists() and not p.is_file():
        return p                        # a device or a pipe (/dev/stdout): written in place
    parent = p.parent if str(p.parent) else Path(".")
    if make_parents and not parent.exists():
        try:
            parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise UserFileError.single(shown, None, f"cannot create its directory: {reason(exc)}") from None
    _probe_directory(parent, shown)
    return p


def check_output_dir(path: str | Path, *, what: str = "output") -> Path:
    """A directory that files will be written into: made if missing, must accept a new file."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise UserFileError.single(str(path), None, f"is a file; the {what} goes into a directory")
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise UserFileError.single(str(path), None, f"cannot create the directory: {reason(exc)}") from None
    _probe_directory(p, str(path))
    return p


def atomic_write(path: str | Path, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a temporary file renamed over it (same directory).

    A device or a pipe (``/dev/stdout``) is written directly. Any failure is a UserFileError
    naming ``path``, and the file that was there stays as it was.
    """
    p = Path(path)
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    try:
        if p.exists() and not stat.S_ISREG(p.stat().st_mode) and not p.is_dir():
            with open(p, "wb") as f:
                f.write(raw)
            return
        parent = p.parent if str(p.parent) else Path(".")
        fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=parent)
    except OSError as exc:
        raise UserFileError.single(str(path), None, f"cannot write: {reason(exc)}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(raw)
            f.flush()
            os.fsync(f.fileno())
        mode = p.stat().st_mode & 0o7777 if p.exists() else 0o666 & ~_umask()
        os.chmod(tmp, mode)
        os.replace(tmp, p)
    except OSError as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise UserFileError.single(str(path), None, f"cannot write: {reason(exc)}") from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def exclusive_create(path: str | Path) -> int:
    """Open ``path`` for writing only if it does not exist yet (``O_EXCL``); the descriptor.

    FileExistsError when another process got there first (the caller picks another name).
    """
    return os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
