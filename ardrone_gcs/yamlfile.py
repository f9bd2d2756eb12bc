"""YAML files with line numbers: load a user file and say where each key and item was written.

Every user file (plans, tag tables, configuration, simulator scenarios) is read through
``load_yaml``, so that a checker can report ``path:line: message`` for any value it rejects.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from ardrone_gcs.errors import UserFileError

PathKey = tuple[Any, ...]


@dataclass
class YamlDoc:
    """A loaded YAML file: its plain Python ``data`` and the 1-based line of every node."""

    path: str
    data: Any
    lines: dict[PathKey, int] = field(default_factory=dict)

    def line(self, *keys: Any) -> int | None:
        """Line of the node at ``keys`` (mapping keys and list indexes), or of its nearest parent."""
        keys_t = tuple(keys)
        while keys_t:
            if keys_t in self.lines:
                return self.lines[keys_t]
            keys_t = keys_t[:-1]
        return self.lines.get((), 1)


def _convert(node: yaml.Node, where: PathKey, lines: dict[PathKey, int], loader: yaml.SafeLoader) -> Any:
    lines[where] = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out: dict[Any, Any] = {}
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            if isinstance(key, (list, dict)):
                key = str(key)
            out[key] = _convert(value_node, where + (key,), lines, loader)
            lines[where + (key,)] = key_node.start_mark.line + 1
        return out
    if isinstance(node, yaml.SequenceNode):
        return [_convert(item, where + (i,), lines, loader) for i, item in enumerate(node.value)]
    return loader.construct_object(node, deep=True)


def parse_yaml(text: str, path: str = "<string>") -> YamlDoc:
    """Parse YAML text; a syntax error becomes a UserFileError located at its line."""
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        lines: dict[PathKey, int] = {}
        data = None if node is None else _convert(node, (), lines, loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line = mark.line + 1 if mark is not None else None
        raise UserFileError.single(path, line, f"YAML syntax error: {exc.problem or exc}") from None
    except yaml.YAMLError as exc:
        raise UserFileError.single(path, None, f"YAML error: {exc}") from None
    finally:
        loader.dispose()
    return YamlDoc(path=path, data=data, lines=lines)


def load_yaml(path: str | Path) -> YamlDoc:
    """Read and parse a YAML file; an unreadable file is a UserFileError too."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise UserFileError.single(str(p), None, "file not found") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise UserFileError.single(str(p), None, f"cannot read: {exc}") from None
    return parse_yaml(text, str(p))
