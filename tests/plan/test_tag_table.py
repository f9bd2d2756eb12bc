"""Tag tables: loading, every validation rule of tags.md reported as path:line, grid layouts."""

from __future__ import annotations

from pathlib import Path

import pytest

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.plan.tag_table import grid_tags, load_tag_table, parse_tag_table, table_yaml

ROOT = Path(__file__).resolve().parents[2]


def _problems(text: str) -> list[tuple[int | None, str]]:
    with pytest.raises(UserFileError) as info:
        parse_tag_table(text, "t.yaml")
    return info.value.problems


def test_demo_table_is_a_4x4_grid():
    """The shipped demo table is 16 tags 0..15 on a 1000 mm grid from (0,0) to (3000,3000)."""
    t = load_tag_table(ROOT / "tag_tables" / "demo.yaml")
    assert sorted(t.tags) == list(range(16))
    assert t.tags[5] == (1000.0, 1000.0)
    assert t.bounds() == (0.0, 0.0, 3000.0, 3000.0)


def test_every_shipped_table_loads():
    """Every table under tag_tables/ is valid."""
    files = sorted((ROOT / "tag_tables").glob("*.yaml"))
    assert files
    for f in files:
        load_tag_table(f)


def test_value_outside_range_has_its_line():
    """A value outside 0..63 is reported at the line it was written on."""
    probs = _problems("name: t\ntags:\n  0: {x: 0, y: 0}\n  64: {x: 1000, y: 0}\n")
    assert probs == [(4, "tag value 64 is outside 0..63")]


def test_duplicate_value_is_reported():
    """A value listed twice is reported at its second line naming both, though YAML would keep
    only one."""
    probs = _problems("name: t\ntags:\n  3: {x: 0, y: 0}\n  3: {x: 1000, y: 0}\n")
    assert (4, "tag value 3 is listed twice (lines 3 and 4)") in probs


def test_missing_and_non_numeric_coordinates():
    """A missing coordinate and a non-numeric one are both reported, each at its line."""
    probs = _problems("name: t\ntags:\n  1: {x: 0}\n  2:\n    x: 1000\n    y: far\n")
    assert (3, "tag 1: missing coordinate 'y'") in probs
    assert any(line == 6 and "'y' must be a number" in msg for line, msg in probs)


def test_too_close_tags():
    """Two tags closer than 400 mm are rejected, naming both and the distance."""
    probs = _problems("name: t\ntags:\n  1: {x: 0, y: 0}\n  2: {x: 300, y: 0}\n")
    assert probs == [(4, "tags 1 and 2 are 300 mm apart, closer than the minimum spacing of 400 mm")]


def test_exactly_minimum_spacing_is_fine():
    """Tags exactly 400 mm apart are accepted."""
    t = parse_tag_table("name: t\ntags:\n  1: {x: 0, y: 0}\n  2: {x: 400, y: 0}\n")
    assert t.tags == {1: (0.0, 0.0), 2: (400.0, 0.0)}


def test_unknown_keys_everywhere():
    """Unknown keys at the top and inside a tag are reported with their lines; all at once."""
    probs = _problems("name: t\ncolour: red\ntags:\n  1: {x: 0, y: 0, z: 3}\n  70: {x: 1, y: 1}\n")
    lines = [p[0] for p in probs]
    assert lines == sorted(lines)
    assert any(line == 2 and "unknown key 'colour'" in m for line, m in probs)
    assert any(line == 4 and "unknown key 'z'" in m for line, m in probs)
    assert any(line == 5 and "outside 0..63" in m for line, m in probs)


def test_error_text_is_path_line_message(tmp_path):
    """str(UserFileError) gives path:line: message lines for a file on disk."""
    f = tmp_path / "bad.yaml"
    f.write_text("name: t\ntags:\n  x: {x: 0, y: 0}\n")
    with pytest.raises(UserFileError) as info:
        load_tag_table(f)
    assert str(info.value) == f"{f}:3: tag value 'x' is not an integer 0..63"


def test_not_a_mapping_and_missing_parts():
    """A file that is not a mapping, or lacks name/tags, is rejected with a reason."""
    assert "mapping" in _problems("- 1\n- 2\n")[0][1]
    msgs = [m for _, m in _problems("description: nothing\n")]
    assert "missing 'name'" in msgs and "missing 'tags'" in msgs


def test_grid_round_trips_through_yaml():
    """A grid written as YAML loads back to the same positions."""
    tags = grid_tags(3, 2, 500, origin=(100, -200), first=10)
    assert tags[10] == (100, -200) and tags[12] == (1100, -200) and tags[13] == (100, 300)
    t = parse_tag_table(table_yaml("my room", tags, "a comment"))
    assert t.name == "my room" and t.tags == {k: (float(x), float(y)) for k, (x, y) in tags.items()}


def test_grid_limits():
    """A grid that does not fit 0..63 or is spaced below 400 mm is refused."""
    with pytest.raises(ValueError):
        grid_tags(8, 9, 1000)
    with pytest.raises(ValueError):
        grid_tags(2, 2, 300)
