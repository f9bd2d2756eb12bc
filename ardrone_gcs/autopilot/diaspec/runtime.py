"""The DiaSpec runtime: wires implementations to a checked Spec and dispatches published values.

Devices publish sources (``Device.publish``); each publication activates the subscribed
contracts, whose callbacks get the value and a ``Discover`` object that reaches only what the
contract's ``get`` and ``do`` clauses name. Dispatch is synchronous and deterministic: pending
publications are processed by the publisher's rank in the ``when provided`` graph (devices 0,
a context one more than its deepest input), then in publication order; subscribers of one
value run in declaration order. Time is an argument: ``Application.cycle(now)``.
"""

from __future__ import annotations

import dataclasses
import enum
import heapq
import keyword
from typing import Any, Callable, ClassVar

from ardrone_gcs.autopilot.diaspec.checker import check, check_implementation, provided_edges
from ardrone_gcs.autopilot.diaspec.model import (
    Contract, ContractError, Input, Spec, callback_name, snake,
)


class Device:
    """Base of a device implementation; ``spec_name`` names its ``device`` declaration."""

    spec_name: ClassVar[str] = ""

    def __init__(self) -> None:
        self._app: Application | None = None
        self._values: dict[str, Any] = {}

    def publish(self, source: str, value: Any) -> None:
        """Push a value of one of this device's sources to its subscribers."""
        if self._app is None:
            raise ContractError(f"{self.spec_name} is not attached to an application")
        self._app.publish_source(self, source, value)

    def get(self, source: str) -> Any:
        """Answer a pull of ``source`` (default: the last published value)."""
        if source not in self._values:
            raise ContractError(f"{self.spec_name}.{source} was pulled before any value was published")
        return self._values[source]


class Component:
    """Base of contexts and controllers; ``spec_name`` names the declaration it implements."""

    spec_name: ClassVar[str] = ""
    last_value: Any = None


class Context(Component):
    """A context: callbacks ``on_<input>`` return the value to publish (or None)."""


class Controller(Component):
    """A controller: callbacks ``on_<context>`` act on devices through ``discover.action``."""


class ActionProxy:
    """The methods of one action interface on one device, and nothing else."""

    def __init__(self, device: Device, methods: set[str], label: str) -> None:
        self._device = device
        self._methods = methods
        self._label = label

    def __getattr__(self, name: str) -> Any:
        if name.startswith("_") or name not in self._methods:
            raise ContractError(f"{self._label} has no method {name!r}")
        return getattr(self._device, name)


class Discover:
    """What one activation may reach: the inputs of its ``get`` clause and its ``do`` actions
    (valid during the activation: the dispatch hands the same one to each activation of a
    contract, with its ``now``)."""

    __slots__ = ("_app", "_owner", "_contract", "_wiring", "now")

    def __init__(self, app: "Application", owner: Component, contract: Contract, now: float,
                 wiring: "_Wiring | None" = None) -> None:
        self._app = app
        self._owner = owner
        self._contract = contract
        self._wiring = app._wiring(owner, contract) if wiring is None else wiring
        self.now = now

    def _allowed(self, key: tuple[str, str | None]) -> Input:
        read = self._wiring.gets.get(key)
        if read is None:
            what = f"{key[0]} from {key[1]}" if key[1] else key[0]
            raise ContractError(f"{self._owner.spec_name}: the contract at {self._contract.loc} "
                                f"does not declare 'get {what}'")
        self._app.reads.add(read[1])
        return read[0]

    def source(self, source: str, device: str) -> Any:
        """The current value of a device source named in the contract's ``get``."""
        hit = self._wiring.sources.get((source, device))
        if hit is None:                 # not declared (raises), or a device with its own get
            self._allowed((source, device))
            return self._app.device(device).get(source)
        values, mark = hit              # Device.get's own lookup, without the two calls
        self._app.reads.add(mark)
        try:
            return values[source]
        except KeyError:
            raise ContractError(f"{device}.{source} was pulled before any value was "
                                "published") from None

    def context(self, name: str) -> Any:
        """Pull a context named in the contract's ``get`` (its ``when required`` contract)."""
        self._allowed((name, None))
        return self._app.pull(name, self.now)

    def action(self, action: str, device: str) -> ActionProxy:
        """The device's action interface, when the contract's ``do`` names it."""
        proxy = self._wiring.actions.get((action, device))
        if proxy is None:
            raise ContractError(f"{self._owner.spec_name}: the contract at {self._contract.loc} "
                                f"does not declare 'do {action} on {device}'")
        return proxy


