"""The codec benchmark script runs and prints the JSON keys the issue asks for (no timing asserted)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[3] / "benchmarks" / "video_codec.py"


def test_benchmark_json_has_the_required_figures():
    """``--json`` prints one object with decode_fps.qcif/qvga and encode_fps.qcif (positive)."""
    out = subprocess.run([sys.executable, str(SCRIPT), "--json", "--rounds", "1", "--pictures", "2"],
                         capture_output=True, text=True, timeout=120, check=True).stdout
    res = json.loads(out)
    assert res["decode_fps"]["qcif"] > 0 and res["decode_fps"]["qvga"] > 0
    assert res["encode_fps"]["qcif"] > 0
    assert set(res["reference_decode_fps"]) == {
        "uvlc_qcif_q31_random", "uvlc_qvga_gobquant_random", "uvlc_qvga_q31_pattern",
        "uvlc_qvga_q31_random"}
    assert {"decode_qcif_sim", "decode_qvga_sim", "encode_qcif_sim"} <= set(res["stages_ms"])
