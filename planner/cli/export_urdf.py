"""``planner export-urdf MODEL [--out FILE]``: a model as a URDF whose leaf link is the
tool frame (see :mod:`planner.io.urdf_writer`).

Prints the path written; what URDF cannot hold (armature, acceleration limits, ...) is
noted on stderr, one line each. The default file is ``out/<model name>.urdf``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from planner.io.model_file import load_model
from planner.io.urdf_writer import unrepresented, write_urdf


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="robot model file (YAML or URDF)")
    parser.add_argument("--out", metavar="FILE", type=Path, default=None,
                        help="the URDF file to write (default: out/<model name>.urdf)")


def run(args: argparse.Namespace) -> int:
    model = load_model(args.model)
    out = args.out if args.out is not None else Path("out") / f"{model.name}.urdf"
    write_urdf(model, out)
    for what in unrepresented(model):
        print(f"planner: note: not representable in URDF, left out: {what}", file=sys.stderr)
    print(out)
    return 0