class _Cycle:
    """``with app.cycle(now):`` (a plain class: the autopilot enters two per navdata)."""

    __slots__ = ("_app",)

    def __init__(self, app: "Application") -> None:
        self._app = app

    def __enter__(self) -> None:
        self._app._depth += 1

    def __exit__(self, *exc: object) -> None:
        app = self._app
        app._depth -= 1
        if app._depth == 0 and exc[0] is None:
            app._drain()


@dataclasses.dataclass(frozen=True)
class _Wiring:
    """One contract of one component as the dispatch uses it, resolved once at start: the
    callback, what its result does, the ``get`` inputs it may read (each with its key in
    ``Application.reads``) and the action proxies of its ``do`` clause."""

    callback: Callable[..., Any]
    name: str                                   # the callback's name, for messages
    publishes: bool                             # a context contract that may publish
    always: bool                                # ... and must
    check: "_Checker | None"                    # the published value's type check
    rank: int
    out: tuple[str, None]                       # the key its publication goes out under
    gets: dict[tuple[str, str | None], tuple[Input, tuple[str, int, tuple[str, str | None]]]]
    actions: dict[tuple[str, str], ActionProxy]
    #: the ``get`` sources of devices that answer a pull with their last value (``Device.get``
    #: not overridden): that device's values and the input's key in ``Application.reads``
    sources: dict[tuple[str, str], tuple[dict[str, Any], tuple[str, int, tuple[str, str | None]]]]


