"""The DiaSpec lexer, parser and checker: the autopilot's spec checks; broken specs are located."""

from __future__ import annotations

import pytest

from ardrone_gcs.autopilot import SPEC_PATH
from ardrone_gcs.autopilot.diaspec import DiaSpecError, parse_file, parse_text
from ardrone_gcs.autopilot.diaspec.checker import check, check_or_raise
from ardrone_gcs.autopilot.diaspec.model import callback_name, snake
from ardrone_gcs.errors import UserFileError

GOOD = """
// a tiny fire-management system (the seed's figure 5.5, reduced)
enumeration Level { LOW, HIGH }
structure Reading { value as Float; tags as String []; }
action Ring { ring(level as Level); }
device Sensor { attribute id as String; source temperature as Float; source smoke as Boolean; }
device Alarm { action Ring; }
context Hot as Boolean { when provided temperature from Sensor always publish; }
context Fire as Level {
  when provided Hot get smoke from Sensor maybe publish;
}
controller FireController { when provided Fire do Ring on Alarm; }
"""


def errors_of(text: str) -> list[str]:
    try:
        check_or_raise(parse_text(text, "t.diaspec"))
    except DiaSpecError as exc:
        return exc.lines()
    return []


def test_the_autopilot_spec_parses_and_checks_clean():
    """autopilot.diaspec: three devices, the seed's contexts, one controller, no error, no warning."""
    spec = parse_file(SPEC_PATH)
    result = check(spec)
    assert result.errors == [] and result.warnings == []
    assert set(spec.devices) == {"FlightRoute", "Drone", "UserInterface"}
    for name in ("StatusVerifier", "DroneMonitor", "CartesianDifference", "ToPolarCoordinates",
                 "AngleDifference", "Command", "TranslationSpeed", "RotationSpeed", "CompleteCommand"):
        assert name in spec.contexts
    assert list(spec.controllers) == ["DroneController"]
    assert set(spec.device_sources("Drone")) >= {"xyz", "psi", "velXYZ", "droneMode", "battery"}


def test_a_small_spec_parses_every_construct():
    """Enumerations, structures with lists, actions with parameters, devices, contexts, controllers."""
    spec = parse_text(GOOD, "t.diaspec")
    assert check(spec).errors == []
    assert spec.enumerations["Level"].literals == ("LOW", "HIGH")
    assert spec.structures["Reading"].fields[1].type.is_list
    fire = spec.contexts["Fire"].contracts[0]
    assert (fire.input.name, fire.publish, fire.gets[0].key) == ("Hot", "maybe", ("smoke", "Sensor"))
    assert spec.controllers["FireController"].contracts[0].actions[0][0].name == "Ring"


def test_required_periodic_and_extends():
    """'when required', '<10 s>' periodic contracts, and inherited sources through extends."""
    spec = parse_text("""
device Base { source level as Integer; }
device Child extends Base { }
context Avg as Float {
  when periodic level from Child <500 ms> always publish;
  when required get level from Child;
}
context User as Boolean { when provided Avg get Avg maybe publish; }
""", "t.diaspec")
    assert check(spec).errors == []
    c = spec.contexts["Avg"].contracts[0]
    assert c.kind == "periodic" and c.period_s == pytest.approx(0.5)
    assert callback_name(c) == "on_periodic_level_from_child"


def test_syntax_error_has_file_line_and_column():
    """A missing ';' is reported at the token found, as file:line:col: message."""
    with pytest.raises(DiaSpecError) as err:
        parse_text("device D {\n  source x as Float\n}\n", "bad.diaspec")
    assert err.value.lines() == ["bad.diaspec:3:1: expected ';', found '}'"]
    assert isinstance(err.value, UserFileError)


def test_missing_input_is_located():
    """A contract on a source the device does not have: reported where the input is written."""
    text = GOOD.replace("when provided temperature from Sensor", "when provided humidity from Sensor")
    assert errors_of(text) == ["t.diaspec:8:40: Hot: device Sensor has no source 'humidity'"]


