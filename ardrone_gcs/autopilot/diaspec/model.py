"""The parsed DiaSpec specification as frozen records, its errors, and the naming rules."""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field

from ardrone_gcs.errors import InternalError, UserFileError

PRIMITIVES = ("Integer", "Float", "Boolean", "String", "Binary")


@dataclass(frozen=True)
class Loc:
    """Where a construct was written: file, 1-based line and column."""

    path: str
    line: int
    col: int

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.col}"


class DiaSpecError(UserFileError):
    """A specification that does not parse or check; every problem as ``file:line:col: message``."""

    def __init__(self, problems: list[tuple[Loc, str]]) -> None:
        self.located = list(problems) or [(Loc("<spec>", 1, 1), "invalid specification")]
        first = self.located[0][0]
        super().__init__(first.path, [(loc.line, message) for loc, message in self.located])

    def lines(self) -> list[str]:
        """Each problem as ``path:line:col: message``."""
        return [f"{loc}: {message}" for loc, message in self.located]


class ContractError(InternalError):
    """A component broke its interaction contract at run time (our code's bug, not the user's)."""


@dataclass(frozen=True)
class TypeRef:
    """A type as written: a primitive, a structure or an enumeration, possibly a list."""

    name: str
    is_list: bool
    loc: Loc

    def __str__(self) -> str:
        return f"{self.name} []" if self.is_list else self.name


@dataclass(frozen=True)
class Field:
    """A named, typed member: a structure field, a parameter, an attribute or an index."""

    name: str
    type: TypeRef
    loc: Loc


@dataclass(frozen=True)
class Structure:
    name: str
    fields: tuple[Field, ...]
    loc: Loc


@dataclass(frozen=True)
class Enumeration:
    name: str
    literals: tuple[str, ...]
    loc: Loc


@dataclass(frozen=True)
class Method:
    name: str
    params: tuple[Field, ...]
    loc: Loc


@dataclass(frozen=True)
class ActionDecl:
    """A named action interface: methods without return values."""

    name: str
    methods: tuple[Method, ...]
    loc: Loc


@dataclass(frozen=True)
class Source:
    name: str
    type: TypeRef
    index: tuple[Field, ...]
    loc: Loc


@dataclass(frozen=True)
class NameRef:
    """A reference by name with the place it was written."""

    name: str
    loc: Loc


@dataclass(frozen=True)
class DeviceDecl:
    name: str
    parents: tuple[NameRef, ...]
    attributes: tuple[Field, ...]
    sources: tuple[Source, ...]
    actions: tuple[NameRef, ...]
    loc: Loc


@dataclass(frozen=True)
class Input:
    """``source from Device`` (device set) or a bare context name (device None)."""

    name: str
    device: str | None
    loc: Loc

    def __str__(self) -> str:
        return f"{self.name} from {self.device}" if self.device else self.name

    @property
    def key(self) -> tuple[str, str | None]:
        return (self.name, self.device)


@dataclass(frozen=True)
class Contract:
    """An interaction contract of a context (kind provided/required/periodic) or controller."""

    kind: str
    input: Input | None
    gets: tuple[Input, ...]
    publish: str | None               # "always" | "maybe" | "no"; None for required/controllers
    actions: tuple[tuple[NameRef, NameRef], ...]   # controllers: (action, device)
    loc: Loc
    period_s: float | None = None


@dataclass(frozen=True)
class ContextDecl:
    name: str
    type: TypeRef
    contracts: tuple[Contract, ...]
    loc: Loc


@dataclass(frozen=True)
class ControllerDecl:
    name: str
    contracts: tuple[Contract, ...]
    loc: Loc


@dataclass
class Spec:
    """A whole specification (after includes): every declaration by name, in file order."""

    path: str
    structures: dict[str, Structure] = field(default_factory=dict)
    enumerations: dict[str, Enumeration] = field(default_factory=dict)
    actions: dict[str, ActionDecl] = field(default_factory=dict)
    devices: dict[str, DeviceDecl] = field(default_factory=dict)
    contexts: dict[str, ContextDecl] = field(default_factory=dict)
    controllers: dict[str, ControllerDecl] = field(default_factory=dict)
    duplicates: list[tuple[Loc, str]] = field(default_factory=list)

    def kind_of(self, name: str) -> str | None:
        """``structure``, ``enumeration``, ``action``, ``device``, ``context``, ``controller``."""
        for kind in ("structures", "enumerations", "actions", "devices", "contexts", "controllers"):
            if name in getattr(self, kind):
                return kind[:-1] if kind != "enumerations" else "enumeration"
        return None

    def device_sources(self, device: str) -> dict[str, Source]:
        """The device's sources, inherited ones included (parents first)."""
        return self._collect(device, lambda d: {s.name: s for s in d.sources}, set())

    def device_actions(self, device: str) -> dict[str, NameRef]:
        """The device's action interfaces, inherited ones included."""
        return self._collect(device, lambda d: {a.name: a for a in d.actions}, set())

    def _collect(self, device: str, members, seen: set[str]) -> dict:
        decl = self.devices.get(device)
        if decl is None or device in seen:
            return {}
        seen.add(device)
        out: dict = {}
        for parent in decl.parents:
            out.update(self._collect(parent.name, members, seen))
        out.update(members(decl))
        return out


@functools.lru_cache(maxsize=None)
def snake(name: str) -> str:
    """``CartesianDifference`` -> ``cartesian_difference``, ``velXYZ`` -> ``vel_xyz``."""
    s = re.sub(r"([A-Z]+)([A-Z][a-z])", r"\1_\2", name)
    s = re.sub(r"([a-z0-9])([A-Z])", r"\1_\2", s)
    return s.lower()


def callback_name(contract: Contract) -> str:
    """The method a component implements for a contract (the DiaSuite rule, in snake case)."""
    if contract.kind == "required":
        return "get_value"
    assert contract.input is not None
    prefix = "on_periodic_" if contract.kind == "periodic" else "on_"
    if contract.input.device:
        return f"{prefix}{snake(contract.input.name)}_from_{snake(contract.input.device)}"
    return f"{prefix}{snake(contract.input.name)}"
