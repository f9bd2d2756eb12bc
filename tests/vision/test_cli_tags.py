"""The tags generator (PDF, PNG, grid YAML), `check`, and `inspect image`, from the command line."""

from __future__ import annotations

import argparse
import io
import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest

from ardrone_gcs.cli import main
from ardrone_gcs.cli.tags import parse_values
from ardrone_gcs.plan.tag_table import load_tag_table
from ardrone_gcs.vision.detector import detect_tags
from ardrone_gcs.vision.printing import PAPERS, tags_pdf

ROOT = Path(__file__).resolve().parents[2]


def test_value_lists():
    """'0-7,12,40-43' gives those values sorted, each once; bad lists are refused."""
    assert parse_values("0-7,12,40-43") == [0, 1, 2, 3, 4, 5, 6, 7, 12, 40, 41, 42, 43]
    assert parse_values("5, 3,3-4") == [3, 4, 5]
    for bad in ("7-3", "0-64", "x", "", "-1"):
        with pytest.raises(argparse.ArgumentTypeError):
            parse_values(bad)


@pytest.mark.parametrize("paper", sorted(PAPERS))
def test_every_pdf_page_reads_back(paper):
    """Each page of the PDF, rasterised with pypdfium2, is read by the detector as its own value,
    and the page has the paper's size with the tag at true scale (200 mm)."""
    pdfium = pytest.importorskip("pypdfium2")
    values = list(range(64)) if paper == "a4" else [0, 21, 42, 63, 7]
    doc = pdfium.PdfDocument(tags_pdf(values, paper))
    assert len(doc) == len(values)
    w_mm, h_mm = PAPERS[paper]
    px_per_mm = 0.3
    for page, value in zip(doc, values):
        assert abs(page.get_width() / 72 * 25.4 - w_mm) < 0.2
        assert abs(page.get_height() / 72 * 25.4 - h_mm) < 0.2
        img = page.render(scale=px_per_mm * 25.4 / 72).to_numpy()[:, :, :3].copy()
        found = detect_tags(np.ascontiguousarray(img))      # pdfium renders BGR(x) by default
        assert [s.value for s in found] == [value]
        s = found[0]
        side = float(np.mean([np.hypot(*np.subtract(s.circles[a], s.circles[b]))
                              for a, b in ((0, 1), (1, 3), (3, 2), (2, 0))]))
        assert abs(side / px_per_mm - 100.0) < 3.0                      # 100 mm between centres
        assert abs(s.rotation_deg) < 1.0


def test_full_resolution_page_reads_back():
    """A page rendered at 2 px/mm (a big picture) is read through the multi-scale search."""
    pdfium = pytest.importorskip("pypdfium2")
    doc = pdfium.PdfDocument(tags_pdf([38], "letter"))
    img = np.ascontiguousarray(doc[0].render(scale=2.0 * 25.4 / 72).to_numpy()[:, :, :3])
    assert [s.value for s in detect_tags(img)] == [38]


def test_pdf_text_names_value_colours_bits_and_position():
    """With a tag table the page names the world position; it always names colours and bits."""
    pdfium = pytest.importorskip("pypdfium2")
    table = load_tag_table(ROOT / "tag_tables" / "demo.yaml")
    doc = pdfium.PdfDocument(tags_pdf([7, 40], "a4", table))
    text = doc[0].get_textpage().get_text_range()
    assert "Tag 7" in text and "B blue, C red, D gray" in text and "00 01 11" in text
    assert "x = 3000 mm, y = 1000 mm" in text and "100 mm" in text
    assert "not in tag table demo-4x4" in doc[1].get_textpage().get_text_range()


def test_cli_writes_pdf_to_a_pipe_and_refuses_a_terminal(tmp_path):
    """`tags --print` writes a PDF to a redirected stdout; to a terminal it refuses and says how."""
    out = tmp_path / "t.pdf"
    with open(out, "wb") as f:
        r = subprocess.run([sys.executable, "-m", "ardrone_gcs", "tags", "--print", "0-2,9"],
                           stdout=f, stderr=subprocess.PIPE, timeout=60)
    assert r.returncode == 0, r.stderr
    assert out.read_bytes().startswith(b"%PDF")
    import pty
    import os

    master, slave = pty.openpty()
    try:
        r = subprocess.run([sys.executable, "-m", "ardrone_gcs", "tags", "--print", "0-3"],
                           stdout=slave, stderr=subprocess.PIPE, timeout=60)
    finally:
        os.close(slave)
        os.close(master)
    assert r.returncode == 2
    assert b"> tags.pdf" in r.stderr and b"refusing" in r.stderr


