"""Every runtime path a user can reach (the TUI, fly, replay) is flown against a separate drone
process, not only with ``--sim``: a refactor once broke ``--drone`` and 714 green tests, all
flying the in-process simulator, did not notice.

A test counts for a path when it is marked ``@pytest.mark.field("PATH")`` and takes the
``field_drone`` fixture (whose teardown fails unless the drone process received AT commands).
"""

from __future__ import annotations

import ast
from pathlib import Path

from field.conftest import FIELD_PATHS

TESTS = Path(__file__).resolve().parents[1]


def field_tests() -> dict[str, list[str]]:
    """path -> the tests under tests/ marked for it that take ``field_drone``."""
    found: dict[str, list[str]] = {p: [] for p in FIELD_PATHS}
    for source in sorted(TESTS.rglob("test_*.py")):
        tree = ast.parse(source.read_text(encoding="utf-8"), str(source))
        for node in ast.walk(tree):
            if not isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            args = {a.arg for a in node.args.args}
            for deco in node.decorator_list:
                if (isinstance(deco, ast.Call) and ast.unparse(deco.func) == "pytest.mark.field"
                        and deco.args and isinstance(deco.args[0], ast.Constant)):
                    path = deco.args[0].value
                    assert path in found, f"{source.name}::{node.name}: unknown path {path!r}"
                    assert "field_drone" in args, \
                        f"{source.name}::{node.name} is marked field({path!r}) without field_drone"
                    found[path].append(f"{source.relative_to(TESTS)}::{node.name}")
    return found


def test_every_runtime_path_is_flown_against_a_separate_drone_process():
    found = field_tests()
    missing = [path for path, tests in found.items() if not tests]
    assert not missing, f"runtime paths only ever exercised with --sim: {missing}"


def test_the_check_sees_a_path_that_lost_its_field_test(tmp_path, monkeypatch):
    """The check can fail: with the field tests of 'replay' gone, it names that path."""
    import field.test_field_coverage as me

    for source in TESTS.rglob("test_*.py"):
        dest = tmp_path / source.relative_to(TESTS)
        dest.parent.mkdir(parents=True, exist_ok=True)
        text = source.read_text(encoding="utf-8")
        dest.write_text(text.replace('@pytest.mark.field("replay")', ""), encoding="utf-8")
    monkeypatch.setattr(me, "TESTS", tmp_path)
    found = me.field_tests()
    assert found["replay"] == [] and found["fly"] and found["tui"]
