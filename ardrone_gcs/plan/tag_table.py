"""Tag tables: which tag value lies where on the floor (YAML in, a validated ``TagTable`` out).

A table names itself and maps tag values (0..63) to the world position of the tag centre in mm::

    name: lab-4x4
    tags:
      0: {x: 0, y: 0}
      1: {x: 1000, y: 0, yaw: 90}

A survey (``ardrone-gcs survey table``) also writes ``sigma_mm``, ``sigma_deg`` and
``sightings`` per tag (information, not used) and lists the tags it saw too little to use under
a top-level ``uncertain:`` mapping (kept for the pilot, never used for a fix).

``yaw`` (optional, degrees, default 0) is the rotation of the tag's +Y arrow (bottom-left circle
to the black circle) from the world's +Y, clockwise positive as headings are: a tag laid askew
keeps its meaning. Its range is -180..360 (wrapped to (-180, 180]).

``load_tag_table`` rejects, every problem at once as ``path:line: message``: a value outside
0..63, a value listed twice, a missing or non-numeric coordinate, two tags closer than the
minimum spacing (400 mm), unknown keys. ``grid_yaml`` writes the YAML of a grid layout.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.vision.tagcode import MIN_SPACING_MM, VALUE_COUNT
from ardrone_gcs.yamlfile import YamlDoc, load_yaml, parse_yaml

TOP_KEYS = ("name", "description", "tags", "uncertain")
#: what a survey writes beside each tag: its one-sigma and how many pictures saw it (information)
INFO_KEYS = ("sigma_mm", "sigma_deg", "sightings")
TAG_KEYS = ("x", "y", "yaw") + INFO_KEYS
#: the values a tag's yaw may take in a file (degrees)
YAW_RANGE_DEG = (-180.0, 360.0)
#: a tag may lie this far (mm) from the origin on either axis: 100 m
COORD_LIMIT_MM = 100_000.0


@dataclass(frozen=True)
class TagTable:
    """A validated tag table: its name, value -> (x, y) of the tag centre in mm, and its file.

    ``yaws`` holds the tags laid rotated (value -> degrees, clockwise from world +Y); a tag not
    in it lies on the world axes. ``area`` (x0, y0, x1, y1) widens ``bounds`` beyond the tag
    centres: a survey plan flies over an area its table does not cover yet.
    """

    name: str
    tags: dict[int, tuple[float, float]] = field(default_factory=dict)
    path: str | None = None
    yaws: dict[int, float] = field(default_factory=dict)
    area: tuple[float, float, float, float] | None = None

    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the tag centres and the area, mm (zeros when empty)."""
        xs = [p[0] for p in self.tags.values()]
        ys = [p[1] for p in self.tags.values()]
        if self.area is not None:
            xs += [self.area[0], self.area[2]]
            ys += [self.area[1], self.area[3]]
        if not xs:
            return (0.0, 0.0, 0.0, 0.0)
        return (min(xs), min(ys), max(xs), max(ys))

    def position(self, value: int) -> tuple[float, float] | None:
        """The world position of tag ``value``, or None when the table does not list it."""
        return self.tags.get(value)

    def yaw(self, value: int) -> float:
        """The rotation of tag ``value`` (degrees clockwise from world +Y; 0 if not rotated)."""
        return float(self.yaws.get(value, 0.0))

    def poses(self) -> dict[int, tuple[float, float, float]]:
        """value -> (x, y, yaw_deg) of every tag: what the tag fix and the floor renderer use."""
        return {v: (p[0], p[1], self.yaw(v)) for v, p in self.tags.items()}


def wrap_yaw(deg: float) -> float:
    """An angle in degrees wrapped to (-180, 180]."""
    a = math.fmod(float(deg), 360.0)
    if a <= -180.0:
        a += 360.0
    elif a > 180.0:
        a -= 360.0
    return a


