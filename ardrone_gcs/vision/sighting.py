"""Sighting: what every reader of a tag sighting uses of it (``detector.TagSighting`` is one).

The preview, the position calculator, the runtime and the UI read a sighting through this
Protocol, so that a test's sighting (``tests/runtime/fakes.py``) is checked against the same
shape as the detector's.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol, runtime_checkable


@runtime_checkable
class Sighting(Protocol):
    """A tag seen in one picture: its value, where (px) and how it was read."""

    @property
    def value(self) -> int: ...

    @property
    def center(self) -> tuple[float, float]: ...

    @property
    def rotation_deg(self) -> float: ...

    @property
    def confidence(self) -> float: ...

    @property
    def circles(self) -> Sequence[tuple[float, float]]: ...   # A, B, C, D centres (px)

    @property
    def radius_px(self) -> float: ...

    @property
    def colours(self) -> Sequence[str]: ...                   # circles B, C, D as read