def test_cli_png(tmp_path, capsys):
    """`tags --print 5,9 --png DIR` writes tag_05.png and tag_09.png that the detector reads
    (at full size, through its multi-scale search, centred on the picture)."""
    assert main(["tags", "--print", "5,9", "--png", str(tmp_path)]) == 0
    for v in (5, 9):
        img = cv2.imread(str(tmp_path / f"tag_{v:02d}.png"))
        (s,) = detect_tags(img)
        assert s.value == v
        c = (img.shape[0] - 1) / 2
        assert abs(s.center[0] - c) < 1.0 and abs(s.center[1] - c) < 1.0


def test_cli_grid_yaml_loads(tmp_path, capsys):
    """`tags --grid 4x2 --spacing 600 --origin 100,-50 --first 8` writes a valid table."""
    assert main(["tags", "--grid", "4x2", "--spacing", "600", "--origin", "100,-50", "--first", "8"]) == 0
    f = tmp_path / "room.yaml"
    f.write_text(capsys.readouterr().out)
    t = load_tag_table(f)
    assert sorted(t.tags) == list(range(8, 16))
    assert t.tags[8] == (100.0, -50.0) and t.tags[15] == (1900.0, 550.0)
    assert main(["tags", "--grid", "8x9"]) == 2


def test_check_reports_every_problem(tmp_path, capsys):
    """`check` prints ok for good tables, path:line: message for each problem, exit 1 if any."""
    good = ROOT / "tag_tables" / "demo.yaml"
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: t\ntags:\n  1: {x: 0, y: 0}\n  2: {x: 100, y: 0}\n  99: {x: 5000, y: 0}\n")
    assert main(["check", str(good)]) == 0
    assert capsys.readouterr().out.strip() == f"{good}: ok (tag table demo-4x4, 16 tags)"
    assert main(["check", str(good), str(bad)]) == 1
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].startswith(f"{good}: ok")
    assert f"{bad}:4: tags 1 and 2 are 100 mm apart" in lines[1] or f"{bad}:4: tags 1 and 2" in "\n".join(lines)
    assert any(line.startswith(f"{bad}:5: tag value 99 is outside 0..63") for line in lines)
    assert main(["check", str(tmp_path / "missing.yaml")]) == 1
    assert "file not found" in capsys.readouterr().out


def test_check_sends_plans_to_the_plan_loader(tmp_path, capsys):
    """A file with 'waypoints' is checked as a flight plan (through plan/flight_plan.py)."""
    import ardrone_gcs.plan.flight_plan  # noqa: F401  (a broken import fails, never skips)
    plan = tmp_path / "p.yaml"
    plan.write_text("waypoints: 12\n")
    assert main(["check", str(plan)]) == 1
    assert str(plan) in capsys.readouterr().out


def test_inspect_image_prints_json(tmp_path, capsys):
    """`inspect image FILE.png` prints the tags found as JSON (value, centre, rotation, ...)."""
    from ardrone_gcs.position.camera import CameraPose
    from ardrone_gcs.sim.floor import FloorRenderer

    fr = FloorRenderer({42: (0.0, 0.0), 17: (600.0, 0.0)}, "wood", seed=1, margin_mm=1000)
    f = tmp_path / "pic.png"
    cv2.imwrite(str(f), fr.render(CameraPose(300.0, 0.0, 1500.0, 20.0)))
    assert main(["inspect", "image", str(f)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["file"] == str(f) and data["width"] == 176 and data["height"] == 144
    assert sorted(t["value"] for t in data["tags"]) == [17, 42]
    t = data["tags"][0]
    assert set(t) >= {"value", "center", "rotation_deg", "circles", "radius_px", "confidence", "colours"}
    assert abs(t["rotation_deg"] + 20.0) < 2.0
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not an image")
    assert main(["inspect", "image", str(bad)]) == 1