def tag_poses(table: Any) -> dict[int, tuple[float, float, float]]:
    """value -> (x, y, yaw_deg) from a ``TagTable`` or a mapping of (x, y) or (x, y, yaw)."""
    if table is None:
        return {}
    if hasattr(table, "poses"):
        return table.poses()
    tags = getattr(table, "tags", table)
    return {int(v): (float(p[0]), float(p[1]), float(p[2]) if len(p) > 2 else 0.0)
            for v, p in tags.items()}


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def tag_table_from_doc(doc: YamlDoc, text: str | None = None) -> TagTable:
    """Validate a parsed YAML document as a tag table; UserFileError lists every problem.

    (``text`` is accepted for older callers and not needed: repeats come with ``doc``.)
    """
    problems: list[tuple[int | None, str]] = []
    data = doc.data
    if not isinstance(data, dict):
        doc.fail_if([(doc.line(), "a tag table must be a mapping with 'name' and 'tags'")])
    for key in data:
        if key not in TOP_KEYS:
            problems.append((doc.line(key), f"unknown key {key!r} (expected: {', '.join(TOP_KEYS)})"))
    name = data.get("name")
    if name is None:
        problems.append((doc.line(), "missing 'name'"))
    elif not isinstance(name, str) or not name.strip():
        problems.append((doc.line("name"), "'name' must be a non-empty text"))
    tags_node = data.get("tags")
    tags: dict[int, tuple[float, float]] = {}
    yaws: dict[int, float] = {}
    lines: dict[int, int | None] = {}
    if tags_node is None:
        problems.append((doc.line(), "missing 'tags'"))
    elif not isinstance(tags_node, dict):
        problems.append((doc.line("tags"), "'tags' must be a mapping: value -> {x: mm, y: mm}"))
    else:
        if not tags_node:
            problems.append((doc.line("tags"), "'tags' lists no tag"))
        for where, key, first, again in doc.duplicates:
            if where == ("tags",):
                problems.append((again, f"tag value {key} is listed twice (lines {first} and {again})"))
        for value, entry in tags_node.items():
            line = doc.line("tags", value)
            if isinstance(value, bool) or not isinstance(value, int):
                problems.append((line, f"tag value {value!r} is not an integer 0..{VALUE_COUNT - 1}"))
                continue
            if not 0 <= value < VALUE_COUNT:
                problems.append((line, f"tag value {value} is outside 0..{VALUE_COUNT - 1}"))
                continue
            if not isinstance(entry, dict):
                problems.append((line, f"tag {value}: expected {{x: mm, y: mm}}, got {entry!r}"))
                continue
            ok = True
            for k in entry:
                if k not in TAG_KEYS:
                    problems.append((doc.line("tags", value, k), f"tag {value}: unknown key {k!r} (expected x, y, yaw)"))
                    ok = False
            for k in ("x", "y"):
                if k not in entry:
                    problems.append((line, f"tag {value}: missing coordinate '{k}'"))
                    ok = False
                elif not _is_number(entry[k]):
                    problems.append((doc.line("tags", value, k),
                                     f"tag {value}: coordinate '{k}' must be a number of mm, got {entry[k]!r}"))
                    ok = False
                elif abs(entry[k]) > COORD_LIMIT_MM:
                    problems.append((doc.line("tags", value, k),
                                     f"tag {value}: {k} = {entry[k]:.6g} mm is outside "
                                     f"-{COORD_LIMIT_MM:g}..{COORD_LIMIT_MM:g} mm"))
                    ok = False
            for k in INFO_KEYS:
                if k in entry and (not _is_number(entry[k]) or entry[k] < 0):
                    problems.append((doc.line("tags", value, k),
                                     f"tag {value}: '{k}' must be a number >= 0, got {entry[k]!r}"))
                    ok = False
            if "yaw" in entry:
                yaw = entry["yaw"]
                if not _is_number(yaw) or not YAW_RANGE_DEG[0] <= yaw <= YAW_RANGE_DEG[1]:
                    problems.append((doc.line("tags", value, "yaw"),
                                     f"tag {value}: 'yaw' must be a number of degrees in "
                                     f"{YAW_RANGE_DEG[0]:g}..{YAW_RANGE_DEG[1]:g}, got {yaw!r}"))
                    ok = False
            if ok:
                tags[value] = (float(entry["x"]), float(entry["y"]))
                if "yaw" in entry and wrap_yaw(entry["yaw"]) != 0.0:
                    yaws[value] = wrap_yaw(entry["yaw"])
                lines[value] = line
        ordered = list(tags.items())
        for i, (va, pa) in enumerate(ordered):
            for vb, pb in ordered[i + 1:]:
                d = math.hypot(pa[0] - pb[0], pa[1] - pb[1])
                if d < MIN_SPACING_MM:
                    problems.append((lines[vb], f"tags {va} and {vb} are {d:.0f} mm apart, closer than "
                                                f"the minimum spacing of {MIN_SPACING_MM:.0f} mm"))
    uncertain = data.get("uncertain")
    if uncertain is not None and not (isinstance(uncertain, dict) and all(
            isinstance(v, int) and not isinstance(v, bool) and isinstance(e, dict) for v, e in uncertain.items())):
        problems.append((doc.line("uncertain"), "'uncertain' must map tag values to {x, y, ...} "
                                                "(tags a survey saw too little to use)"))
    doc.fail_if(problems, skip=(("tags",),))
    return TagTable(name=str(name), tags=tags, path=doc.path, yaws=yaws)


