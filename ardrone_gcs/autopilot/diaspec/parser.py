"""Recursive-descent parser of the DiaSpec subset (docs/diaspec.md section 2) into a Spec."""

from __future__ import annotations

from pathlib import Path

from ardrone_gcs.autopilot.diaspec.lexer import Token, tokenize
from ardrone_gcs.autopilot.diaspec.model import (
    ActionDecl, ContextDecl, Contract, ControllerDecl, DeviceDecl, DiaSpecError, Enumeration,
    Field, Input, Loc, Method, NameRef, Source, Spec, Structure, TypeRef,
)

TIME_UNITS = {"ms": 0.001, "s": 1.0, "min": 60.0, "h": 3600.0}


class _Parser:
    def __init__(self, tokens: list[Token], spec: Spec, base: Path | None, seen: set[Path]) -> None:
        self.tokens = tokens
        self.pos = 0
        self.spec = spec
        self.base = base
        self.seen = seen

    # -- token helpers -------------------------------------------------------------------
    @property
    def tok(self) -> Token:
        return self.tokens[self.pos]

    def error(self, message: str, tok: Token | None = None) -> DiaSpecError:
        tok = tok or self.tok
        found = "end of file" if tok.kind == "eof" else repr(tok.text)
        return DiaSpecError([(tok.loc, f"{message}, found {found}")])

    def accept(self, text: str) -> Token | None:
        if self.tok.kind in ("keyword", "punct") and self.tok.text == text:
            tok = self.tok
            self.pos += 1
            return tok
        return None

    def expect(self, text: str) -> Token:
        tok = self.accept(text)
        if tok is None:
            raise self.error(f"expected {text!r}")
        return tok

    def ident(self, what: str = "a name") -> Token:
        if self.tok.kind != "ident":
            raise self.error(f"expected {what}")
        tok = self.tok
        self.pos += 1
        return tok

    # -- file ----------------------------------------------------------------------------
    def parse(self) -> None:
        while self.tok.kind != "eof":
            if self.accept("include"):
                self.include()
            elif self.accept("import"):
                self.ident()
                self.expect("as")
                self.ident("a qualified name")
                while self.accept("."):
                    self.ident("a qualified name")
                self.expect(";")
            elif self.accept("structure"):
                self.structure()
            elif self.accept("enumeration"):
                self.enumeration()
            elif self.accept("action"):
                self.action()
            elif self.accept("device") or self.accept("entity"):
                self.device()
            elif self.accept("context"):
                self.context()
            elif self.accept("controller"):
                self.controller()
            else:
                raise self.error("expected a declaration (structure, enumeration, action, device, "
                                 "context, controller, include)")

    def include(self) -> None:
        tok = self.tok
        if tok.kind != "string":
            raise self.error("expected a file name in quotes")
        self.pos += 1
        self.expect(";")
        if self.base is None:
            raise DiaSpecError([(tok.loc, "include is only allowed in a file")])
        target = (self.base / tok.text).resolve()
        if target in self.seen:
            return
        try:
            text = target.read_text(encoding="utf-8")
        except OSError as exc:
            raise DiaSpecError([(tok.loc, f"cannot include {tok.text!r}: {exc.strerror}")]) from None
        except UnicodeDecodeError:
            raise DiaSpecError([(tok.loc, f"cannot include {tok.text!r}: not UTF-8 text")]) from None
        self.seen.add(target)
        _Parser(tokenize(text, str(target)), self.spec, target.parent, self.seen).parse()

    def declare(self, table: dict, name: Token, decl: object) -> None:
        if self.spec.kind_of(name.text) is not None:
            self.spec.duplicates.append((name.loc, f"{name.text!r} is declared twice"))
            return
        table[name.text] = decl

    # -- types ---------------------------------------------------------------------------
    def type_ref(self) -> TypeRef:
        name = self.ident("a type")
        is_list = False
        if self.accept("["):
            self.expect("]")
            is_list = True
        return TypeRef(name.text, is_list, name.loc)

    def typed(self) -> Field:
        name = self.ident()
        self.expect("as")
        return Field(name.text, self.type_ref(), name.loc)

    def structure(self) -> None:
        name = self.ident("a structure name")
        self.expect("{")
        fields = []
        while not self.accept("}"):
            fields.append(self.typed())
            self.expect(";")
        self.declare(self.spec.structures, name, Structure(name.text, tuple(fields), name.loc))

    def enumeration(self) -> None:
        name = self.ident("an enumeration name")
        self.expect("{")
        literals = [self.ident("a literal").text]
        while self.accept(","):
            literals.append(self.ident("a literal").text)
        self.expect("}")
        self.declare(self.spec.enumerations, name, Enumeration(name.text, tuple(literals), name.loc))

    def action(self) -> None:
        name = self.ident("an action name")
        self.expect("{")
        methods = []
        while not self.accept("}"):
            m = self.ident("a method name")
            self.expect("(")
            params = []
            if not self.accept(")"):
                params.append(self.typed())
                while self.accept(","):
                    params.append(self.typed())
                self.expect(")")
            self.expect(";")
            methods.append(Method(m.text, tuple(params), m.loc))
        self.declare(self.spec.actions, name, ActionDecl(name.text, tuple(methods), name.loc))

    # -- taxonomy ------------------------------------------------------------------------
    def device(self) -> None:
        name = self.ident("a device name")
        parents = []
        if self.accept("extends"):
            parents.append(self.name_ref())
            while self.accept(","):
                parents.append(self.name_ref())
        self.expect("{")
        attributes, sources, actions = [], [], []
        while not self.accept("}"):
            if self.accept("attribute"):
                attributes.append(self.typed())
            elif self.accept("source"):
                f = self.typed()
                index: list[Field] = []
                if self.accept("indexed"):
                    self.expect("by")
                    index.append(self.typed())
                    while self.accept(","):
                        index.append(self.typed())
                sources.append(Source(f.name, f.type, tuple(index), f.loc))
            elif self.accept("action"):
                actions.append(self.name_ref())
            else:
                raise self.error("expected 'attribute', 'source', 'action' or '}'")
            self.expect(";")
        self.declare(self.spec.devices, name, DeviceDecl(
            name.text, tuple(parents), tuple(attributes), tuple(sources), tuple(actions), name.loc))

    def name_ref(self) -> NameRef:
        tok = self.ident()
        return NameRef(tok.text, tok.loc)

    # -- application design --------------------------------------------------------------
    def input(self) -> Input:
        name = self.ident("a source or context name")
        if self.accept("from"):
            return Input(name.text, self.ident("a device name").text, name.loc)
        return Input(name.text, None, name.loc)

    def gets(self) -> tuple[Input, ...]:
        if not self.accept("get"):
            return ()
        items = [self.input()]
        while self.accept(","):
            items.append(self.input())
        return tuple(items)

    def publication(self) -> str:
        for word in ("always", "maybe", "no"):
            if self.accept(word):
                self.expect("publish")
                return word
        raise self.error("expected 'always publish', 'maybe publish' or 'no publish'")

    def context(self) -> None:
        name = self.ident("a context name")
        self.expect("as")
        out = self.type_ref()
        if self.tok.text == "indexed":
            raise self.error("'indexed by' on a context is not supported")
        self.expect("{")
        contracts = [self.context_contract()]
        while not self.accept("}"):
            contracts.append(self.context_contract())
        self.declare(self.spec.contexts, name, ContextDecl(name.text, out, tuple(contracts), name.loc))

    def context_contract(self) -> Contract:
        when = self.expect("when")
        if self.accept("required"):
            gets = self.gets()
            self.expect(";")
            return Contract("required", None, gets, None, (), when.loc)
        if self.accept("periodic"):
            inp = self.input()
            if inp.device is None:
                raise self.error("expected 'from' and a device after the periodic source")
            self.expect("<")
            number = self.tok
            if number.kind != "number":
                raise self.error("expected a period")
            self.pos += 1
            unit = self.ident("a time unit (ms, s, min, h)")
            if unit.text not in TIME_UNITS:
                raise self.error("expected a time unit (ms, s, min, h)", unit)
            self.expect(">")
            gets = self.gets()
            pub = self.publication()
            self.expect(";")
            period = float(number.text) * TIME_UNITS[unit.text]
            return Contract("periodic", inp, gets, pub, (), when.loc, period)
        self.expect("provided")
        inp = self.input()
        gets = self.gets()
        pub = self.publication()
        self.expect(";")
        return Contract("provided", inp, gets, pub, (), when.loc)

    def controller(self) -> None:
        name = self.ident("a controller name")
        self.expect("{")
        contracts = [self.controller_contract()]
        while not self.accept("}"):
            contracts.append(self.controller_contract())
        self.declare(self.spec.controllers, name, ControllerDecl(name.text, tuple(contracts), name.loc))

    def controller_contract(self) -> Contract:
        when = self.expect("when")
        self.expect("provided")
        inp = self.input()
        gets = self.gets()
        self.expect("do")
        refs = [self.action_ref()]
        while self.accept(","):
            refs.append(self.action_ref())
        self.expect(";")
        return Contract("provided", inp, gets, None, tuple(refs), when.loc)

    def action_ref(self) -> tuple[NameRef, NameRef]:
        action = self.name_ref()
        self.expect("on")
        return action, self.name_ref()


