"""The shared base: error tree, clocks, YAML with line numbers, and the command-line registry."""

from __future__ import annotations

import importlib.util
import time

import pytest

from ardrone_gcs import __version__, errors
from ardrone_gcs.cli import SUBCOMMANDS, build_parser, main
from ardrone_gcs.clock import ManualClock, MonotonicClock
from ardrone_gcs.yamlfile import load_yaml, parse_yaml


def test_error_tree_says_whose_fault():
    """Protocol errors (navdata, AT, video) share ProtocolError; every error is an ArdroneError."""
    for cls in (errors.NavdataError, errors.ATError, errors.VideoError):
        assert issubclass(cls, errors.ProtocolError)
    for cls in (errors.InternalError, errors.UserFileError, errors.ProtocolError, errors.LinkError):
        assert issubclass(cls, errors.ArdroneError)
    assert not issubclass(errors.UserFileError, errors.ProtocolError)


def test_user_file_error_lines():
    """UserFileError lists each problem as path:line: message (path: message without a line)."""
    e = errors.UserFileError("plan.yaml", [(3, "bad x"), (None, "no waypoints")])
    assert e.lines() == ["plan.yaml:3: bad x", "plan.yaml: no waypoints"]
    assert str(e) == "plan.yaml:3: bad x\nplan.yaml: no waypoints"
    assert errors.UserFileError.single("t.yaml", 7, "dup").lines() == ["t.yaml:7: dup"]
    assert errors.UserFileError("f", []).lines() == ["f: invalid file"]


def test_manual_clock_moves_only_forward():
    """ManualClock advances and jumps forward, sleep_until jumps, and going back is refused."""
    c = ManualClock(10.0)
    assert c.now() == 10.0
    assert c.advance(0.5) == 10.5
    c.set(12.0)
    c.sleep_until(13.0)
    assert c.now() == 13.0
    c.sleep_until(1.0)                      # a deadline in the past does not move time
    assert c.now() == 13.0
    with pytest.raises(ValueError):
        c.advance(-1)
    with pytest.raises(ValueError):
        c.set(5.0)


def test_monotonic_clock():
    """MonotonicClock never goes back and sleep_until waits at least until the deadline."""
    c = MonotonicClock()
    t0 = c.now()
    c.sleep_until(t0 + 0.01)
    assert c.now() >= t0 + 0.01
    c.sleep_until(t0)                       # past deadline: returns at once
    assert abs(c.now() - time.monotonic()) < 1.0


def test_yaml_lines_of_keys_and_items():
    """load_yaml records the 1-based line of each key and list item, and of the nearest parent."""
    doc = parse_yaml("name: a\nwaypoints:\n  - {x: 1, y: 2}\n  - x: 3\n    y: 4\n", "p.yaml")
    assert doc.data == {"name": "a", "waypoints": [{"x": 1, "y": 2}, {"x": 3, "y": 4}]}
    assert doc.line("name") == 1
    assert doc.line("waypoints") == 2
    assert doc.line("waypoints", 0) == 3
    assert doc.line("waypoints", 1, "y") == 5
    assert doc.line("waypoints", 1, "nope") == 4       # falls back to the parent
    assert parse_yaml("", "e.yaml").data is None


def test_yaml_errors_are_located(tmp_path):
    """A syntax error names its line; a missing file is a UserFileError naming it, a non-UTF-8
    one names the line of the first bad byte."""
    with pytest.raises(errors.UserFileError) as info:
        parse_yaml("a: 1\nb: [1, 2\nc: 3\n", "bad.yaml")
    assert info.value.path == "bad.yaml" and info.value.problems[0][0] is not None
    assert "syntax error" in str(info.value)
    with pytest.raises(errors.UserFileError, match="file not found"):
        load_yaml(tmp_path / "none.yaml")
    (tmp_path / "latin.yaml").write_bytes(b"a: \xff\xfe\n")
    with pytest.raises(errors.UserFileError, match=r"latin.yaml:1: not UTF-8 text: byte 0xff"):
        load_yaml(tmp_path / "latin.yaml")


def test_cli_offers_exactly_the_subcommands_that_exist():
    """The parser lists a subcommand only when its module exists, and each has HELP/add_arguments/run."""
    _, modules = build_parser()
    for name, module_name in SUBCOMMANDS.items():
        exists = importlib.util.find_spec(f"ardrone_gcs.cli.{module_name}") is not None
        assert (name in modules) == exists, name
    for module in modules.values():
        assert isinstance(module.HELP, str) and callable(module.add_arguments) and callable(module.run)
    assert "inspect" in modules


def test_cli_version_and_bad_arguments(capsys):
    """--version prints the version; an unknown subcommand is an argparse error (exit 2)."""
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0 and __version__ in capsys.readouterr().out
    with pytest.raises(SystemExit) as info:
        main(["no-such-command"])
    assert info.value.code == 2


def test_cli_reports_user_file_errors_as_path_line(capsys, tmp_path, monkeypatch):
    """A UserFileError from a subcommand is printed as path:line lines on stderr, exit 1."""
    from ardrone_gcs.cli import inspect_navdata

    def boom(args):
        raise errors.UserFileError("x.yaml", [(2, "bad"), (5, "worse")])

    monkeypatch.setattr(inspect_navdata, "run", boom)
    assert main(["inspect", "navdata", str(tmp_path / "f")]) == 1
    assert capsys.readouterr().err.splitlines() == ["x.yaml:2: bad", "x.yaml:5: worse"]
