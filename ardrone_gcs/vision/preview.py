"""A few lines of text that show a sighting as the camera sees it, for the TUI and the CLI.

The four circles are placed on a small character grid in their seen orientation (picture up is
up), each as a two-letter colour code (plain text) or a coloured disc (Rich markup), followed by
the value, the rotation and the colour names.
"""

from __future__ import annotations

from ardrone_gcs.vision.sighting import Sighting

GRID_W, GRID_H = 15, 5
CODES = {"black": "Bk", "blue": "Bl", "red": "Rd", "green": "Gn", "gray": "Gy"}
MARKUP = {
    "black": "[bold white on black]Bk[/]",
    "blue": "[bold white on blue]Bl[/]",
    "red": "[bold white on red]Rd[/]",
    "green": "[bold white on green]Gn[/]",
    "gray": "[bold black on grey62]Gy[/]",
}


def preview_lines(s: Sighting, *, markup: bool = False) -> list[str]:
    """The preview of ``s`` as lines: GRID_H lines of circles, then the value/rotation lines."""
    names = ("black",) + tuple(s.colours)
    cx, cy = s.center
    side = max(1e-6, sum(
        ((s.circles[a][0] - s.circles[b][0]) ** 2 + (s.circles[a][1] - s.circles[b][1]) ** 2) ** 0.5
        for a, b in ((0, 1), (1, 3), (3, 2), (2, 0))) / 4)
    cells: list[list[str]] = [[" "] * GRID_W for _ in range(GRID_H)]
    for (u, v), name in zip(s.circles, names):
        col = int(round(((u - cx) / side + 0.75) / 1.5 * (GRID_W - 2)))
        row = int(round(((v - cy) / side + 0.75) / 1.5 * (GRID_H - 1)))
        col = max(0, min(GRID_W - 2, col))
        row = max(0, min(GRID_H - 1, row))
        code = MARKUP.get(name, "??") if markup else CODES.get(name, "??")
        cells[row][col] = code
        cells[row][col + 1] = ""
    lines = ["".join(r).rstrip() for r in cells]
    b, c, d = s.colours
    lines.append(f"tag {s.value}  rot {s.rotation_deg:+.0f} deg  conf {s.confidence:.2f}")
    lines.append(f"B {b}, C {c}, D {d}")
    return lines


def preview_text(s: Sighting, *, markup: bool = False) -> str:
    """``preview_lines`` joined with newlines."""
    return "\n".join(preview_lines(s, markup=markup))
