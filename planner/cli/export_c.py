"""``planner export-c MODEL [--out DIR] [--prefix NAME]``: C code of a model's dynamics.

Writes ``<prefix>_dynamics.c`` and ``<prefix>_dynamics.h`` (rnea, fk, mass matrix and
gravity; see :mod:`planner.codegen`) and prints the paths written. The default folder
is ``out/<model name>-c/``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from planner.codegen import c_identifier, export_c
from planner.io.model_file import load_model


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="robot model file (YAML)")
    parser.add_argument("--out", metavar="DIR", type=Path, default=None,
                        help="output folder (default: out/<model name>-c/)")
    parser.add_argument("--prefix", metavar="NAME", default=None,
                        help="C name prefix of the functions (default: the model's name)")


def run(args: argparse.Namespace) -> int:
    model = load_model(args.model)
    out = args.out if args.out is not None else Path("out") / f"{c_identifier(model.name)}-c"
    for path in export_c(model, out, prefix=args.prefix):
        print(path)
    return 0
