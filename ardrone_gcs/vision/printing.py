"""Printable tags: one tag a page at true scale (PDF, fpdf2) or as PNG pictures.

A page carries what docs/tags.md asks: the 200 mm tag centred, cut marks at its square,
the value, the colour names and the six bits, the X and Y axis arrows, a 100 mm scale bar and,
with a tag table, the tag's world position. Everything but the circles stays in the tag's outer
20 mm band or outside the square, thin and light.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from ardrone_gcs.plan.tag_table import TagTable
from ardrone_gcs.vision import tagcode
from ardrone_gcs.vision.draw import tag_image

#: paper sizes (width, height) in mm
PAPERS: dict[str, tuple[float, float]] = {"a4": (210.0, 297.0), "letter": (215.9, 279.4)}
NOTE_GREY = 150                 # annotations inside the tag band: light grey, thin
CUT_MARK_MM = 6.0


def _caption(value: int) -> str:
    b, c, d = tagcode.colours(value)
    s = tagcode.bits(value)
    return f"tag {value}   B {b}, C {c}, D {d}   bits {s[0:2]} {s[2:4]} {s[4:6]}"


def _where(value: int, table: TagTable | None) -> str | None:
    if table is None:
        return None
    pos = table.tags.get(value)
    name = table.name
    if pos is None:
        return f"not in tag table {name}"
    yaw = table.yaw(value)
    turned = f", yaw = {yaw:g} deg (lay its Y arrow turned clockwise from world +Y)" if yaw else ""
    return f"world position x = {pos[0]:g} mm, y = {pos[1]:g} mm{turned} (tag table {name})"


def tags_pdf(values: list[int], paper: str = "a4", table: TagTable | None = None) -> bytes:
    """A PDF with one page per value, each tag at 1:1 scale."""
    from fpdf import FPDF

    if paper not in PAPERS:
        raise ValueError(f"unknown paper {paper!r}; choose one of {', '.join(PAPERS)}")
    pw, ph = PAPERS[paper]
    pdf = FPDF(unit="mm", format=(pw, ph))
    pdf.set_auto_page_break(False)
    pdf.set_margins(0, 0, 0)
    pdf.set_title("ardrone-gcs floor tags")
    pdf.set_creator("ardrone-gcs tags")
    half = tagcode.TAG_SIZE_MM / 2
    for value in values:
        tagcode.check_value(value)
        pdf.add_page()
        cx, cy = pw / 2, ph / 2            # page y goes down; tag y goes up
        x0, y0, x1, y1 = cx - half, cy - half, cx + half, cy + half
        # cut marks: short lines just outside each corner of the 200 mm square
        pdf.set_draw_color(0, 0, 0)
        pdf.set_line_width(0.2)
        g = 1.5
        for x, sx in ((x0, -1), (x1, 1)):
            for y, sy in ((y0, -1), (y1, 1)):
                pdf.line(x + sx * g, y, x + sx * (g + CUT_MARK_MM), y)
                pdf.line(x, y + sy * g, x, y + sy * (g + CUT_MARK_MM))
        # the four circles
        r = tagcode.CIRCLE_RADIUS_MM
        for k in tagcode.circles(value):
            pdf.set_fill_color(*k.rgb)
            pdf.ellipse(cx + k.x_mm - r, cy - k.y_mm - r, 2 * r, 2 * r, style="F")
        # in the band: the value, colours and bits along the top edge (light, small)
        pdf.set_text_color(NOTE_GREY, NOTE_GREY, NOTE_GREY)
        pdf.set_font("Helvetica", size=8)
        pdf.text(x0 + 8, y0 + 7, _caption(value))
        # axes in the bottom-left corner of the band: X right, Y up (world axes)
        pdf.set_draw_color(NOTE_GREY, NOTE_GREY, NOTE_GREY)
        pdf.set_line_width(0.3)
        ox, oy = x0 + 6, y1 - 6
        pdf.line(ox, oy, ox + 12, oy)
        pdf.line(ox + 12, oy, ox + 9.5, oy - 1.2)
        pdf.line(ox + 12, oy, ox + 9.5, oy + 1.2)
        pdf.line(ox, oy, ox, oy - 12)
        pdf.line(ox, oy - 12, ox - 1.2, oy - 9.5)
        pdf.line(ox, oy - 12, ox + 1.2, oy - 9.5)
        pdf.set_font("Helvetica", size=6)
        pdf.text(ox + 13, oy + 1, "X")
        pdf.text(ox - 1, oy - 13, "Y")
        # outside the square: big value and names above, position, scale bar below
        pdf.set_text_color(0, 0, 0)
        pdf.set_font("Helvetica", style="B", size=16)
        pdf.text(x0 + 10, y0 - 12, f"Tag {value}")
        pdf.set_font("Helvetica", size=9)
        pdf.text(x0 + 40, y0 - 12, _caption(value))
        where = _where(value, table)
        if where:
            pdf.text(x0 + 10, y0 - 5, where)
        by, bx = y1 + 14, x0 + 10
        pdf.set_draw_color(0, 0, 0)
        pdf.set_line_width(0.4)
        pdf.line(bx, by, bx + 100, by)
        for t in (0, 50, 100):
            pdf.line(bx + t, by - 2, bx + t, by + 2)
        pdf.set_font("Helvetica", size=8)
        pdf.text(bx + 104, by + 1, "100 mm: check the print scale with a ruler")
        pdf.text(bx, by + 8, "Lay the tag with its X and Y arrows along the world X and Y axes. "
                             "Cut along the marks.")
    return bytes(pdf.output())


def tag_png(value: int, px_per_mm: float = 4.0, table: TagTable | None = None) -> np.ndarray:
    """A BGR picture of the tag with a 25 mm white border carrying its value and colours."""
    border = 25.0
    img = tag_image(value, px_per_mm, border_mm=border)
    n = img.shape[0]
    edge = int(round(border * px_per_mm))
    grey = (180, 180, 180)
    # the 200 mm square's outline, light, for cutting
    cv2.rectangle(img, (edge, edge), (n - 1 - edge, n - 1 - edge), grey, 1)
    scale = px_per_mm / 8
    cv2.putText(img, _caption(value), (edge, int(edge * 0.6)), cv2.FONT_HERSHEY_SIMPLEX, scale,
                (60, 60, 60), 1, cv2.LINE_AA)
    where = _where(value, table)
    if where:
        cv2.putText(img, where, (edge, n - int(edge * 0.35)), cv2.FONT_HERSHEY_SIMPLEX, scale * 0.8,
                    (60, 60, 60), 1, cv2.LINE_AA)
    return img


def write_pngs(values: list[int], directory: str | Path, px_per_mm: float = 4.0,
               table: TagTable | None = None) -> list[Path]:
    """Write ``tag_NN.png`` for each value into ``directory`` (made if missing); the paths."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    out = []
    from ardrone_gcs.outputs import atomic_write

    for v in values:
        p = d / f"tag_{v:02d}.png"
        ok, png = cv2.imencode(".png", tag_png(v, px_per_mm, table))
        if not ok:                              # pragma: no cover - OpenCV failure
            raise OSError(f"cannot encode {p}")
        atomic_write(p, png.tobytes())          # UserFileError naming the file
        out.append(p)
    return out


