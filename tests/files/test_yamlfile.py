"""Every user file is read within bounds: size, aliases, NUL/binary/non-UTF-8, repeats, numbers."""

from __future__ import annotations

import time

import pytest

from ardrone_gcs.errors import UserFileError
from ardrone_gcs.yamlfile import load_yaml, parse_yaml

MAX_FILE_BYTES = 1 << 20            # yamlfile.MAX_FILE_BYTES

BOMB = "".join(f"{c}: &{c} [{', '.join(['*' + p] * 9) if p else ', '.join(['x'] * 9)}]\n"
               for p, c in zip([""] + list("abcdefgh"), "abcdefghi"))


def _problems(text: str, path: str = "f.yaml") -> list[tuple[int | None, str]]:
    with pytest.raises(UserFileError) as info:
        doc = parse_yaml(text, path)
        doc.fail_if([])
    return info.value.problems


def test_a_billion_laughs_is_refused_at_once():
    """An alias bomb (9 levels of 9 aliases: 9^9 values) is refused in bounded time and memory,
    with the line where the expansion passed the limit (it hung and grew to gigabytes)."""
    start = time.process_time()
    problems = _problems(BOMB)
    assert time.process_time() - start < 5.0            # a bound against a hang, not a benchmark
    assert problems[0][0] is not None and "refused" in problems[0][1]


def test_too_many_aliases_and_recursive_aliases_are_refused():
    """More than 100 aliases, or an alias that contains itself, is refused with a line."""
    many = "a: &a 1\nb: [" + ", ".join(["*a"] * 101) + "]\n"
    assert "more than 100 aliases" in _problems(many)[0][1]
    assert "refused" in _problems("a: &a [*a]\n")[0][1]


def test_deep_nesting_is_refused_not_a_recursion_error():
    """Thousands of nested lists are a located problem, not a RecursionError traceback."""
    assert "nested deeper" in _problems("a: " + "[" * 5000 + "]" * 5000 + "\n")[0][1]


def test_nul_and_binary_bytes_are_reported_as_path_line(tmp_path):
    """A NUL or another control byte is path:line (it was a yaml.reader.ReaderError traceback)."""
    f = tmp_path / "nul.yaml"
    f.write_bytes(b"name: x\ntags: a\x00b\n")
    with pytest.raises(UserFileError) as info:
        load_yaml(f)
    assert info.value.lines() == [f"{f}:2: a NUL byte: this is not a text file a person wrote "
                                  "(binary data?)"]
    f.write_bytes(b"a: 1\n\x07b: 2\n")
    with pytest.raises(UserFileError, match=r"nul.yaml:2: the control character U\+0007"):
        load_yaml(f)


def test_non_utf8_names_the_line_of_the_first_bad_byte(tmp_path):
    """Latin-1 text is refused at the line and column of its first non-UTF-8 byte."""
    f = tmp_path / "latin.yaml"
    f.write_bytes(b"name: ok\ndescription: caf\xe9\n")
    with pytest.raises(UserFileError) as info:
        load_yaml(f)
    assert info.value.problems == [(2, "not UTF-8 text: byte 0xe9 at column 17 (save the file as UTF-8)")]


def test_a_file_over_the_size_limit_is_refused_unread(tmp_path):
    """A file larger than 1 MiB is not a plan: refused without parsing it."""
    f = tmp_path / "big.yaml"
    f.write_bytes(b"# " + b"x" * MAX_FILE_BYTES + b"\n")
    with pytest.raises(UserFileError, match="larger than 1024 KiB"):
        load_yaml(f)


def test_a_directory_is_said_to_be_one(tmp_path):
    """A directory given as a file is "is a directory", not "not found" or a traceback."""
    with pytest.raises(UserFileError, match="is a directory"):
        load_yaml(tmp_path)


def test_repeated_keys_are_reported_with_both_lines():
    """A key written twice in any mapping is a problem naming both lines (last-wins was silent)."""
    problems = _problems("name: a\nwaypoints:\n  - {x: 1, y: 2, x: 3}\nname: b\n")
    assert problems == [
        (3, "key 'x' written twice in one mapping (both on line 3); YAML would keep only the last"),
        (4, "key 'name' written twice in one mapping (lines 1 and 4); YAML would keep only the last")]


@pytest.mark.parametrize("text, value", [
    ("1e3", 1000.0), ("-2.5E-1", -0.25), ("1.0e+3", 1000.0), (".5", 0.5), ("+12", 12),
    ("010", 10), ("0o17", 15), ("0x1F", 31), ("1_000", "1_000"), ("1:20", "1:20"),
    ("'1e3'", "1e3"), ("1e", "1e")])
def test_numbers_are_read_as_yaml_1_2(text, value):
    """``1e3`` and ``-2.5E-1`` are numbers (YAML 1.1 read them as strings); ``010`` is ten."""
    data = parse_yaml(f"x: {text}\n").data
    assert data == {"x": value} and type(data["x"]) is type(value)
