"""Generate the Python framework of a Spec: the abstract classes a developer subclasses.

As the DiaSpec compiler did for Java (docs/diaspec.md section 3): one enumeration and
one frozen dataclass per type, and per component an abstract class with one abstract method
per interaction contract (``on_<input>`` or ``get_value``), its return type fixed by the
publication mode and its docstring listing what the ``discover`` object reaches. Devices get
one abstract method per method of each action they carry. Regenerate after changing the spec;
never edit the output.
"""

from __future__ import annotations

from pathlib import Path

from ardrone_gcs.autopilot.diaspec.model import Contract, Spec, TypeRef, callback_name, snake

_PY = {"Integer": "int", "Float": "float", "Boolean": "bool", "String": "str", "Binary": "bytes"}
_DEFAULT = {"Integer": "0", "Float": "0.0", "Boolean": "False", "String": '""', "Binary": 'b""'}


def py_type(t: TypeRef) -> str:
    """The Python annotation of a DiaSpec type."""
    base = _PY.get(t.name, t.name)
    return f"list[{base}]" if t.is_list else base


def _default(spec: Spec, t: TypeRef) -> str:
    if t.is_list:
        return "field(default_factory=list)"
    if t.name in _DEFAULT:
        return _DEFAULT[t.name]
    if t.name in spec.enumerations:
        return f"{t.name}.{spec.enumerations[t.name].literals[0]}"
    return f"field(default_factory=lambda: {t.name}())"


def _contract_doc(c: Contract) -> str:
    reach = [f"discover.source({g.name!r}, {g.device!r})" if g.device else f"discover.context({g.name!r})"
             for g in c.gets]
    reach += [f"discover.action({a.name!r}, {d.name!r})" for a, d in c.actions]
    what = "when required" if c.kind == "required" else f"when {c.kind} {c.input}"
    mode = {"always": "return the value", "maybe": "return the value or None", "no": "return None",
            None: "return None"}[c.publish] if c.kind != "required" else "return the value"
    return f"{what}: {mode}. Reaches: {', '.join(reach) or 'nothing'}."


def generate(spec: Spec) -> str:
    """The framework module's source text."""
    out = [f'"""Generated from {Path(spec.path).name} by ardrone-gcs diaspec --stubs: subclass, do not edit."""',
           "", "from __future__ import annotations", "", "import abc", "import enum",
           "from dataclasses import dataclass, field", "",
           "from ardrone_gcs.autopilot.diaspec.runtime import Context, Controller, Device, Discover", ""]
    for e in spec.enumerations.values():
        out += ["", f"class {e.name}(enum.Enum):"]
        out += [f"    {lit} = {lit!r}" for lit in e.literals]
        out.append("")
    for s in spec.structures.values():
        out += ["", "@dataclass(frozen=True)", f"class {s.name}:", f'    """structure {s.name}."""', ""]
        out += [f"    {snake(f.name)}: {py_type(f.type)} = {_default(spec, f.type)}" for f in s.fields]
        out.append("")
    for d in spec.devices.values():
        out += ["", f"class Abstract{d.name}(Device, abc.ABC):",
                f'    """device {d.name}: publish sources with self.publish(name, value)."""', "",
                f"    spec_name = {d.name!r}"]
        for a in spec.device_actions(d.name):
            for m in spec.actions[a].methods if a in spec.actions else ():
                params = "".join(f", {snake(p.name)}: {py_type(p.type)}" for p in m.params)
                out += ["", "    @abc.abstractmethod", f"    def {snake(m.name)}(self{params}) -> None:",
                        f'        """action {a}: {m.name}."""']
        out.append("")
    for decl in spec.contexts.values():
        out += ["", f"class Abstract{decl.name}(Context, abc.ABC):",
                f'    """context {decl.name} as {decl.type}."""', "", f"    spec_name = {decl.name!r}"]
        for c in decl.contracts:
            ret = py_type(decl.type)
            ret = {"maybe": f"{ret} | None", "no": "None"}.get(c.publish or "", ret)
            if c.kind == "required":
                sig = "self, discover: Discover"
            else:
                assert c.input is not None
                arg_t = (py_type(spec.device_sources(c.input.device)[c.input.name].type)
                         if c.input.device and c.input.name in spec.device_sources(c.input.device)
                         else py_type(spec.contexts[c.input.name].type) if c.input.name in spec.contexts
                         else "object")
                sig = f"self, value: {arg_t}, discover: Discover"
            out += ["", "    @abc.abstractmethod", f"    def {callback_name(c)}({sig}) -> {ret}:",
                    f'        """{_contract_doc(c)}"""']
        out.append("")
    for ctl in spec.controllers.values():
        out += ["", f"class Abstract{ctl.name}(Controller, abc.ABC):",
                f'    """controller {ctl.name}."""', "", f"    spec_name = {ctl.name!r}"]
        for c in ctl.contracts:
            assert c.input is not None
            arg_t = py_type(spec.contexts[c.input.name].type) if c.input.name in spec.contexts else "object"
            out += ["", "    @abc.abstractmethod",
                    f"    def {callback_name(c)}(self, value: {arg_t}, discover: Discover) -> None:",
                    f'        """{_contract_doc(c)}"""']
        out.append("")
    return "\n".join(out).rstrip() + "\n"


def write_stubs(spec: Spec, directory: str | Path) -> Path:
    """Write ``<spec name>_framework.py`` into ``directory`` (created if needed); returns its path."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    target = d / f"{snake(Path(spec.path).stem)}_framework.py"
    from ardrone_gcs.outputs import atomic_write

    atomic_write(target, generate(spec))        # UserFileError naming the file
    return target
