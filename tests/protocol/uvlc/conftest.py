"""Shared helpers for the UVLC tests: the reference vectors and natural-looking test images."""

from __future__ import annotations

from pathlib import Path

import pytest

NAMES = ["uvlc_qcif_q31_random", "uvlc_qvga_gobquant_random", "uvlc_qvga_q31_pattern",
         "uvlc_qvga_q31_random"]


@pytest.fixture(scope="session")
def vectors(fixtures_dir: Path) -> dict[str, tuple[bytes, bytes]]:
    """name -> (datagram, SDK reference I420) for every synthetic vector."""
    base = fixtures_dir / "video" / "synthetic"
    return {n: ((base / f"{n}.uvlc").read_bytes(), (base / f"{n}.sdk.yuv").read_bytes())
            for n in NAMES}