class Application:
    """A checked spec with its implementations, ready to dispatch."""

    def __init__(self, spec: Spec, devices: list[Device], components: list[Component]) -> None:
        result = check(spec)
        impls: dict[str, object] = {d.spec_name: d for d in devices}
        impls.update({c.spec_name: c for c in components})
        more = check_implementation(spec, impls)
        result.errors.extend(more.errors)
        result.raise_errors()
        self.spec = spec
        self.warnings = result.warnings
        self._devices = {d.spec_name: d for d in devices}
        self._components = {c.spec_name: c for c in components}
        for d in devices:
            d._app = self
        self.rank = _ranks(spec)
        # resolved once: each device's sources with their type checks, each contract's wiring
        self._sources: dict[str, dict[str, _Checker]] = {
            name: {src: _checker(spec, t.type.name, t.type.is_list)
                   for src, t in spec.device_sources(name).items()}
            for name in self._devices}
        self._wirings: dict[tuple[int, int], _Wiring] = {}
        self._required: dict[str, tuple[Component, Discover, _Checker]] = {}
        #: per published key, its subscribers in declaration order, each with the ``Discover``
        #: its activations get (one per contract, its ``now`` set at each activation)
        self._subs: dict[tuple[str, str | None],
                         list[tuple[Component, Contract, _Wiring, Discover]]] = {}
        for decl in list(spec.contexts.values()) + list(spec.controllers.values()):
            component = self._components[decl.name]
            for c in decl.contracts:
                wiring = self._wiring(component, c)
                if c.input is not None:
                    self._subs.setdefault(c.input.key, []).append(
                        (component, c, wiring, Discover(self, component, c, 0.0, wiring)))
        self.reads: set[tuple[str, int, tuple[str, str | None]]] = set()
        self._queue: list[tuple[int, int, tuple[str, str | None], Any]] = []
        self._seq = 0
        self._depth = 0
        self._now = 0.0
        self._due: dict[int, float] = {}
        self.activations = 0

    def device(self, name: str) -> Device:
        return self._devices[name]

    def _wiring(self, component: Component, contract: Contract) -> _Wiring:
        """The contract's resolved wiring (built on first use: a test's Discover may name a
        component and contract pair the dispatch never activates)."""
        key = (id(component), id(contract))
        wiring = self._wirings.get(key)
        if wiring is None:
            wiring = self._wirings[key] = self._resolve(component, contract)
        return wiring

    def _resolve(self, component: Component, contract: Contract) -> _Wiring:
        name = callback_name(contract)
        context = self.spec.contexts.get(component.spec_name)
        publishes = not (isinstance(component, Controller) or contract.publish == "no") \
            and context is not None
        actions: dict[tuple[str, str], ActionProxy] = {}
        for a, d in contract.actions:
            methods = {snake(m.name) for m in self.spec.actions[a.name].methods}
            actions[(a.name, d.name)] = ActionProxy(self._devices[d.name], methods,
                                                     f"{a.name} on {d.name}")
        gets = {g.key: (g, (component.spec_name, id(contract), g.key)) for g in contract.gets}
        sources: dict[tuple[str, str], tuple[dict[str, Any], tuple[str, int,
                                                                    tuple[str, str | None]]]] = {}
        for (src, dev), (_, mark) in gets.items():
            device = self._devices.get(dev) if dev is not None else None
            if dev is not None and device is not None and type(device).get is Device.get:
                sources[(src, dev)] = (device._values, mark)
        return _Wiring(
            callback=getattr(component, name, None) or _missing(component, name), name=name,
            publishes=publishes, always=contract.publish == "always",
            check=_checker(self.spec, context.type.name, context.type.is_list)
            if publishes and context is not None else None,
            rank=self.rank.get(component.spec_name, 0), out=(component.spec_name, None),
            gets=gets, actions=actions, sources=sources)

    def cycle(self, now: float) -> "_Cycle":
        """Publications inside the ``with`` block are dispatched together, at time ``now``, on
        exit."""
        self._now = now
        return _Cycle(self)

    def publish_source(self, device: Device, source: str, value: Any) -> None:
        checks = self._sources.get(device.spec_name)
        check = checks.get(source) if checks is not None else None
        if check is None:
            raise ContractError(f"device {device.spec_name} has no source {source!r}")
        problem = check(value)
        if problem is not None:
            raise ContractError(f"{device.spec_name}.{source}{problem}")
        device._values[source] = value
        key = (source, device.spec_name)
        if key in self._subs:               # a source only pulled: nothing to activate
            self._push(0, key, value)

    def _push(self, rank: int, key: tuple[str, str | None], value: Any) -> None:
        self._seq += 1
        heapq.heappush(self._queue, (rank, self._seq, key, value))
        if self._depth == 0:
            self._drain()

    def _drain(self) -> None:
        self._depth += 1
        try:
            while self._queue:
                _, _, key, value = heapq.heappop(self._queue)
                for component, contract, wiring, discover in self._subs.get(key, ()):
                    discover.now = self._now
                    self._activate(component, contract, value, wiring, discover)
        finally:
            self._depth -= 1

    def _activate(self, component: Component, contract: Contract, value: Any,
                  wiring: _Wiring | None = None, discover: Discover | None = None) -> None:
        self.activations += 1
        if wiring is None:
            wiring = self._wiring(component, contract)
        if discover is None:
            discover = Discover(self, component, contract, self._now, wiring)
        result = wiring.callback(value, discover)
        if not wiring.publishes:
            if result is not None:
                raise ContractError(f"{component.spec_name}.{wiring.name} returned a value "
                                    "but its contract publishes nothing")
            return
        if result is None:
            if wiring.always:
                raise ContractError(f"{component.spec_name}.{wiring.name} returned None "
                                    "but its contract says 'always publish'")
            return
        problem = wiring.check(result) if wiring.check is not None else None
        if problem is not None:
            raise ContractError(f"{component.spec_name}{problem}")
        component.last_value = result
        if wiring.out in self._subs:
            self._push(wiring.rank, wiring.out, result)

    def pull(self, name: str, now: float) -> Any:
        """A context's value on demand, from its ``when required`` contract."""
        required = self._required.get(name)
        if required is None:
            decl = self.spec.contexts[name]
            component = self._components[name]
            contract = next(c for c in decl.contracts if c.kind == "required")
            required = self._required[name] = (
                component, Discover(self, component, contract, now),
                _checker(self.spec, decl.type.name, decl.type.is_list))
        component, discover, check = required
        discover.now = now
        value = component.get_value(discover)  # type: ignore[attr-defined]
        problem = check(value)
        if problem is not None:
            raise ContractError(f"{name}{problem}")
        return value

    def tick(self, now: float) -> None:
        """Run the ``when periodic`` contracts that are due at ``now``."""
        with self.cycle(now):
            for decl in self.spec.contexts.values():
                for c in decl.contracts:
                    if c.kind != "periodic" or c.input is None or c.period_s is None:
                        continue
                    if now >= self._due.get(id(c), now):
                        self._due[id(c)] = now + c.period_s
                        value = self.device(c.input.device or "").get(c.input.name)
                        self._activate(self._components[decl.name], c, value)

    def unused_inputs(self) -> list[str]:
        """Declared ``get`` inputs that no activation has read so far."""
        out = []
        for decl in list(self.spec.contexts.values()) + list(self.spec.controllers.values()):
            for c in decl.contracts:
                for g in c.gets:
                    if (decl.name, id(c), g.key) not in self.reads:
                        out.append(f"{g.loc}: {decl.name} never read 'get {g}'")
        return out


