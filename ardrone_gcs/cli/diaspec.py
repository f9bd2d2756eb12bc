"""``ardrone-gcs diaspec``: check the autopilot's architecture, draw it, write its framework stubs."""

from __future__ import annotations

import argparse
import sys

from ardrone_gcs.autopilot.autopilot import SPEC_PATH
from ardrone_gcs.autopilot.config import AutopilotConfig
from ardrone_gcs.autopilot.diaspec.checker import check, check_implementation
from ardrone_gcs.autopilot.diaspec.graph import dot_graph, text_graph
from ardrone_gcs.autopilot.diaspec.parser import parse_file
from ardrone_gcs.autopilot.diaspec.stubs import write_stubs

HELP = "check the autopilot's DiaSpec specification against its implementation, draw it, write stubs"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--spec", metavar="FILE", default=str(SPEC_PATH),
                        help="the specification (default: the autopilot's own autopilot.diaspec)")
    parser.add_argument("--check", action="store_true",
                        help="check the spec, and for the autopilot's spec its implementations "
                             "(the default when nothing else is asked)")
    parser.add_argument("--graph", action="store_true", help="print the data-flow graph")
    parser.add_argument("--dot", action="store_true", help="with --graph: Graphviz DOT instead of text")
    parser.add_argument("--stubs", metavar="DIR", default=None,
                        help="write the abstract classes (the framework) to DIR")


def run(args: argparse.Namespace) -> int:
    if args.dot and not args.graph:
        print("ardrone-gcs diaspec: --dot goes with --graph", file=sys.stderr)
        return 2
    if args.stubs:
        from ardrone_gcs.outputs import check_output_dir

        check_output_dir(args.stubs, what="framework stubs")
    spec = parse_file(args.spec)                   # DiaSpecError -> file:line:col lines, exit 1
    result = check(spec)
    own = str(args.spec) == str(SPEC_PATH)
    if own:
        from ardrone_gcs.autopilot import components

        devices, parts = components.build(AutopilotConfig())
        impls: dict[str, object] = {d.spec_name: d for d in devices}
        impls.update({c.spec_name: c for c in parts})
        result.errors.extend(check_implementation(spec, impls).errors)
    result.raise_errors()
    nothing_else = not (args.graph or args.stubs)
    if args.check or nothing_else:
        for loc, message in result.warnings:
            print(f"{loc}: warning: {message}", file=sys.stderr)
        n_contracts = sum(len(c.contracts) for c in list(spec.contexts.values()) + list(spec.controllers.values()))
        what = " and its implementations" if own else ""
        print(f"{spec.path}{what}: ok: {len(spec.devices)} devices, {len(spec.contexts)} contexts, "
              f"{len(spec.controllers)} controllers, {n_contracts} contracts, "
              f"{len(result.warnings)} warnings")
    if args.graph:
        print(dot_graph(spec) if args.dot else text_graph(spec))
    elif args.dot:
        print("ardrone-gcs diaspec: --dot goes with --graph", file=sys.stderr)
        return 2
    if args.stubs:
        path = write_stubs(spec, args.stubs)
        print(f"wrote {path}")
    return 0
