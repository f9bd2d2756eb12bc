"""A small DiaSpec toolchain: lexer, parser, checker, runtime, stub generator and graph drawer."""

from __future__ import annotations

from ardrone_gcs.autopilot.diaspec.model import ContractError, DiaSpecError, Spec
from ardrone_gcs.autopilot.diaspec.parser import parse_file, parse_text

__all__ = ["ContractError", "DiaSpecError", "Spec", "parse_file", "parse_text"]
