"""The DiaSpec runtime: deterministic dispatch, contracts enforced at run time, stubs, graph, CLI."""

from __future__ import annotations

import importlib.util
import sys
from dataclasses import dataclass

import pytest

from ardrone_gcs.autopilot import SPEC_PATH
from ardrone_gcs.autopilot.components import build
from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.diaspec import ContractError, DiaSpecError, parse_file, parse_text
from ardrone_gcs.autopilot.diaspec.checker import check_implementation
from ardrone_gcs.autopilot.diaspec.graph import dot_graph, text_graph
from ardrone_gcs.autopilot.diaspec.runtime import Application, Context, Controller, Device
from ardrone_gcs.autopilot.diaspec.stubs import generate, write_stubs
from ardrone_gcs.cli import main

SPEC = """
structure Pair { a as Float; b as Float; }
action Show { show(text as String); }
device Sensor { source x as Float; source y as Float; source secret as Float; }
device Screen { action Show; }
context Double as Float { when provided x from Sensor get y from Sensor always publish; }
context Both as Pair { when provided Double maybe publish; when provided x from Sensor no publish; }
context Last as Float { when required get y from Sensor; }
controller Printer { when provided Both get Last do Show on Screen; }
"""


@dataclass(frozen=True)
class Pair:
    a: float
    b: float


class SensorDev(Device):
    spec_name = "Sensor"


class ScreenDev(Device):
    spec_name = "Screen"

    def __init__(self) -> None:
        super().__init__()
        self.shown: list[str] = []

    def show(self, text: str) -> None:
        self.shown.append(text)


class DoubleCtx(Context):
    spec_name = "Double"

    def __init__(self, log: list[str]) -> None:
        self.log = log

    def on_x_from_sensor(self, x, discover):
        self.log.append("Double")
        return 2.0 * x + 0.0 * discover.source("y", "Sensor")


class BothCtx(Context):
    spec_name = "Both"

    def __init__(self, log: list[str]) -> None:
        self.log = log
        self.x = None

    def on_x_from_sensor(self, x, discover):
        self.log.append("Both.x")
        self.x = x

    def on_double(self, d, discover):
        self.log.append("Both.double")
        return Pair(self.x, d) if self.x is not None else None


class LastCtx(Context):
    spec_name = "Last"

    def get_value(self, discover):
        return discover.source("y", "Sensor")


class PrinterCtl(Controller):
    spec_name = "Printer"

    def on_both(self, pair, discover):
        discover.action("Show", "Screen").show(f"{pair.a} {pair.b} {discover.context('Last')} "
                                               f"t={discover.now}")


def app(log=None, **replace):
    log = [] if log is None else log
    sensor, screen = SensorDev(), ScreenDev()
    comps = {"Double": DoubleCtx(log), "Both": BothCtx(log), "Last": LastCtx(), "Printer": PrinterCtl()}
    comps.update(replace)
    return Application(parse_text(SPEC, "t.diaspec"), [sensor, screen], list(comps.values())), sensor, screen


def test_dispatch_is_deterministic_and_by_rank():
    """Device values first, then contexts by rank; subscribers in declaration order; time passed on."""
    log: list[str] = []
    a, sensor, screen = app(log)
    with a.cycle(7.5):
        sensor.publish("y", 3.0)
        sensor.publish("x", 2.0)
    assert log == ["Double", "Both.x", "Both.double"]
    assert screen.shown == ["2.0 4.0 3.0 t=7.5"]


def test_undeclared_source_is_refused():
    """A component reading a source its contract does not 'get' gets a ContractError."""
    class Nosy(DoubleCtx):
        def on_x_from_sensor(self, x, discover):
            return discover.source("secret", "Sensor")
    a, sensor, _ = app(Double=Nosy([]))
    sensor.publish("secret", 1.0)
    sensor.publish("y", 1.0)
    with pytest.raises(ContractError, match="does not declare 'get secret from Sensor'"):
        sensor.publish("x", 1.0)


def test_undeclared_action_and_context_are_refused():
    """A controller may call only its 'do' actions; a context may call none."""
    class Actor(DoubleCtx):
        def on_x_from_sensor(self, x, discover):
            discover.action("Show", "Screen").show("no")
    a, sensor, _ = app(Double=Actor([]))
    sensor.publish("y", 1.0)
    with pytest.raises(ContractError, match="does not declare 'do Show on Screen'"):
        sensor.publish("x", 1.0)


def test_publication_modes_enforced():
    """'always publish' returning None, and 'no publish' returning a value, are errors."""
    class Silent(DoubleCtx):
        def on_x_from_sensor(self, x, discover):
            return None
    a, sensor, _ = app(Double=Silent([]))
    with pytest.raises(ContractError, match="always publish"):
        sensor.publish("x", 1.0)

    class Chatty(BothCtx):
        def on_x_from_sensor(self, x, discover):
            return Pair(1.0, 2.0)
    a, sensor, _ = app(Both=Chatty([]))
    sensor.publish("y", 1.0)
    with pytest.raises(ContractError, match="publishes nothing"):
        sensor.publish("x", 1.0)