def load_tag_table(path: str | Path) -> TagTable:
    """Read and validate a tag table file (raises UserFileError with every problem found)."""
    return tag_table_from_doc(load_yaml(path))


def parse_tag_table(text: str, path: str = "<string>") -> TagTable:
    """Validate tag-table YAML text (as ``load_tag_table`` does for a file)."""
    return tag_table_from_doc(parse_yaml(text, path))


def grid_tags(cols: int, rows: int, spacing: float, origin: tuple[float, float] = (0.0, 0.0),
              first: int = 0) -> dict[int, tuple[float, float]]:
    """Values ``first``.. laid row by row (X first, then Y up) on a ``cols`` x ``rows`` grid."""
    if cols < 1 or rows < 1:
        raise ValueError("a grid needs at least one column and one row")
    if first < 0 or first + cols * rows > VALUE_COUNT:
        raise ValueError(f"values {first}..{first + cols * rows - 1} do not fit in 0..{VALUE_COUNT - 1}")
    if not math.isfinite(spacing) or spacing < MIN_SPACING_MM:
        raise ValueError(f"spacing {spacing:g} mm: expected a number of mm >= {MIN_SPACING_MM:.0f}")
    ox, oy = origin
    if not (math.isfinite(ox) and math.isfinite(oy)):
        raise ValueError(f"origin ({ox:g}, {oy:g}): expected finite numbers of mm")
    far = max(abs(ox), abs(oy), abs(ox + (cols - 1) * spacing), abs(oy + (rows - 1) * spacing))
    if far > COORD_LIMIT_MM:
        raise ValueError(f"the grid reaches {far:.6g} mm from the origin; a table's tags lie "
                         f"within {COORD_LIMIT_MM:g} mm of it")
    return {first + r * cols + c: (ox + c * spacing, oy + r * spacing) for r in range(rows) for c in range(cols)}


def _num(v: float) -> str:
    return str(int(v)) if float(v).is_integer() else repr(float(v))


def table_yaml(name: str, tags: dict[int, tuple[float, float]], comment: str | None = None,
               yaws: dict[int, float] | None = None) -> str:
    """The YAML text of a tag table (one line a tag, values in order; ``yaw`` when not 0)."""
    out = [f"# {comment}"] if comment else []
    shown = name if re.fullmatch(r"[A-Za-z0-9_.\-]+", name) else json.dumps(name)
    out += [f"name: {shown}", "tags:"]
    for value in sorted(tags):
        x, y = tags[value][:2]
        yaw = (yaws or {}).get(value, 0.0)
        extra = f", yaw: {_num(yaw)}" if yaw else ""
        out.append(f"  {value}: {{x: {_num(x)}, y: {_num(y)}{extra}}}")
    return "\n".join(out) + "\n"
