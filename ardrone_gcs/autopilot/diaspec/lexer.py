"""Tokens of the DiaSpec subset: identifiers, strings, numbers, punctuation, with line and column."""

from __future__ import annotations

from dataclasses import dataclass

from ardrone_gcs.autopilot.diaspec.model import DiaSpecError, Loc

KEYWORDS = frozenset(
    "include import device entity attribute extends source action context controller as from "
    "on when provided required get always maybe no publish do indexed by structure enumeration "
    "periodic".split()
)
PUNCTUATION = "{}()[];,<>."


@dataclass(frozen=True)
class Token:
    """One token: kind is ``ident``, ``keyword``, ``string``, ``number``, ``punct`` or ``eof``."""

    kind: str
    text: str
    loc: Loc


def tokenize(text: str, path: str = "<spec>") -> list[Token]:
    """Split ``text`` into tokens; comments (``//`` and ``/* */``) and whitespace are dropped."""
    tokens: list[Token] = []
    i, line, col = 0, 1, 1
    n = len(text)

    def advance(count: int) -> None:
        nonlocal i, line, col
        for _ in range(count):
            if text[i] == "\n":
                line, col = line + 1, 1
            else:
                col += 1
            i += 1

    while i < n:
        ch = text[i]
        loc = Loc(path, line, col)
        if ch in " \t\r\n":
            advance(1)
        elif text.startswith("//", i):
            end = text.find("\n", i)
            advance((n if end < 0 else end) - i)
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            if end < 0:
                raise DiaSpecError([(loc, "unterminated comment")])
            advance(end + 2 - i)
        elif ch.isalpha() or ch == "_":
            j = i
            while j < n and (text[j].isalnum() or text[j] == "_"):
                j += 1
            word = text[i:j]
            tokens.append(Token("keyword" if word in KEYWORDS else "ident", word, loc))
            advance(j - i)
        elif ch.isdigit():
            j = i
            while j < n and text[j].isdigit():
                j += 1
            if j + 1 < n and text[j] == "." and text[j + 1].isdigit():
                j += 1
                while j < n and text[j].isdigit():
                    j += 1
            tokens.append(Token("number", text[i:j], loc))
            advance(j - i)
        elif ch == '"':
            end = text.find('"', i + 1)
            newline = text.find("\n", i + 1)
            if end < 0 or (0 <= newline < end):
                raise DiaSpecError([(loc, "unterminated string")])
            tokens.append(Token("string", text[i + 1:end], loc))
            advance(end + 1 - i)
        elif ch in PUNCTUATION:
            tokens.append(Token("punct", ch, loc))
            advance(1)
        else:
            raise DiaSpecError([(loc, f"unexpected character {ch!r}")])
    tokens.append(Token("eof", "", Loc(path, line, col)))
    return tokens
