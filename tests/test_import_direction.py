"""The import direction of docs/architecture.md, checked on every module's imports (ast).

Every ``import``/``from ... import`` anywhere in a module counts (also inside functions and
``TYPE_CHECKING`` blocks); relative imports are resolved; ``from pkg import mod`` counts as an
import of ``pkg.mod`` when that is a module. The rules, by the package of the importer:

- Base modules ``errors``, ``clock``, ``threads``, ``messages``, ``yamlfile``, ``config``,
  ``resources``, ``outputs``, ``cameramodel`` may be imported by every layer, except that
  ``protocol/`` (sans-I/O) takes only ``errors`` and ``messages``.
- ``protocol/``: the standard library (no sockets, threads, processes, event loops or clocks:
  ``socket``, ``socketserver``, ``ssl``, ``select``, ``selectors``, ``asyncio``,
  ``threading``, ``multiprocessing``, ``concurrent``, ``subprocess``, ``time``), numpy, and
  ``ardrone_gcs.protocol`` itself.
- ``link/``: ``protocol``, the base modules, ``link`` itself (sockets and threads allowed).
- ``vision/``, ``position/``, ``plan/``, ``autopilot/``: each other, ``protocol`` and the
  base modules; never ``link``, ``ui``, ``runtime``, ``sim``, ``cli``, ``record``; and no
  ``socket``-family, ``threading``, ``multiprocessing``, ``concurrent`` or ``asyncio``.
- ``sim/``: ``protocol``, ``link.transport`` (only), ``vision``, ``position.camera``
  (only), ``plan``, the base modules and ``sim`` itself; never ``ui``.
- ``ui/``: ``runtime``, the base modules, ``ui`` itself and ``vision.preview`` (ASCII
  rendering of a picture, if it exists); no sockets.
- Nothing but ``cli`` and ``__main__`` imports ``cli``; nothing but ``ui`` and ``cli`` imports
  ``ui``.
- The base modules import only base modules and ``protocol`` (the drone's address, ports and
  state decoding); ``config`` also takes ``autopilot.config`` (the autopilot section's type).
- ``runtime/`` builds and runs the layers below it (``link``, ``protocol``, ``vision``,
  ``position``, ``plan``, ``autopilot``, ``sim``): never ``record``, ``ui`` or ``cli`` (the
  recorder subscribes to what the runtime publishes).
- ``record/``: ``link``, ``protocol``, ``position``, ``plan``, ``vision`` and the runtime's public
  interface (the package ``runtime`` and its ``observer``, ``snapshot``, ``events``, ``config``
  modules), never its internals, nor ``sim``, ``ui``, ``cli``.
- ``cli/`` and ``__main__``: anything (the top of the stack).
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "ardrone_gcs"
PKG = "ardrone_gcs"
BASE = {"errors", "clock", "messages", "yamlfile", "config", "resources", "outputs", "cameramodel", "threads"}
IO_MODULES = {"socket", "socketserver", "ssl", "select", "selectors", "asyncio", "threading",
              "multiprocessing", "concurrent", "subprocess"}
PROTOCOL_BANNED = IO_MODULES | {"time"}
MIDDLE = {"vision", "position", "plan", "autopilot"}
RECORD_SEES_OF_RUNTIME = {f"{PKG}.runtime", f"{PKG}.runtime.observer", f"{PKG}.runtime.snapshot",
                          f"{PKG}.runtime.events", f"{PKG}.runtime.config"}
MIDDLE_BANNED_STDLIB = {"socket", "socketserver", "ssl", "select", "selectors", "asyncio",
                        "threading", "multiprocessing", "concurrent"}


def module_name(path: Path) -> str:
    rel = path.relative_to(ROOT.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _is_module(dotted: str) -> bool:
    p = ROOT.parent.joinpath(*dotted.split("."))
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


def imports_of(source: str, importer: str, is_package: bool = False) -> list[tuple[int, str]]:
    """(line, imported module) for every import statement of a module's source."""
    tree = ast.parse(source)
    package = importer if is_package else importer.rpartition(".")[0]
    out: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.extend((node.lineno, alias.name) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.module == "__future__":
                continue
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                out.append((node.lineno, sub if sub.startswith(PKG + ".") and _is_module(sub) else target))
    return out


def layer_of(module: str) -> str:
    """'protocol', 'link', ... for ardrone_gcs.protocol.at; the module name for top-level ones."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def violation(importer: str, imported: str) -> str | None:
    """Why ``importer`` may not import ``imported``, or None when the rule allows it."""
    top = imported.split(".")[0]
    layer = layer_of(importer)
    if top != PKG:
        if layer == "protocol" and top in PROTOCOL_BANNED:
            return f"protocol/ is sans-I/O: no {top}"
        if layer == "protocol" and top not in sys.stdlib_module_names and top != "numpy":
            return f"protocol/ imports only the standard library and numpy, not {top}"
        if layer in MIDDLE and top in MIDDLE_BANNED_STDLIB:
            return f"{layer}/ must not use {top} (threads and sockets live in link/)"
        if layer == "ui" and top in IO_MODULES - {"threading", "asyncio"}:
            return f"ui/ must not use {top}"
        return None
    target = layer_of(imported)
    if target == layer:
        return None
    if target == "cli" and layer not in ("cli", "__main__"):
        return "only the command line imports cli/"
    if target == "ui" and layer not in ("ui", "cli"):
        return "only cli may import ui/"
    if layer == "protocol":
        return None if target in ("errors", "messages") else \
            f"protocol/ imports only errors and messages of the package, not {imported}"
    if layer in BASE or layer == "":
        if target in BASE or target == "" or target == "protocol":
            return None
        if layer == "config" and imported == f"{PKG}.autopilot.config":
            return None
        return f"the base module {layer or importer} imports only base modules and protocol/, " \
               f"not {imported}"
    if target in BASE or target == "":
        return None
    if layer == "runtime":
        if target in ("record", "ui", "cli"):
            return f"runtime/ never imports {target}/ (it publishes; the recorder subscribes)"
        return None
    if layer == "record":
        if target in ("link", "protocol", "position", "plan", "vision"):
            return None
        if target == "runtime":
            return None if imported in RECORD_SEES_OF_RUNTIME else \
                f"record/ uses the runtime's public interface only, not {imported}"
        return f"record/ may not import {imported}"
    if layer in ("cli", "__main__"):
        return None
    if layer == "link":
        return None if target == "protocol" else f"link/ imports only protocol/ and base modules, not {imported}"
    if layer in MIDDLE:
        return None if target in MIDDLE | {"protocol"} else \
            f"{layer}/ may not import {imported} (no link, ui, runtime, sim, cli, record)"
    if layer == "sim":
        if target in ("protocol", "vision", "plan"):
            return None
        if imported in (f"{PKG}.link", f"{PKG}.position"):
            return f"sim/ imports only {PKG}.link.transport / {PKG}.position.camera, not the package"
        if imported.startswith(f"{PKG}.link.transport") or imported.startswith(f"{PKG}.position.camera"):
            return None
        return f"sim/ may not import {imported}"
    if layer == "ui":
        if target == "runtime" or imported.startswith(f"{PKG}.vision.preview"):
            return None
        return f"ui/ talks only to runtime (and base modules), not {imported}"
    return None


def all_modules() -> list[Path]:
    return sorted(p for p in ROOT.rglob("*.py") if "__pycache__" not in p.parts)


def test_the_package_has_modules_to_check():
    """The walk finds the package (a rule over nothing would pass vacuously)."""
    names = {module_name(p) for p in all_modules()}
    assert {"ardrone_gcs.protocol.at", "ardrone_gcs.protocol.navdata", "ardrone_gcs.errors"} <= names


def test_import_direction():
    """No module imports against the direction of docs/architecture.md (every offence listed at once)."""
    problems = []
    for path in all_modules():
        importer = module_name(path)
        for line, imported in imports_of(path.read_text(encoding="utf-8"), importer,
                                         path.name == "__init__.py"):
            why = violation(importer, imported)
            if why:
                problems.append(f"{path.relative_to(ROOT.parent)}:{line}: imports {imported}: {why}")
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("importer, source, expect", [
    ("ardrone_gcs.protocol.x", "import socket", "sans-I/O"),
    ("ardrone_gcs.protocol.x", "import time", "sans-I/O"),
    ("ardrone_gcs.protocol.x", "import yaml", "standard library and numpy"),
    ("ardrone_gcs.protocol.x", "from ardrone_gcs.link import transport", "protocol/ imports only"),
    ("ardrone_gcs.protocol.x", "from ardrone_gcs import clock", "protocol/ imports only"),
    ("ardrone_gcs.link.x", "from ardrone_gcs.vision import detector", "link/ imports only"),
    ("ardrone_gcs.position.x", "import threading", "must not use threading"),
    ("ardrone_gcs.autopilot.x", "from ardrone_gcs.link.sender import X", "may not import"),
    ("ardrone_gcs.vision.x", "def f():\n    from ardrone_gcs.ui import app", "only cli may import ui"),
    ("ardrone_gcs.runtime.x", "def f():\n    from ardrone_gcs.record import recorder", "never imports record"),
    ("ardrone_gcs.runtime.x", "from ardrone_gcs.ui.app import GcsApp", "only cli may import ui"),
    ("ardrone_gcs.record.x", "from ardrone_gcs.runtime.pipeline import Pipeline", "public interface"),
    ("ardrone_gcs.record.x", "from ardrone_gcs.sim import SimDrone", "may not import"),
    ("ardrone_gcs.config", "from ardrone_gcs.runtime import Runtime", "base module"),
    ("ardrone_gcs.errors", "def f():\n    from ardrone_gcs.link import transport", "base module"),
    ("ardrone_gcs.sim.x", "from ardrone_gcs.link.sender import X", "may not import"),
    ("ardrone_gcs.sim.x", "from ardrone_gcs.position.estimator import E", "may not import"),
    ("ardrone_gcs.sim.x", "from ..autopilot import A", "may not import"),
    ("ardrone_gcs.ui.x", "from ardrone_gcs.protocol.navdata import N", "talks only to runtime"),
    ("ardrone_gcs.ui.x", "from ardrone_gcs.link import drone_link", "talks only to runtime"),
    ("ardrone_gcs.runtime.x", "from ardrone_gcs.cli import main", "only the command line"),
])
def test_rule_catches_violations(importer, source, expect):
    """Each rule fires on an offending import (so the direction test can fail)."""
    found = [violation(importer, m) for _, m in imports_of(source, importer)]
    assert any(w and expect in w for w in found), found


@pytest.mark.parametrize("importer, source", [
    ("ardrone_gcs.protocol.x", "import struct\nimport numpy as np\nfrom ardrone_gcs.errors import E"),
    ("ardrone_gcs.protocol.uvlc.x", "from . import tables\nfrom ..navdata import Navdata"),
    ("ardrone_gcs.link.x", "import socket, threading\nfrom ardrone_gcs.protocol import at"),
    ("ardrone_gcs.sim.x", "from ardrone_gcs.link.transport import MemoryTransport\n"
                          "from ardrone_gcs.position.camera import CameraPose\nimport threading"),
    ("ardrone_gcs.position.x", "from ardrone_gcs.vision.tagcode import T\nfrom ardrone_gcs import config"),
    ("ardrone_gcs.ui.x", "from ardrone_gcs.runtime import Runtime\nfrom ardrone_gcs.messages import Motion"),
    ("ardrone_gcs.record.x", "from ardrone_gcs.runtime import Runtime\n"
                             "from ardrone_gcs.runtime.observer import CycleReport"),
    ("ardrone_gcs.runtime.x", "from ardrone_gcs.sim import SimDrone\nfrom ardrone_gcs.link import lockstep"),
    ("ardrone_gcs.config", "from ardrone_gcs.autopilot.config import AutopilotConfig\n"
                           "from ardrone_gcs.protocol.wire import AT_PORT"),
    ("ardrone_gcs.cli.x", "from ardrone_gcs.record.recorder import FlightRecorder"),
])
def test_rule_allows_the_intended_imports(importer, source):
    """Allowed edges stay allowed (the rule is not simply 'refuse everything')."""
    assert [violation(importer, m) for _, m in imports_of(source, importer)] == \
        [None] * len(imports_of(source, importer))