def _missing(component: Component, name: str) -> Callable[..., Any]:
    """A callback the implementation lacks (``check_implementation`` refuses that at start;
    kept for a component built around it): the error at the activation that needs it."""
    def missing(*_: Any) -> Any:
        raise ContractError(f"{component.spec_name} lacks {name}")
    return missing


def _ranks(spec: Spec) -> dict[str, int]:
    edges = provided_edges(spec)
    rank = {n: 1 for n in edges}
    changed = True
    for _ in range(len(edges) + 1):
        if not changed:
            break
        changed = False
        for n, outs in edges.items():
            for m in outs:
                if rank[m] < rank[n] + 1:
                    rank[m] = rank[n] + 1
                    changed = True
    return rank


#: a checker returns None for a value of its type, else what is wrong: the rest of the message
#: after the value's path (``[2].field: expected Float, got str 'x'``)
_Checker = Callable[[Any], "str | None"]

#: per Spec (by id; the Spec kept beside its checkers) and type as written (name, is_list)
_CHECKERS: dict[int, tuple[Spec, dict[tuple[str, bool], _Checker]]] = {}

_PRIMITIVES: dict[str, Callable[[Any], bool]] = {
    "Integer": lambda v: isinstance(v, int) and not isinstance(v, bool),
    "Float": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool),
    "Boolean": lambda v: isinstance(v, bool),
    "String": lambda v: isinstance(v, str),
    "Binary": lambda v: isinstance(v, (bytes, bytearray)),
}

#: the exact classes each primitive accepts whatever the value (a structure's field of one of
#: these is passed without calling its checker; a subclass, numpy's float64 say, still is)
_EXACT: dict[str, frozenset[type]] = {
    "Integer": frozenset({int}), "Float": frozenset({int, float}), "Boolean": frozenset({bool}),
    "String": frozenset({str}), "Binary": frozenset({bytes, bytearray}),
}


def _checker(spec: Spec, name: str, is_list: bool) -> _Checker:
    """The check of values of the type ``name`` (``[]`` when ``is_list``), built once per Spec:
    a closure with the structure's attribute names and field checkers resolved; the value's
    path in a message is put together only when something is wrong. The Application holds the
    checks its sources, contexts and pulls need (every value published or pulled is checked)."""
    entry = _CHECKERS.get(id(spec))
    if entry is None or entry[0] is not spec:
        entry = _CHECKERS[id(spec)] = (spec, {})
    cache = entry[1]
    checker = cache.get((name, is_list))
    if checker is None:
        checker = _build(spec, cache, name, is_list)
    return checker


