"""``ardrone-gcs tags``: print tags (PDF to stdout, or PNGs) and write grid tag tables (YAML).

    ardrone-gcs tags --print 0-63 > tags.pdf
    ardrone-gcs tags --print 0-7,12,40-43 --paper letter --table tag_tables/demo.yaml > t.pdf
    ardrone-gcs tags --print 0-15 --png out/
    ardrone-gcs tags --grid 4x4 --spacing 1000 --origin 0,0 --first 0 > tag_tables/room.yaml
    ardrone-gcs tags --board 8x6 --square-mm 25 > board.pdf     (for ardrone-gcs calibrate)
"""

from __future__ import annotations

import argparse
import math
import sys

from ardrone_gcs.cli import _options
from ardrone_gcs.vision.tagcode import MIN_SPACING_MM, VALUE_COUNT

#: the farthest a tag may lie from the origin, mm (``plan.tag_table.COORD_LIMIT_MM``)
COORD_LIMIT_MM = 100_000.0

HELP = ("print floor tags (PDF to stdout or PNG files), write grid tag tables, print a "
        "calibration chessboard")


def parse_values(text: str) -> list[int]:
    """Values from a list of numbers and ranges: '0-7,12,40-43' (sorted, each once)."""
    out: set[int] = set()
    for part in text.replace(" ", "").split(","):
        if not part:
            continue
        lo_s, sep, hi_s = part.partition("-")
        try:
            lo = int(lo_s)
            hi = int(hi_s) if sep else lo
        except ValueError:
            raise argparse.ArgumentTypeError(f"{part!r} is not a value or a range like 0-7") from None
        if lo > hi:
            raise argparse.ArgumentTypeError(f"range {part!r} runs backwards")
        if lo < 0 or hi >= VALUE_COUNT:
            raise argparse.ArgumentTypeError(f"{part!r}: tag values are 0..{VALUE_COUNT - 1}")
        out.update(range(lo, hi + 1))
    if not out:
        raise argparse.ArgumentTypeError("no values given")
    return sorted(out)


def _grid(text: str) -> tuple[int, int]:
    cols, sep, rows = text.lower().partition("x")
    try:
        c, r = int(cols), int(rows)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected COLSxROWS, like 4x4") from None
    if not sep or c < 1 or r < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: expected COLSxROWS, like 4x4")
    return c, r


def _point(text: str) -> tuple[float, float]:
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected X,Y in mm, like 0,0") from None
    if not all(math.isfinite(v) and abs(v) <= COORD_LIMIT_MM for v in (x, y)):
        raise argparse.ArgumentTypeError(f"{text!r}: expected X,Y in mm within "
                                         f"-{COORD_LIMIT_MM:g}..{COORD_LIMIT_MM:g}, like 0,0")
    return x, y


#: the options of each mode (their defaults when not given); each refused with the other modes
OPTION_DEFAULTS = {"spacing": 1000.0, "origin": (0.0, 0.0), "first": 0, "name": None, "paper": "a4",
                   "table": None, "png": None, "square_mm": 25.0}
MODE_OPTIONS = {"--grid": {"spacing", "origin", "first", "name"},
                "--print": {"paper", "table", "png"}, "--board": {"paper", "square_mm"}}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    what = parser.add_mutually_exclusive_group(required=True)
    what.add_argument("--print", dest="values", type=parse_values, metavar="VALUES",
                      help="tags to print: numbers and ranges, like 0-63 or 0-7,12,40-43")
    what.add_argument("--grid", type=_grid, metavar="COLSxROWS",
                      help="write a tag table (YAML, to stdout) for a grid of tags, like 4x4")
    what.add_argument("--board", type=_grid, metavar="COLSxROWS",
                      help="print a camera-calibration chessboard (PDF to stdout, true scale) "
                           "with COLSxROWS inner corners, like 8x6 (for 'ardrone-gcs calibrate')")
    parser.add_argument("--square-mm", type=_options.number(0.0, 1000.0, lo_open=True, unit=" mm"),
                        default=None, metavar="S", help="board: the side of one square in mm (default 25)")
    parser.add_argument("--paper", choices=("a4", "letter"), default=None, help="paper size (default a4)")
    parser.add_argument("--table", metavar="FILE", help="tag table: print each tag's world position")
    parser.add_argument("--png", metavar="DIR", help="write tag_NN.png pictures into DIR instead of a PDF")
    parser.add_argument("--spacing", type=_options.number(MIN_SPACING_MM, COORD_LIMIT_MM, unit=" mm"),
                        default=None, metavar="MM",
                        help="grid: distance between neighbouring tags in mm (default 1000, minimum 400)")
    parser.add_argument("--origin", type=_point, default=None, metavar="X,Y",
                        help="grid: position of the first tag in mm (default 0,0; write "
                             "--origin=-500,0 for a negative X)")
    parser.add_argument("--first", type=_options.whole(0, VALUE_COUNT - 1, "a tag value"), default=None,
                        metavar="N", help="grid: first value (default 0)")
    parser.add_argument("--name", default=None, help="grid: the table's name (default grid-COLSxROWS)")


