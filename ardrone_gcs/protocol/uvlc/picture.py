"""The decoded picture: planar YCbCr 4:2:0 planes and the header fields of one UVLC datagram."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Picture:
    """One decoded UVLC picture.

    ``y`` is height x width, ``cb`` and ``cr`` are (height/2) x (width/2), all uint8.
    ``frame_number`` is PFRAME as stored in the header (the SDK reports it plus one),
    ``quant`` is PQUANT (31 = the drone's table mode). ``complete`` is False when the datagram
    was damaged: GOBs that could not be decoded are left black (Y 0, Cb/Cr 128) and are listed
    as False in ``gobs``.
    """

    y: np.ndarray
    cb: np.ndarray
    cr: np.ndarray
    width: int
    height: int
    frame_number: int
    quant: int
    complete: bool
    gobs: tuple[bool, ...] = field(default=())
    gob_quants: tuple[int, ...] = field(default=())

    def header(self) -> dict[str, object]:
        """The header and status fields as plain JSON-able values."""
        return {
            "width": self.width,
            "height": self.height,
            "frame_number": self.frame_number,
            "quant": self.quant,
            "complete": self.complete,
            "gobs_decoded": sum(self.gobs),
            "gobs": len(self.gobs),
            "gob_quants": list(self.gob_quants),
        }

    def i420(self) -> bytes:
        """The picture as planar I420 bytes (Y, then Cb, then Cr), the layout of ``*.sdk.yuv``."""
        return self.y.tobytes() + self.cb.tobytes() + self.cr.tobytes()


def _embed(plane: np.ndarray, width: int, height: int, fill: int) -> np.ndarray:
    """A width x height plane with ``plane`` at its top left; the uncovered border black."""
    out = np.full((height, width), fill, dtype=np.uint8)
    out[:plane.shape[0], :plane.shape[1]] = plane
    return out