def _build(spec: Spec, cache: dict[tuple[str, bool], _Checker], name: str,
           is_list: bool) -> _Checker:
    """Build (and cache before its parts, so that a structure may hold a list of itself)."""
    if is_list:
        def check_list(value: Any) -> str | None:
            if not isinstance(value, (list, tuple)):
                return f": expected a list of {name}, got {type(value).__name__}"
            item = cache[(name, False)] if (name, False) in cache else _checker(spec, name, False)
            for i, v in enumerate(value):
                problem = item(v)
                if problem is not None:
                    return f"[{i}]{problem}"
            return None
        cache[(name, True)] = check_list
        return check_list
    if name in spec.structures:
        fields = [(snake(f.name), f.type) for f in spec.structures[name].fields]
        expected = {attr for attr, _ in fields}
        matched: set[type] = set()               # dataclasses whose field names were compared
        #: per field: its name, its checker, and the classes that pass it whatever the value
        #: (a primitive's exact classes, an enumeration's classes whose members all belong)
        subs: list[tuple[str, _Checker, set[type] | frozenset[type]]] = []

        def check_any(value: Any) -> str | None:
            cls = type(value)
            if cls not in matched and dataclasses.is_dataclass(value):
                names = {f.name for f in dataclasses.fields(value)}
                if names != expected:
                    return (f": {cls.__name__} has fields {sorted(names)}, "
                            f"structure {name} has {sorted(expected)}")
                matched.add(cls)
            for attr, sub, exact in subs:
                try:
                    field = getattr(value, attr)
                except AttributeError:
                    return f": {cls.__name__} lacks field {attr}"
                if type(field) in exact:
                    continue
                problem = sub(field)
                if problem is not None:
                    return f".{attr}{problem}"
            return None
        check_structure, namespace = _straight(name, [a for a, _ in fields], matched, check_any)
        cache[(name, False)] = check_structure
        subs.extend((attr, _checker(spec, t.name, t.is_list), _exact(spec, t.name, t.is_list))
                    for attr, t in fields)
        for i, (_, sub, exact) in enumerate(subs):
            namespace[f"s{i}"], namespace[f"e{i}"] = sub, exact
        return check_structure
    ok: Callable[[Any], bool] | None = _PRIMITIVES.get(name)
    if ok is None and name in spec.enumerations:
        literals = frozenset(spec.enumerations[name].literals)
        whole = _enum_classes(spec, name)

        def ok(v: Any) -> bool:
            if not (isinstance(v, enum.Enum) and v.name in literals):
                return False
            cls = type(v)
            if cls not in whole and all(m.name in literals for m in cls):  # type: ignore[attr-defined]
                whole.add(cls)                   # every member passes: the class will do
            return True
    if ok is None:
        def check_unknown(value: Any) -> str | None:
            return f": unknown type {name}"
        cache[(name, False)] = check_unknown
        return check_unknown
    good = ok

    def check_simple(value: Any) -> str | None:
        if good(value):
            return None
        return f": expected {name}, got {type(value).__name__} {value!r}"
    cache[(name, False)] = check_simple
    return check_simple


def _straight(name: str, attrs: list[str], matched: set[type], check_any: _Checker
              ) -> tuple[_Checker, dict[str, Any]]:
    """A structure's check as straight-line code, and the namespace its field checkers go into
    (``e<i>``: the classes that pass field i whatever the value, ``s<i>``: its checker; filled
    by the caller once they are built, so that a structure may hold itself). A value of a
    dataclass whose field names were compared (``matched``) has every field: each is read and
    tested in turn, with no loop; any other value goes through ``check_any``, the definition
    (the same checks and messages either way)."""
    lines = ["def check_structure(value):",
             "    if type(value) not in matched:",
             "        return check_any(value)"]
    for i, attr in enumerate(attrs):
        read = f"value.{attr}" if attr.isidentifier() and not keyword.iskeyword(attr) \
            else f"getattr(value, {attr!r})"
        lines += [f"    f = {read}",
                  f"    if type(f) not in e{i}:",
                  f"        p = s{i}(f)",
                  "        if p is not None:",
                  f"            return {'.' + attr!r} + p"]
    lines.append("    return None")
    namespace: dict[str, Any] = {"matched": matched, "check_any": check_any}
    exec(compile("\n".join(lines), f"<diaspec check of {name}>", "exec"), namespace)
    return namespace.pop("check_structure"), namespace


#: per Spec (as ``_CHECKERS``): the learnt classes of each enumeration
_ENUM_CLASSES: dict[int, tuple[Spec, dict[str, set[type]]]] = {}


def _exact(spec: Spec, name: str, is_list: bool) -> set[type] | frozenset[type]:
    """The classes whose every value has the type ``name``: a primitive's exact classes, the
    enumeration classes learnt so far (a set the enumeration's checker adds to), else none."""
    if is_list:
        return frozenset()
    if name in _EXACT:
        return _EXACT[name]
    if name not in spec.enumerations:
        return frozenset()
    return _enum_classes(spec, name)


def _enum_classes(spec: Spec, name: str) -> set[type]:
    """The enumeration's classes learnt so far: each has only members of ``name``'s literals."""
    entry = _ENUM_CLASSES.get(id(spec))
    if entry is None or entry[0] is not spec:
        entry = _ENUM_CLASSES[id(spec)] = (spec, {})
    return entry[1].setdefault(name, set())