def test_published_values_are_type_checked():
    """A value that does not match the declared type (here a str for Float) is refused."""
    a, sensor, _ = app()
    with pytest.raises(ContractError, match="expected Float"):
        sensor.publish("x", "one")
    with pytest.raises(ContractError, match="has no source"):
        sensor.publish("z", 1.0)

    class WrongShape(BothCtx):
        def on_double(self, d, discover):
            return {"a": 1.0}
    a, sensor, _ = app(Both=WrongShape([]))
    sensor.publish("y", 1.0)
    with pytest.raises(ContractError, match="lacks field a"):
        sensor.publish("x", 1.0)


def test_every_value_of_a_structure_is_checked():
    """A class that passed once is still checked field by field at each value (the compiled
    check's path for known classes), with the field's name in the message."""
    values = [Pair(1.0, 2.0), Pair(1.0, "two"), Pair(3, 4.0), Pair(None, 1.0)]

    class Replay(BothCtx):
        def on_double(self, d, discover):
            return values.pop(0)
    a, sensor, _ = app(Both=Replay([]))
    sensor.publish("y", 1.0)
    sensor.publish("x", 1.0)                          # Pair(1.0, 2.0): passes, class learnt
    with pytest.raises(ContractError, match=r"Both\.b: expected Float, got str 'two'"):
        sensor.publish("x", 1.0)
    sensor.publish("x", 1.0)                          # an int is a Float
    with pytest.raises(ContractError, match=r"Both\.a: expected Float, got NoneType"):
        sensor.publish("x", 1.0)


def test_missing_implementation_is_found_at_start():
    """An implementation without a contract's callback is refused when the application is built."""
    class Lazy(Context):
        spec_name = "Double"
    with pytest.raises(DiaSpecError, match="lacks on_x_from_sensor"):
        app(Double=Lazy())


def test_unused_inputs_are_reported_after_a_run():
    """A declared 'get' that no activation read is listed by unused_inputs()."""
    class Forgetful(DoubleCtx):
        def on_x_from_sensor(self, x, discover):
            return 2.0 * x
    a, sensor, _ = app(Double=Forgetful([]))
    sensor.publish("y", 1.0)
    sensor.publish("x", 1.0)
    unused = a.unused_inputs()
    assert len(unused) == 1 and "Double never read 'get y from Sensor'" in unused[0]


def test_autopilot_components_match_the_spec():
    """Every component of autopilot.diaspec is implemented, callback for callback."""
    devices, comps = build(AutopilotConfig())
    impls = {d.spec_name: d for d in devices} | {c.spec_name: c for c in comps}
    assert check_implementation(parse_file(SPEC_PATH), impls).errors == []


def test_stubs_are_importable_abstract_classes(tmp_path):
    """--stubs writes one module: enums, dataclasses, an abstract class per component."""
    path = write_stubs(parse_file(SPEC_PATH), tmp_path)
    spec = importlib.util.spec_from_file_location("framework", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules["framework"] = mod
    spec.loader.exec_module(mod)
    assert mod.NavigationState.NORMAL_ROTATION.value == "NORMAL_ROTATION"
    assert mod.Position().x == 0.0 and mod.Differences().to_current.dx == 0.0
    with pytest.raises(TypeError):
        mod.AbstractCartesianDifference()                  # abstract: must be subclassed
    names = set(mod.AbstractCommand.__abstractmethods__)
    assert names == {"on_drone_monitor", "on_angle_difference"}
    assert set(mod.AbstractDrone.__abstractmethods__) == {"move", "hover", "take_off", "land"}
    assert "Reaches: discover.source('velXYZ', 'Drone')" in generate(parse_file(SPEC_PATH))


def test_graph_text_and_dot():
    """The text graph lists sources with their users; DOT has push, pull and action edges."""
    spec = parse_text(SPEC, "t.diaspec")
    text = text_graph(spec)
    assert "source x as Float  -> Both, Double" in text and "source secret as Float  -> (unused)" in text
    dot = dot_graph(spec)
    assert dot.startswith("digraph DiaSpec {") and '"Sensor" -> "Double" [label="x"];' in dot
    assert '"Last" -> "Printer" [style=dashed];' in dot
    assert '"Printer" -> "Screen" [style=bold, label="Show"];' in dot


def test_cli_check_passes(capsys):
    """`ardrone-gcs diaspec --check` passes on the shipped spec and its implementations."""
    assert main(["diaspec", "--check"]) == 0
    out = capsys.readouterr().out
    assert "and its implementations: ok: 3 devices" in out


def test_cli_reports_a_broken_spec_with_its_location(tmp_path, capsys):
    """A broken spec file: exit 1 and file:line:col: message on stderr."""
    bad = tmp_path / "bad.diaspec"
    bad.write_text("device D { source s as Float; }\ncontext C as Nope { when provided s from D always publish; }\n")
    assert main(["diaspec", "--spec", str(bad), "--check"]) == 1
    err = capsys.readouterr().err
    assert f"{bad}:2:14: unknown type 'Nope'" in err


def test_cli_graph_dot_and_stubs(tmp_path, capsys):
    """--graph --dot prints DOT; --stubs DIR writes the framework module."""
    assert main(["diaspec", "--graph", "--dot"]) == 0
    assert capsys.readouterr().out.startswith("digraph DiaSpec {")
    assert main(["diaspec", "--stubs", str(tmp_path)]) == 0
    assert (tmp_path / "autopilot_framework.py").is_file()
