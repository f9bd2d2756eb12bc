"""``ardrone-gcs inspect video``: header JSON, I420 and PNG output, typed errors for bad files."""

from __future__ import annotations

import json

import cv2
import numpy as np

from ardrone_gcs.cli import main
from ardrone_gcs.protocol.uvlc import decode_picture, to_bgr


def test_inspect_prints_header_and_writes_yuv_and_png(fixtures_dir, tmp_path, capsys):
    """The JSON header has size, PFRAME, PQUANT, completeness; --yuv is the SDK reference, --png its colours."""
    src = fixtures_dir / "video" / "synthetic" / "uvlc_qvga_gobquant_random.uvlc"
    yuv, png = tmp_path / "out.yuv", tmp_path / "out.png"
    assert main(["inspect", "video", str(src), "--yuv", str(yuv), "--png", str(png)]) == 0
    header = json.loads(capsys.readouterr().out)
    assert header["width"] == 320 and header["height"] == 240
    assert header["frame_number"] == 1002 and header["quant"] == 31
    assert header["complete"] is True and header["gobs_decoded"] == header["gobs"] == 15
    assert header["gob_quants"][1:4] == [1, 2, 3] and header["bytes"] == 18496
    assert yuv.read_bytes() == src.with_name("uvlc_qvga_gobquant_random.sdk.yuv").read_bytes()
    image = cv2.imread(str(png), cv2.IMREAD_COLOR)
    assert np.array_equal(image, to_bgr(decode_picture(src.read_bytes())))


def test_damaged_file_is_reported_incomplete(fixtures_dir, tmp_path, capsys):
    """A truncated capture still prints a header, with complete false and fewer GOBs."""
    src = fixtures_dir / "video" / "synthetic" / "uvlc_qcif_q31_random.uvlc"
    cut = tmp_path / "cut.uvlc"
    cut.write_bytes(src.read_bytes()[:3000])
    assert main(["inspect", "video", str(cut)]) == 0
    header = json.loads(capsys.readouterr().out)
    assert header["complete"] is False and 0 < header["gobs_decoded"] < 9


def test_garbage_and_missing_files_give_one_line_errors(tmp_path, capsys):
    """Not a picture: 'ardrone-gcs: error: ...'; no file: 'path: file not found'; exit status 1."""
    bad = tmp_path / "bad.uvlc"
    bad.write_bytes(b"not a picture at all" * 10)
    assert main(["inspect", "video", str(bad)]) == 1
    assert "ardrone-gcs: error:" in capsys.readouterr().err
    missing = tmp_path / "missing.uvlc"
    assert main(["inspect", "video", str(missing)]) == 1
    assert capsys.readouterr().err.strip() == f"{missing}: file not found"
