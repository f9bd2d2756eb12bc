"""YAML files with line numbers and bounds: load a user file and say where each key was written.

Every user file (plans, tag tables, configuration, simulator scenarios) is read through
``load_yaml``, so that a checker can report ``path:line: message`` for any value it rejects.
What a user file may not do, whatever loader reads it:

- be larger than ``MAX_FILE_BYTES`` (1 MiB: a plan of thousands of waypoints is ~50 kB);
- hold a NUL, another control character or bytes that are not UTF-8 (reported as
  ``path:line: ...``, the first few of them);
- use more than ``MAX_ALIASES`` aliases, hold or expand to more than ``MAX_NODES`` values or nest deeper
  than ``MAX_DEPTH`` (a "billion laughs" file is refused at once, in bounded memory);
- repeat a key in one mapping: YAML would keep the last silently; here every repeat is a
  problem naming both lines (``YamlDoc.duplicates``, which every loader reports with its own).

Numbers follow YAML 1.2's core schema: ``1e3``, ``-2.5E-1``, ``.5`` and ``1.`` are floats
(YAML 1.1, PyYAML's default, reads ``1e3`` as a string), ``010`` is ten, ``0o17`` and ``0x1F``
are octal and hex, ``1_000`` and ``1:20`` are strings. Booleans stay as PyYAML reads them.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ardrone_gcs.errors import UserFileError

PathKey = tuple[Any, ...]
Problem = tuple[int | None, str]

#: the largest user file read (bytes)
MAX_FILE_BYTES = 1 << 20
#: the most aliases (``*name``) a file may use
MAX_ALIASES = 100
#: the most values a file may hold or expand to (aliases counted each time they are used): a
#: plan of 1,000 waypoints has ~9,000; an AR.Drone's battery lasts for ~300 waypoints
MAX_NODES = 10_000
#: the deepest nesting of mappings and lists
MAX_DEPTH = 50
#: at most this many bad characters are listed
_MAX_CHAR_PROBLEMS = 5

# what the YAML reader refuses (its NON_PRINTABLE set), found before it sees the text
_NON_PRINTABLE = re.compile("[^\x09\x0A\x0D\x20-\x7E\x85\xA0-\uD7FF\uE000-\uFFFD\U00010000-\U0010FFFF]")
# YAML 1.2 core schema
_FLOAT_12 = re.compile(r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
                           |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X)
_INT_12 = re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$")


class _LimitError(yaml.composer.ComposerError):
    """A bound of this module was passed (not a syntax error)."""


_RESOLVERS: dict[Any, Any] = {
    ch: [(tag, rx) for tag, rx in resolvers
         if tag not in ("tag:yaml.org,2002:int", "tag:yaml.org,2002:float")]
    for ch, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}


class _Bounded:
    """The composer hooks: an alias budget and a depth limit (mixed into the loaders below)."""

    aliases = 0
    depth = 0
    nodes = 0

    def compose_node(self, parent: Any, index: Any) -> Any:  # noqa: D102 - PyYAML's hook
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise _LimitError(None, None, f"the file holds more than {MAX_NODES} values",
                              self.peek_event().start_mark)   # type: ignore[attr-defined]
        if self.check_event(yaml.AliasEvent):             # type: ignore[attr-defined]
            self.aliases += 1
            if self.aliases > MAX_ALIASES:
                event = self.peek_event()                 # type: ignore[attr-defined]
                raise _LimitError(
                    None, None, f"more than {MAX_ALIASES} aliases (a file of this kind needs "
                                "none; refused so that it cannot expand without bound)",
                    event.start_mark)
        self.depth += 1
        try:
            if self.depth > MAX_DEPTH:
                event = self.peek_event()                 # type: ignore[attr-defined]
                raise _LimitError(
                    None, None, f"nested deeper than {MAX_DEPTH} levels", event.start_mark)
            return yaml.composer.Composer.compose_node(self, parent, index)  # type: ignore[arg-type]
        finally:
            self.depth -= 1


class _Loader(_Bounded, yaml.SafeLoader):
    """PyYAML's safe loader (pure Python) with YAML 1.2 numbers and the bounds above."""

    yaml_implicit_resolvers = _RESOLVERS