def board_fits(cols: int, rows: int, square_mm: float, paper: str = "a4") -> str | None:
    """None if a COLSxROWS board of ``square_mm`` squares fits on ``paper`` (either way round),
    else a sentence saying what does."""
    pw, ph = PAPERS[paper]
    w, h = (cols + 1) * square_mm, (rows + 1) * square_mm
    m, notes = BOARD_MARGIN_MM, BOARD_NOTES_MM
    portrait = (pw - 2 * m, ph - 2 * m - notes)          # room for (width, height)
    landscape = (ph - 2 * m, pw - 2 * m - notes)
    if any(w <= rw and h <= rh for rw, rh in (portrait, landscape)):
        return None
    biggest = max(min(rw / (cols + 1), rh / (rows + 1)) for rw, rh in (portrait, landscape))
    return (f"a {cols}x{rows} board of {square_mm:g} mm squares is {w:g} x {h:g} mm and does "
            f"not fit on {paper} paper; use --square-mm {math.floor(biggest):d} or less")


#: the board page's margin and the room kept below the board for its notes (mm)
BOARD_MARGIN_MM = 7.0          # printers leave about 5 mm unprinted
BOARD_NOTES_MM = 18.0


def board_pdf(cols: int, rows: int, square_mm: float, paper: str = "a4") -> bytes:
    """A one-page PDF of a chessboard at 1:1 scale: ``cols`` x ``rows`` inner corners (OpenCV's
    pattern size), ``square_mm`` squares, the top-left square black, a 100 mm scale bar."""
    from fpdf import FPDF

    if paper not in PAPERS:
        raise ValueError(f"unknown paper {paper!r}; choose one of {', '.join(PAPERS)}")
    if cols < 2 or rows < 2:
        raise ValueError("a board needs at least 2x2 inner corners")
    if not square_mm > 0:
        raise ValueError("the square side must be positive")
    problem = board_fits(cols, rows, square_mm, paper)
    if problem:
        raise ValueError(problem)
    pw, ph = PAPERS[paper]
    w, h = (cols + 1) * square_mm, (rows + 1) * square_mm
    landscape = not (w <= pw - 2 * BOARD_MARGIN_MM
                     and h <= ph - 2 * BOARD_MARGIN_MM - BOARD_NOTES_MM)
    if landscape:
        pw, ph = ph, pw
    pdf = FPDF(unit="mm", format=(pw, ph))
    pdf.set_auto_page_break(False)
    pdf.set_margins(0, 0, 0)
    pdf.set_title(f"ardrone-gcs calibration board {cols}x{rows}, {square_mm:g} mm")
    pdf.set_creator("ardrone-gcs tags --board")
    pdf.add_page()
    x0 = (pw - w) / 2
    y0 = max(BOARD_MARGIN_MM, (ph - BOARD_NOTES_MM - h) / 2)
    pdf.set_fill_color(0, 0, 0)
    for j in range(rows + 1):
        for i in range(cols + 1):
            if (i + j) % 2 == 0:
                pdf.rect(x0 + i * square_mm, y0 + j * square_mm, square_mm, square_mm, style="F")
    by, bx = y0 + h + 5, x0
    pdf.set_draw_color(0, 0, 0)
    pdf.set_line_width(0.4)
    pdf.line(bx, by, bx + 100, by)
    for t in (0, 50, 100):
        pdf.line(bx + t, by - 2, bx + t, by + 2)
    pdf.set_text_color(0, 0, 0)
    pdf.set_font("Helvetica", size=8)
    pdf.text(bx + 104, by + 1, "100 mm: check the print scale with a ruler (print at 100 %, "
                               "no fit to page)")
    pdf.text(bx, by + 6, f"calibration board: {cols}x{rows} inner corners, {square_mm:g} mm "
                         f"squares; ardrone-gcs calibrate ... --board {cols}x{rows} "
                         f"--square-mm {square_mm:g}")
    pdf.text(bx, by + 11, "Glue it flat on card. Photograph it from many places of the picture, "
                          "tilted 15-30 deg, the whole board in view.")
    return bytes(pdf.output())
