"""Static checks of a Spec: names resolve, kinds match, contracts are unique, no cycles, no waste."""

from __future__ import annotations

import inspect
from dataclasses import dataclass, field

from ardrone_gcs.autopilot.diaspec.model import (
    PRIMITIVES, Contract, DiaSpecError, Input, Loc, Spec, TypeRef, callback_name, snake,
)


@dataclass
class CheckResult:
    """Errors make the spec unusable; warnings (unused parts) are reported but allowed."""

    errors: list[tuple[Loc, str]] = field(default_factory=list)
    warnings: list[tuple[Loc, str]] = field(default_factory=list)

    def raise_errors(self) -> None:
        if self.errors:
            raise DiaSpecError(sorted(self.errors, key=lambda e: (e[0].path, e[0].line, e[0].col)))


def check(spec: Spec) -> CheckResult:
    """Every check of docs/diaspec.md section 3.4 that needs no implementation."""
    r = CheckResult(errors=list(spec.duplicates))
    _check_types(spec, r)
    _check_devices(spec, r)
    for ctx in spec.contexts.values():
        _check_context(spec, ctx.name, ctx.contracts, r)
    for ctl in spec.controllers.values():
        _check_controller(spec, ctl.name, ctl.contracts, r)
    _check_cycles(spec, r)
    _check_usage(spec, r)
    return r


def check_or_raise(spec: Spec) -> list[tuple[Loc, str]]:
    """Raise DiaSpecError with every error; return the warnings."""
    result = check(spec)
    result.raise_errors()
    return result.warnings


def _type(spec: Spec, t: TypeRef, r: CheckResult) -> None:
    if t.name not in PRIMITIVES and t.name not in spec.structures and t.name not in spec.enumerations:
        r.errors.append((t.loc, f"unknown type {t.name!r}"))


def _check_types(spec: Spec, r: CheckResult) -> None:
    for s in spec.structures.values():
        seen: set[str] = set()
        for f in s.fields:
            if f.name in seen:
                r.errors.append((f.loc, f"field {f.name!r} appears twice in structure {s.name}"))
            seen.add(f.name)
            _type(spec, f.type, r)
    for e in spec.enumerations.values():
        if len(set(e.literals)) != len(e.literals):
            r.errors.append((e.loc, f"enumeration {e.name} repeats a literal"))
    for a in spec.actions.values():
        for m in a.methods:
            for p in m.params:
                _type(spec, p.type, r)
    for c in spec.contexts.values():
        _type(spec, c.type, r)


def _check_devices(spec: Spec, r: CheckResult) -> None:
    for d in spec.devices.values():
        for p in d.parents:
            if p.name not in spec.devices:
                r.errors.append((p.loc, f"{d.name} extends {p.name!r}, which is not a device"))
        if _inherits(spec, d.name, d.name, set()):
            r.errors.append((d.loc, f"device {d.name} inherits from itself"))
        for a in d.attributes:
            _type(spec, a.type, r)
        for s in d.sources:
            _type(spec, s.type, r)
            for i in s.index:
                _type(spec, i.type, r)
        for act in d.actions:
            if act.name not in spec.actions:
                r.errors.append((act.loc, f"device {d.name} carries {act.name!r}, which is not an action"))


def _inherits(spec: Spec, start: str, target: str, seen: set[str]) -> bool:
    decl = spec.devices.get(start)
    if decl is None or start in seen:
        return False
    seen.add(start)
    return any(p.name == target or _inherits(spec, p.name, target, seen) for p in decl.parents)


def _resolve(spec: Spec, owner: str, inp: Input, r: CheckResult, pulled: bool) -> None:
    if inp.device is not None:
        if inp.device not in spec.devices:
            kind = spec.kind_of(inp.device)
            what = f"a {kind}" if kind else "not declared"
            r.errors.append((inp.loc, f"{owner}: {inp.device!r} is {what}, not a device"))
        elif inp.name not in spec.device_sources(inp.device):
            r.errors.append((inp.loc, f"{owner}: device {inp.device} has no source {inp.name!r}"))
        return
    if inp.name not in spec.contexts:
        kind = spec.kind_of(inp.name)
        what = f"a {kind}" if kind else "not declared"
        r.errors.append((inp.loc, f"{owner}: {inp.name!r} is {what}, not a context"))
        return
    if inp.name == owner:
        r.errors.append((inp.loc, f"{owner} cannot take its own value as an input"))
    if pulled and not any(c.kind == "required" for c in spec.contexts[inp.name].contracts):
        r.errors.append((inp.loc, f"{owner}: 'get {inp.name}' needs {inp.name} to have a "
                                  "'when required' contract"))


def _check_context(spec: Spec, name: str, contracts: tuple[Contract, ...], r: CheckResult) -> None:
    seen: set[tuple[str, str | None]] = set()
    required = 0
    for c in contracts:
        if c.kind == "required":
            required += 1
            if required > 1:
                r.errors.append((c.loc, f"{name} has more than one 'when required' contract"))
        else:
            assert c.input is not None
            _resolve(spec, name, c.input, r, pulled=False)
            if c.input.key in seen:
                r.errors.append((c.input.loc, f"{name} has two contracts activated by {c.input}"))
            seen.add(c.input.key)
        for g in c.gets:
            _resolve(spec, name, g, r, pulled=True)


