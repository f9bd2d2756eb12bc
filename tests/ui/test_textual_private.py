"""Textual is the version range ui/textual_private.py was checked against (or this fails loudly)."""

from __future__ import annotations

from importlib.metadata import version

from ardrone_gcs.ui import textual_private


def _parts(v: str) -> tuple[int, ...]:
    return tuple(int(p) for p in v.split(".")[:2])


def test_textual_is_in_the_tested_range():
    """The installed Textual lies in TESTED_TEXTUAL: outside it, re-check every name of
    ui/textual_private.py against the new Textual, then move the range (and pyproject's pin)."""
    low, high = textual_private.TESTED_TEXTUAL
    installed = version("textual")
    assert _parts(low) <= _parts(installed) < _parts(high), (
        f"Textual {installed} is outside the range {low} <= v < {high} that "
        "ardrone_gcs/ui/textual_private.py was tested with: check its private names first")


def test_the_pin_of_pyproject_is_the_tested_range():
    """pyproject.toml pins Textual to the same range."""
    from pathlib import Path

    text = (Path(__file__).resolve().parents[2] / "pyproject.toml").read_text(encoding="utf-8")
    low, high = textual_private.TESTED_TEXTUAL
    assert f'"textual>={low},<{high}"' in text


def test_no_other_module_uses_textuals_private_names():
    """Only ui/textual_private.py imports from textual._* or textual.widgets._*."""
    from pathlib import Path

    root = Path(__file__).resolve().parents[2] / "ardrone_gcs"
    users = [p.relative_to(root).as_posix() for p in root.rglob("*.py")
             if ("from textual._" in p.read_text(encoding="utf-8")
                 or "textual.widgets._" in p.read_text(encoding="utf-8"))]
    assert users == ["ui/textual_private.py"]