def _run_grid(args: argparse.Namespace) -> int:
    from ardrone_gcs.plan.tag_table import grid_tags, table_yaml

    cols, rows = args.grid
    try:
        tags = grid_tags(cols, rows, args.spacing, args.origin, args.first)
    except ValueError as exc:
        print(f"ardrone-gcs tags: {exc}", file=sys.stderr)
        return 2
    name = args.name or f"grid-{cols}x{rows}"
    comment = (f"{cols}x{rows} grid, {args.spacing:g} mm spacing, values {args.first}.."
               f"{args.first + cols * rows - 1}, first at ({args.origin[0]:g}, {args.origin[1]:g}) mm")
    sys.stdout.write(table_yaml(name, tags, comment))
    return 0


def _run_board(args: argparse.Namespace) -> int:
    from ardrone_gcs.vision import printing

    cols, rows = args.board
    size = f"{cols}x{rows}"
    if cols < 2 or rows < 2 or not args.square_mm > 0:
        print("ardrone-gcs tags: a board needs at least 2x2 inner corners and a positive "
              "--square-mm", file=sys.stderr)
        return 2
    problem = printing.board_fits(cols, rows, args.square_mm, args.paper)
    if problem:
        print(f"ardrone-gcs tags: {problem}", file=sys.stderr)
        return 2
    out = sys.stdout
    if out.isatty():
        print("ardrone-gcs tags: refusing to write a PDF to the terminal; redirect it to a file:\n"
              f"    ardrone-gcs tags --board {size} --square-mm {args.square_mm:g} > board.pdf",
              file=sys.stderr)
        return 2
    data = printing.board_pdf(cols, rows, args.square_mm, args.paper)
    out.flush()
    out.buffer.write(data)
    out.buffer.flush()
    return 0


def _refuse_misplaced(args: argparse.Namespace) -> int | None:
    """Each option only with the mode it belongs to (--print, --grid, --board); the defaults of
    the mode's options filled in."""
    mode = "--grid" if args.grid is not None else "--board" if args.board is not None else "--print"
    given = [f"--{k.replace('_', '-')}" for k in OPTION_DEFAULTS
             if k not in MODE_OPTIONS[mode] and getattr(args, k) is not None]
    if given:
        return _options.refuse("ardrone-gcs tags", f"{', '.join(given)} "
                               f"{'does' if len(given) == 1 else 'do'} not apply to {mode}")
    for key in MODE_OPTIONS[mode]:
        if getattr(args, key) is None:
            setattr(args, key, OPTION_DEFAULTS[key])
    return None


def run(args: argparse.Namespace) -> int:
    refused = _refuse_misplaced(args)
    if refused is not None:
        return refused
    if args.grid is not None:
        return _run_grid(args)
    if args.board is not None:
        return _run_board(args)
    from ardrone_gcs.vision import printing

    table = None
    if args.table:
        from ardrone_gcs.plan.tag_table import load_tag_table

        table = load_tag_table(args.table)
    if args.png:
        from ardrone_gcs.outputs import check_output_dir

        check_output_dir(args.png, what="tag pictures")
        for path in printing.write_pngs(args.values, args.png, table=table):
            print(path)
        return 0
    out = sys.stdout
    if out.isatty():
        print("ardrone-gcs tags: refusing to write a PDF to the terminal; redirect it to a file:\n"
              f"    ardrone-gcs tags --print {_values_text(args.values)} > tags.pdf\n"
              "or write PNG pictures with --png DIR", file=sys.stderr)
        return 2
    data = printing.tags_pdf(args.values, args.paper, table)
    out.flush()
    out.buffer.write(data)
    out.buffer.flush()
    return 0


def _values_text(values: list[int]) -> str:
    parts, start, prev = [], values[0], values[0]
    for v in values[1:] + [None]:          # type: ignore[list-item]
        if v is not None and v == prev + 1:
            prev = v
            continue
        parts.append(str(start) if start == prev else f"{start}-{prev}")
        if v is not None:
            start = prev = v
    return ",".join(parts)
