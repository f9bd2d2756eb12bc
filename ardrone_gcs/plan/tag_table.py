"""Tag tables: which tag value lies where on the floor (YAML in, a validated ``TagTable`` out).

A table names itself and maps tag values (0..63) to the world position of the tag centre in mm::

    name: lab-4x4
    tags:
      0: {x: 0, y: 0}
      1: {x: 1000, y: 0}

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

import yaml

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.vision.tagcode import MIN_SPACING_MM, VALUE_COUNT
from ardrone_gcs.yamlfile import YamlDoc, load_yaml, parse_yaml

TOP_KEYS = ("name", "description", "tags")
TAG_KEYS = ("x", "y")


@dataclass(frozen=True)
class TagTable:
    """A validated tag table: its name, value -> (x, y) of the tag centre in mm, and its file."""

    name: str
    tags: dict[int, tuple[float, float]] = field(default_factory=dict)
    path: str | None = None

    def bounds(self) -> tuple[float, float, float, float]:
        """(x_min, y_min, x_max, y_max) of the tag centres, mm (all zero for an empty table)."""
        if not self.tags:
            return (0.0, 0.0, 0.0, 0.0)
        xs = [p[0] for p in self.tags.values()]
        ys = [p[1] for p in self.tags.values()]
        return (min(xs), min(ys), max(xs), max(ys))

    def position(self, value: int) -> tuple[float, float] | None:
        """The world position of tag ``value``, or None when the table does not list it."""
        return self.tags.get(value)


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _duplicate_values(text: str) -> list[tuple[int, Any]]:
    """(line, key) of every key repeated inside the ``tags`` mapping (YAML keeps only the last)."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError:
        return []
    if not isinstance(root, yaml.MappingNode):
        return []
    out: list[tuple[int, Any]] = []
    for key_node, value_node in root.value:
        if getattr(key_node, "value", None) != "tags" or not isinstance(value_node, yaml.MappingNode):
            continue
        seen: set[str] = set()
        for k, _ in value_node.value:
            text_key = str(getattr(k, "value", ""))
            if text_key in seen:
                out.append((k.start_mark.line + 1, text_key))
            seen.add(text_key)
    return out


def tag_table_from_doc(doc: YamlDoc, text: str | None = None) -> TagTable:
    """Validate a parsed YAML document as a tag table; UserFileError lists every problem."""
    problems: list[tuple[int | None, str]] = []
    data = doc.data
    if not isinstance(data, dict):
        raise UserFileError.single(doc.path, doc.line(), "a tag table must be a mapping with 'name' and 'tags'")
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
    lines: dict[int, int | None] = {}
    if tags_node is None:
        problems.append((doc.line(), "missing 'tags'"))
    elif not isinstance(tags_node, dict):
        problems.append((doc.line("tags"), "'tags' must be a mapping: value -> {x: mm, y: mm}"))
    else:
        if not tags_node:
            problems.append((doc.line("tags"), "'tags' lists no tag"))
        for line, key in _duplicate_values(text or ""):
            problems.append((line, f"tag value {key} is listed twice"))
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
                    problems.append((doc.line("tags", value, k), f"tag {value}: unknown key {k!r} (expected x, y)"))
                    ok = False
            for k in TAG_KEYS:
                if k not in entry:
                    problems.append((line, f"tag {value}: missing coordinate '{k}'"))
                    ok = False
                elif not _is_number(entry[k]):
                    problems.append((doc.line("tags", value, k),
                                     f"tag {value}: coordinate '{k}' must be a number of mm, got {entry[k]!r}"))
                    ok = False
            if ok:
                tags[value] = (float(entry["x"]), float(entry["y"]))
                lines[value] = line
        ordered = list(tags.items())
        for i, (va, pa) in enumerate(ordered):
            for vb, pb in ordered[i + 1:]:
                d = math.hypot(pa[0] - pb[0], pa[1] - pb[1])
                if d < MIN_SPACING_MM:
                    problems.append((lines[vb], f"tags {va} and {vb} are {d:.0f} mm apart, closer than "
                                                f"the minimum spacing of {MIN_SPACING_MM:.0f} mm"))
    if problems:
        problems.sort(key=lambda p: (p[0] is None, p[0] or 0))
        raise UserFileError(doc.path, problems)
    return TagTable(name=str(name), tags=tags, path=doc.path)


def load_tag_table(path: str | Path) -> TagTable:
    """Read and validate a tag table file (raises UserFileError with every problem found)."""
    doc = load_yaml(path)
    return tag_table_from_doc(doc, Path(path).read_text(encoding="utf-8"))


def parse_tag_table(text: str, path: str = "<string>") -> TagTable:
    """Validate tag-table YAML text (as ``load_tag_table`` does for a file)."""
    return tag_table_from_doc(parse_yaml(text, path), text)


def grid_tags(cols: int, rows: int, spacing: float, origin: tuple[float, float] = (0.0, 0.0),
              first: int = 0) -> dict[int, tuple[float, float]]:
    """Values ``first``.. laid row by row (X first, then Y up) on a ``cols`` x ``rows`` grid."""
    if cols < 1 or rows < 1:
        raise ValueError("a grid needs at least one column and one row")
    if first < 0 or first + cols * rows > VALUE_COUNT:
        raise ValueError(f"values {first}..{first + cols * rows - 1} do not fit in 0..{VALUE_COUNT - 1}")
    if spacing < MIN_SPACING_MM:
        raise ValueError(f"spacing {spacing:g} mm is below the minimum of {MIN_SPACING_MM:.0f} mm")
    ox, oy = origin
    return {first + r * cols + c: (ox + c * spacing, oy + r * spacing) for r in range(rows) for c in range(cols)}


def _num(v: float) -> str:
    return str(int(v)) if float(v).is_integer() else repr(float(v))


def table_yaml(name: str, tags: dict[int, tuple[float, float]], comment: str | None = None) -> str:
    """The YAML text of a tag table (one line a tag, values in order)."""
    out = [f"# {comment}"] if comment else []
    shown = name if re.fullmatch(r"[A-Za-z0-9_.\-]+", name) else json.dumps(name)
    out += [f"name: {shown}", "tags:"]
    for value in sorted(tags):
        x, y = tags[value]
        out.append(f"  {value}: {{x: {_num(x)}, y: {_num(y)}}}")
    return "\n".join(out) + "\n"
