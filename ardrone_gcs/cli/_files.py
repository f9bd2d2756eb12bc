"""The ``inspect`` commands' file handling: read the input file, write an output, print JSON.

A file that cannot be read or written, or a hex dump that is not one, is the user's: a
``UserFileError`` that names it (``path: message``), never a traceback.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

from ardrone_gcs.errors import UserFileError


def read_input(file: str, *, hex_dump: bool = False) -> tuple[Path, bytes]:
    """The path and the bytes of the input ``file`` (with ``hex_dump``, the bytes its hex digits
    stand for); a missing or unreadable file, or a bad hex dump, is a ``UserFileError``."""
    path = Path(file)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise UserFileError.single(str(path), None, "file not found") from None
    except IsADirectoryError:
        raise UserFileError.single(str(path), None, "is a directory, not a file") from None
    except OSError as exc:
        raise UserFileError.single(str(path), None, f"cannot read: {exc.strerror or exc}") from None
    return path, _from_hex_dump(path, data) if hex_dump else data


def _from_hex_dump(path: Path, data: bytes) -> bytes:
    """The bytes of a hex dump (spaces, colons and line breaks ignored)."""
    text = data.decode("ascii", "replace")
    digits = "".join(text.split()).replace(":", "")
    try:
        return bytes.fromhex(digits)
    except ValueError:
        raise UserFileError.single(str(path), None, "not a hex dump (only hex digits, "
                                   "spaces, colons and line breaks allowed)") from None


def write_output(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (``outputs.atomic_write``); a failure is a
    ``UserFileError`` naming ``path``. Check it first with ``outputs.check_output``."""
    from ardrone_gcs.outputs import atomic_write

    atomic_write(path, data)


def print_json(value: Any) -> None:
    """``value`` as indented JSON on stdout, with a final line break."""
    json.dump(value, sys.stdout, indent=2)
    sys.stdout.write("\n")