def test_cycle_is_located():
    """Two contexts activating each other: a cycle of 'when provided' contracts."""
    errors = errors_of("""device D { source s as Float; }
context A as Float { when provided s from D always publish; when provided B always publish; }
context B as Float { when provided A always publish; }
""")
    assert len(errors) == 1
    assert errors[0].startswith("t.diaspec:2:9: cycle of 'when provided' contracts: A -> B -> A")


def test_wrong_type_is_located():
    """An unknown type name and a device where a context is expected, each at its position."""
    text = GOOD.replace("value as Float", "value as Floot")
    assert errors_of(text) == ["t.diaspec:4:30: unknown type 'Floot'"]
    text = GOOD.replace("when provided Hot get", "when provided Alarm get")
    assert errors_of(text) == ["t.diaspec:10:17: Fire: 'Alarm' is a device, not a context"]


def test_kind_checks():
    """Controllers only on contexts; actions only on devices that carry them; pulls need 'when required'."""
    text = GOOD.replace("when provided Fire do Ring on Alarm", "when provided smoke from Sensor do Ring on Alarm")
    assert any("controllers are activated by contexts only" in e for e in errors_of(text))
    text = GOOD.replace("do Ring on Alarm", "do Ring on Sensor")
    assert any("device Sensor does not carry action Ring" in e for e in errors_of(text))
    text = GOOD.replace("get smoke from Sensor", "get Hot")
    assert any("needs Hot to have a 'when required' contract" in e for e in errors_of(text))


def test_duplicates_and_repeated_contracts():
    """One declaration per name; one contract per activation input."""
    text = GOOD + "\nstructure Reading { x as Float; }\n"
    assert any("'Reading' is declared twice" in e for e in errors_of(text))
    text = GOOD.replace("when provided temperature from Sensor always publish;",
                        "when provided temperature from Sensor always publish; "
                        "when provided temperature from Sensor no publish;")
    assert any("two contracts activated by temperature from Sensor" in e for e in errors_of(text))


def test_unused_parts_are_warned():
    """A source nobody uses and a context nobody consumes are warnings, not errors."""
    spec = parse_text(GOOD.replace("source smoke as Boolean;", "source smoke as Boolean; source wind as Float;")
                      + "\ncontext Lonely as Float { when provided temperature from Sensor always publish; }\n",
                      "t.diaspec")
    result = check(spec)
    assert result.errors == []
    messages = [m for _, m in result.warnings]
    assert "source wind of Sensor is not used by any component" in messages
    assert "context Lonely is not used by any component" in messages


def test_every_problem_reported_at_once():
    """Several mistakes give several lines, sorted by position."""
    text = GOOD.replace("value as Float", "value as Floot").replace("do Ring on Alarm", "do Bell on Alarm")
    errors = errors_of(text)
    assert len(errors) == 2 and errors[0].startswith("t.diaspec:4:") and errors[1].startswith("t.diaspec:12:")


def test_naming_rules():
    """Generated names are snake case of the spec's names (velXYZ -> vel_xyz)."""
    assert snake("velXYZ") == "vel_xyz" and snake("CartesianDifference") == "cartesian_difference"
    assert snake("validCD") == "valid_cd" and snake("onOff") == "on_off"


def test_include_and_comments(tmp_path):
    """'include' pulls another file (paths relative to the includer); block comments are skipped."""
    (tmp_path / "taxonomy.diaspec").write_text("device D { source s as Float; }\n")
    main = tmp_path / "app.diaspec"
    main.write_text('include "taxonomy.diaspec";\n/* a\n comment */\n'
                    "context C as Float { when provided s from D always publish; }\n")
    spec = parse_file(main)
    assert "D" in spec.devices and check(spec).errors == []
    bad = tmp_path / "bad.diaspec"
    bad.write_text('include "nothere.diaspec";\n')
    with pytest.raises(DiaSpecError) as err:
        parse_file(bad)
    assert err.value.lines()[0].startswith(f"{bad}:1:9: cannot include 'nothere.diaspec'")
