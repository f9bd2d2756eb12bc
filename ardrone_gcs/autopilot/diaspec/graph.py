"""Draw a Spec's data-flow graph: as indented text for a terminal, or as DOT for Graphviz."""

from __future__ import annotations

from ardrone_gcs.autopilot.diaspec.model import Contract, ContextDecl, ControllerDecl, Spec


def _contract_text(c: Contract) -> str:
    if c.kind == "required":
        head = "when required"
    else:
        head = f"when {c.kind} {c.input}"
    gets = f" get {', '.join(str(g) for g in c.gets)}" if c.gets else ""
    tail = f" {c.publish} publish" if c.publish else ""
    if c.actions:
        tail = " do " + ", ".join(f"{a.name} on {d.name}" for a, d in c.actions)
    return head + gets + tail


def text_graph(spec: Spec) -> str:
    """Devices with their sources and actions, then each context and controller's contracts."""
    lines: list[str] = []
    for d in spec.devices.values():
        lines.append(f"device {d.name}")
        for name, s in spec.device_sources(d.name).items():
            users = sorted({decl.name for decl in list(spec.contexts.values()) + list(spec.controllers.values())
                            for c in decl.contracts
                            for inp in ((c.input,) if c.input else ()) + c.gets
                            if inp.device == d.name and inp.name == name})
            lines.append(f"  source {name} as {s.type}  -> {', '.join(users) or '(unused)'}")
        for a in spec.device_actions(d.name):
            lines.append(f"  action {a}")
    for ctx in spec.contexts.values():
        lines.append(f"context {ctx.name} as {ctx.type}")
        for c in ctx.contracts:
            lines.append(f"  {_contract_text(c)}")
    for ctl in spec.controllers.values():
        lines.append(f"controller {ctl.name}")
        for c in ctl.contracts:
            lines.append(f"  {_contract_text(c)}")
    return "\n".join(lines)


def _id(name: str) -> str:
    return '"' + name.replace('"', '\\"') + '"'


def dot_graph(spec: Spec) -> str:
    """Graphviz DOT: devices (boxes) -> contexts (ellipses) -> controllers (diamonds) -> devices.

    Solid edges push (``when provided``), dashed edges are pulls (``get``), bold edges actions.
    """
    out = ["digraph DiaSpec {", "  rankdir=LR;", "  node [fontname=Helvetica];"]
    for d in spec.devices.values():
        out.append(f"  {_id(d.name)} [shape=box, style=filled, fillcolor=lightgrey];")
    for ctx in spec.contexts.values():
        out.append(f"  {_id(ctx.name)} [shape=ellipse, label=\"{ctx.name}\\n{ctx.type}\"];")
    for ctl in spec.controllers.values():
        out.append(f"  {_id(ctl.name)} [shape=diamond];")
    components: list[ContextDecl | ControllerDecl] = [*spec.contexts.values(),
                                                      *spec.controllers.values()]
    for decl in components:
        for c in decl.contracts:
            if c.input is not None:
                src = c.input.device or c.input.name
                label = f" [label={_id(c.input.name)}]" if c.input.device else ""
                out.append(f"  {_id(src)} -> {_id(decl.name)}{label};")
            for g in c.gets:
                src = g.device or g.name
                label = f", label={_id(g.name)}" if g.device else ""
                out.append(f"  {_id(src)} -> {_id(decl.name)} [style=dashed{label}];")
            for action, device in c.actions:
                out.append(f"  {_id(decl.name)} -> {_id(device.name)} "
                           f"[style=bold, label={_id(action.name)}];")
    out.append("}")
    return "\n".join(out)