def parse_text(text: str, path: str = "<spec>") -> Spec:
    """Parse specification text (includes are refused: there is no directory to resolve them)."""
    spec = Spec(path=path)
    _Parser(tokenize(text, path), spec, None, set()).parse()
    return spec


def parse_file(path: str | Path) -> Spec:
    """Parse a specification file and the files it includes."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except IsADirectoryError:
        raise DiaSpecError([(Loc(str(p), 1, 1), "is a directory, not a specification")]) from None
    except OSError as exc:
        raise DiaSpecError([(Loc(str(p), 1, 1), f"cannot read: {exc.strerror or exc}")]) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw.count(b"\n", 0, exc.start) + 1
        col = exc.start - (raw.rfind(b"\n", 0, exc.start) + 1) + 1
        raise DiaSpecError([(Loc(str(p), line, col), f"not UTF-8 text (byte 0x{raw[exc.start]:02x}): "
                             "not a specification")]) from None
    if "\0" in text:
        line = text.count("\n", 0, text.index("\0")) + 1
        raise DiaSpecError([(Loc(str(p), line, 1), "a NUL byte: not a specification")])
    spec = Spec(path=str(p))
    _Parser(tokenize(text, str(p)), spec, p.resolve().parent, {p.resolve()}).parse()
    return spec
