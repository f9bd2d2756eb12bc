"""Constants of the UVLC format (spec 5.4-5.9): start codes, picture sizes, zig-zag, quantiser."""

from __future__ import annotations

import numpy as np

#: 22-bit start codes: picture/GOB start is 0x20 | gob, the picture end code is 0x20 | 31
START_CODE = 0x20
END_GOB = 31
TABLE_QUANT = 31          #: PQUANT/GQUANT 31 means "table mode" ...
TABLE_QUANT_QUALITY = 2   #: ... which the SDK replaces by q = 2

#: zig-zag index -> raster index (row * 8 + column), spec 5.8
ZIGZAG = np.array([
    0, 1, 8, 16, 9, 2, 3, 10,
    17, 24, 32, 25, 18, 11, 4, 5,
    12, 19, 26, 33, 40, 48, 41, 34,
    27, 20, 13, 6, 7, 14, 21, 28,
    35, 42, 49, 56, 57, 50, 43, 36,
    29, 22, 15, 23, 30, 37, 44, 51,
    58, 59, 52, 45, 38, 31, 39, 46,
    53, 60, 61, 54, 47, 55, 62, 63,
], dtype=np.intp)

#: 1 + r + c for every raster position: the factor is 1 + (1 + r + c) * q
_RC1 = (1 + np.add.outer(np.arange(8), np.arange(8))).reshape(64).astype(np.int32)

#: picture bases (width, height) of PFORMAT 1 (CIF family) and 2 (VGA family)
_BASES = {1: (88, 72), 2: (160, 120)}


def effective_quant(q: int) -> int:
    """The quantiser the SDK really uses for a PQUANT/GQUANT field: 31 becomes 2."""
    return TABLE_QUANT_QUALITY if q == TABLE_QUANT else q


def quant_factors(q: int) -> np.ndarray:
    """The 64 dequantisation factors (raster order, int32) for the field value ``q``."""
    return (1 + _RC1 * effective_quant(q)).astype(np.int32)


def quant_factor_rows(qs: np.ndarray) -> np.ndarray:
    """Factors for many effective quantisers at once: shape (len(qs), 64), int32."""
    return (1 + _RC1[None, :] * np.asarray(qs, dtype=np.int32)[:, None]).astype(np.int32)


def picture_size(fmt: int, resolution: int) -> tuple[int, int] | None:
    """(width, height) for a PFORMAT/PRESOLUTION pair, or None when not defined (spec 5.4)."""
    base = _BASES.get(fmt)
    if base is None or not 1 <= resolution <= 5:
        return None
    return base[0] << (resolution - 1), base[1] << (resolution - 1)


def format_of_size(width: int, height: int) -> tuple[int, int] | None:
    """(PFORMAT, PRESOLUTION) that gives ``width`` x ``height``, or None."""
    for fmt in _BASES:
        for res in range(1, 6):
            if picture_size(fmt, res) == (width, height):
                return fmt, res
    return None


def layout(width: int, height: int) -> tuple[int, int]:
    """(GOB count, macroblocks per GOB) of a picture size: height/16 and width/16, floored."""
    return height // 16, width // 16