def _check_controller(spec: Spec, name: str, contracts: tuple[Contract, ...], r: CheckResult) -> None:
    seen: set[tuple[str, str | None]] = set()
    for c in contracts:
        assert c.input is not None
        if c.input.device is not None:
            r.errors.append((c.input.loc, f"controller {name} is activated by a device source "
                                          f"({c.input}); controllers are activated by contexts only"))
        else:
            _resolve(spec, name, c.input, r, pulled=False)
        if c.input.key in seen:
            r.errors.append((c.input.loc, f"{name} has two contracts activated by {c.input}"))
        seen.add(c.input.key)
        for g in c.gets:
            _resolve(spec, name, g, r, pulled=True)
        for action, device in c.actions:
            if action.name not in spec.actions:
                r.errors.append((action.loc, f"{name}: {action.name!r} is not an action"))
            elif device.name not in spec.devices:
                r.errors.append((device.loc, f"{name}: {device.name!r} is not a device"))
            elif action.name not in spec.device_actions(device.name):
                r.errors.append((action.loc, f"{name}: device {device.name} does not carry "
                                             f"action {action.name}"))


def provided_edges(spec: Spec) -> dict[str, list[str]]:
    """Context -> the contexts and controllers it activates (``when provided`` edges)."""
    edges: dict[str, list[str]] = {n: [] for n in list(spec.contexts) + list(spec.controllers)}
    for decl in list(spec.contexts.values()) + list(spec.controllers.values()):
        for c in decl.contracts:
            if c.input is not None and c.input.device is None and c.input.name in edges:
                edges[c.input.name].append(decl.name)
    return edges


def _check_cycles(spec: Spec, r: CheckResult) -> None:
    edges = provided_edges(spec)
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> None:
        state[n] = 1
        stack.append(n)
        for m in edges.get(n, []):
            if state.get(m) == 1:
                cycle = stack[stack.index(m):] + [m]
                r.errors.append((spec.contexts[m].loc, "cycle of 'when provided' contracts: "
                                 + " -> ".join(cycle)))
            elif m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in spec.contexts:
        if n not in state:
            visit(n)


def _check_usage(spec: Spec, r: CheckResult) -> None:
    used_sources: set[tuple[str, str | None]] = set()
    used_contexts: set[str] = set()
    for decl in list(spec.contexts.values()) + list(spec.controllers.values()):
        for c in decl.contracts:
            for inp in ((c.input,) if c.input else ()) + c.gets:
                if inp.device:
                    used_sources.add(inp.key)
                else:
                    used_contexts.add(inp.name)
    for ctx in spec.contexts.values():
        if ctx.name not in used_contexts:
            r.warnings.append((ctx.loc, f"context {ctx.name} is not used by any component"))
    for d in spec.devices.values():
        for s in d.sources:
            if (s.name, d.name) not in used_sources:
                r.warnings.append((s.loc, f"source {s.name} of {d.name} is not used by any component"))
    for ctl in spec.controllers.values():
        for c in ctl.contracts:
            waited = spec.contexts.get(c.input.name) if c.input else None
            if waited and not any(k.publish in ("always", "maybe") for k in waited.contracts):
                r.warnings.append((c.loc, f"{ctl.name} waits for {waited.name}, which never publishes"))


def check_implementation(spec: Spec, impls: dict[str, object]) -> CheckResult:
    """Check implementation classes (or objects) against the spec: one callback per contract."""
    r = CheckResult()
    for decl in list(spec.contexts.values()) + list(spec.controllers.values()):
        impl = impls.get(decl.name)
        if impl is None:
            r.errors.append((decl.loc, f"{decl.name} has no implementation"))
            continue
        expected = {callback_name(c): c for c in decl.contracts}
        for method, c in expected.items():
            fn = getattr(impl, method, None)
            if not callable(fn):
                r.errors.append((c.loc, f"{type_name(impl)} lacks {method}() for this contract"))
                continue
            n_args = 1 if c.kind == "required" else 2
            if _arity(fn) not in (n_args, None):
                r.errors.append((c.loc, f"{type_name(impl)}.{method} must take {n_args} argument(s)"))
        for attr in dir(impl):
            if (attr.startswith("on_") or attr == "get_value") and attr not in expected:
                r.errors.append((decl.loc, f"{type_name(impl)}.{attr} matches no contract of "
                                           f"{decl.name}"))
    for dev in spec.devices.values():
        impl = impls.get(dev.name)
        if impl is None:
            r.errors.append((dev.loc, f"device {dev.name} has no implementation"))
            continue
        for a in spec.device_actions(dev.name):
            for m in spec.actions[a].methods if a in spec.actions else ():
                if not callable(getattr(impl, snake(m.name), None)):
                    r.errors.append((m.loc, f"{type_name(impl)} lacks {snake(m.name)}() of action {a}"))
    return r


def type_name(impl: object) -> str:
    return impl.__name__ if isinstance(impl, type) else type(impl).__name__


def _arity(fn: object) -> int | None:
    try:
        params = list(inspect.signature(fn).parameters.values())  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    if params and params[0].name == "self":
        params = params[1:]
    if any(p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD) for p in params):
        return None
    return len(params)