if getattr(yaml, "__with_libyaml__", False):
    class _FastLoader(_Bounded, yaml.composer.Composer, yaml.cyaml.CParser,
                      yaml.constructor.SafeConstructor, yaml.resolver.Resolver):
        """The same, scanned and parsed by libyaml (C, ~10x faster: a 1 MiB file in well under
        a second) and composed here, so that the bounds hold all the same."""

        yaml_implicit_resolvers = _RESOLVERS
        yaml_constructors = dict(yaml.SafeLoader.yaml_constructors)

        def __init__(self, text: str) -> None:
            yaml.cyaml.CParser.__init__(self, text)
            yaml.composer.Composer.__init__(self)
            yaml.constructor.SafeConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
else:                                                     # pragma: no cover - no libyaml
    _FastLoader = _Loader                                 # type: ignore[misc]


def _construct_int(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> int:
    text = str(loader.construct_scalar(node))
    if text.startswith("0o"):
        return int(text[2:], 8)
    if text.startswith("0x"):
        return int(text[2:], 16)
    return int(text, 10)


def _construct_float(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> float:
    text = str(loader.construct_scalar(node)).lower()
    if text.lstrip("+-") == ".inf":
        return float("-inf") if text.startswith("-") else float("inf")
    if text == ".nan":
        return float("nan")
    return float(text)


for _first in "-+0123456789.":
    _Loader.yaml_implicit_resolvers.setdefault(_first, [])
    _Loader.yaml_implicit_resolvers[_first].append(("tag:yaml.org,2002:int", _INT_12))
    _Loader.yaml_implicit_resolvers[_first].append(("tag:yaml.org,2002:float", _FLOAT_12))
for _cls in {_Loader, _FastLoader}:
    _cls.add_constructor("tag:yaml.org,2002:int", _construct_int)
    _cls.add_constructor("tag:yaml.org,2002:float", _construct_float)


@dataclass
class YamlDoc:
    """A loaded YAML file: its plain Python ``data``, the 1-based line of every node, and every
    key written twice in one mapping (to be reported with the loader's own problems)."""

    path: str
    data: Any
    lines: dict[PathKey, int] = field(default_factory=dict)
    #: (where, key, first line, repeated line) of every key written twice in one mapping
    duplicates: list[tuple[PathKey, Any, int, int]] = field(default_factory=list)

    def line(self, *keys: Any) -> int | None:
        """Line of the node at ``keys`` (mapping keys and list indexes), or of its nearest parent."""
        keys_t = tuple(keys)
        while keys_t:
            if keys_t in self.lines:
                return self.lines[keys_t]
            keys_t = keys_t[:-1]
        return self.lines.get((), 1)

    def duplicate_problems(self, skip: tuple[PathKey, ...] = ()) -> list[Problem]:
        """One problem per repeated key (at the repeat's line, naming both), except in the
        mappings at ``skip`` (a loader that words those itself)."""
        return [(line, f"key {key!r} written twice in one mapping "
                       f"({f'lines {first} and {line}' if first != line else f'both on line {line}'}"
                       "); YAML would keep only the last")
                for where, key, first, line in self.duplicates if where not in skip]

    def fail_if(self, problems: list[Problem], skip: tuple[PathKey, ...] = ()) -> None:
        """Raise one UserFileError with the repeated keys and ``problems``, sorted by line,
        when there is any (``skip`` as in ``duplicate_problems``)."""
        every = self.duplicate_problems(skip) + list(problems)
        if every:
            every.sort(key=lambda p: (p[0] is None, p[0] or 0))
            raise UserFileError(self.path, every)


class _Converter:
    """Node tree -> plain data, with the line of each node, repeats found, expansion bounded."""

    def __init__(self, loader: _Loader, doc: YamlDoc) -> None:
        self.loader = loader
        self.doc = doc
        self.nodes = 0

    def convert(self, node: yaml.Node, where: PathKey, depth: int = 0) -> Any:
        self.nodes += 1
        if self.nodes > MAX_NODES or depth > MAX_DEPTH:
            what = (f"expands to more than {MAX_NODES} values" if self.nodes > MAX_NODES
                    else f"nests deeper than {MAX_DEPTH} levels (through aliases)")
            raise _LimitError(None, None, f"the file {what}", node.start_mark)
        self.doc.lines.setdefault(where, node.start_mark.line + 1)
        if isinstance(node, yaml.MappingNode):
            out: dict[Any, Any] = {}
            first: dict[Any, int] = {}
            for key_node, value_node in node.value:
                if isinstance(key_node, yaml.ScalarNode):
                    key = self.loader.construct_object(key_node)
                else:
                    key = str(self.convert(key_node, where + ("<key>",), depth + 1))
                if isinstance(key, float) and key != key:
                    key = "nan"                    # NaN never equals itself: keep it findable
                line = key_node.start_mark.line + 1
                try:
                    hash(key)
                except TypeError:
                    key = str(key)
                if key in first:
                    self.doc.duplicates.append((where, key, first[key], line))
                    continue
                first[key] = line
                out[key] = self.convert(value_node, where + (key,), depth + 1)
                self.doc.lines[where + (key,)] = line
            return out
        if isinstance(node, yaml.SequenceNode):
            return [self.convert(item, where + (i,), depth + 1) for i, item in enumerate(node.value)]
        return self.loader.construct_object(node)


def _line_of(text: str, index: int) -> int:
    return text.count("\n", 0, index) + 1


def _character_problems(text: str) -> list[Problem]:
    out: list[Problem] = []
    for m in _NON_PRINTABLE.finditer(text):
        ch = m.group()
        what = "a NUL byte" if ch == "\0" else f"the control character U+{ord(ch):04X}"
        out.append((_line_of(text, m.start()), f"{what}: this is not a text file a person "
                    "wrote (binary data?)"))
        if len(out) >= _MAX_CHAR_PROBLEMS:
            break
    return out


def parse_yaml(text: str, path: str = "<string>") -> YamlDoc:
    """Parse YAML text; a syntax error, a bad character or a bomb is a UserFileError at its line.

    Repeated keys do not raise here: they are in ``YamlDoc.duplicates`` (see ``YamlDoc.fail_if``).
    """
    bad = _character_problems(text)
    if bad:
        raise UserFileError(path, bad)
    loader = _FastLoader(text)
    doc = YamlDoc(path=path, data=None)
    try:
        node = loader.get_single_node()
        doc.data = None if node is None else _Converter(loader, doc).convert(node, ())
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        problem = exc.problem or str(exc)
        if "maximum nesting depth" in problem:   # PyYAML >= 6.0.5's own limit, met before ours
            raise UserFileError.single(path, line, f"refused: nested deeper than {MAX_DEPTH} "
                                                   f"levels (the YAML parser: {problem})") from None
        what = "refused: " if isinstance(exc, _LimitError) else "YAML syntax error: "
        raise UserFileError.single(path, line, f"{what}{problem}") from None
    except yaml.YAMLError as exc:
        raise UserFileError.single(path, None, f"YAML error: {exc}") from None
    except (ValueError, RecursionError, OverflowError) as exc:   # a scalar PyYAML cannot build
        raise UserFileError.single(path, None, f"YAML error: {type(exc).__name__}: {exc}") from None
    finally:
        loader.dispose()
    if not doc.lines:
        doc.lines[()] = 1
    return doc


def read_text(path: str | Path, what: str = "file", limit: int = MAX_FILE_BYTES) -> str:
    """The text of a user file: at most ``limit`` bytes of UTF-8; anything else is a
    UserFileError naming the path (and the line of the first byte that is not UTF-8)."""
    p = Path(path)
    try:
        with open(p, "rb") as f:
            data = f.read(limit + 1)
    except FileNotFoundError:
        raise UserFileError.single(str(p), None, f"{what} not found") from None
    except IsADirectoryError:
        raise UserFileError.single(str(p), None, f"is a directory, not a {what}") from None
    except OSError as exc:
        raise UserFileError.single(str(p), None, f"cannot read: {exc.strerror or exc}") from None
    if len(data) > limit:
        raise UserFileError.single(str(p), None, f"larger than {limit // 1024} KiB: not a {what} "
                                                 "(refused unread)")
    nul = data.find(b"\0")
    if nul >= 0:                                # binary data, whatever else is wrong with it
        raise UserFileError.single(str(p), data.count(b"\n", 0, nul) + 1,
                                   "a NUL byte: this is not a text file a person wrote (binary data?)")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise UserFileError.single(str(p), line, f"not UTF-8 text: byte 0x{data[exc.start]:02x} "
                                                 f"at column {col} (save the file as UTF-8)") from None


def load_yaml(path: str | Path) -> YamlDoc:
    """Read and parse a YAML file within the bounds above; any failure is a UserFileError."""
    return parse_yaml(read_text(path), str(path))
