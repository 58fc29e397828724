"""``planner info MODEL``: the DH table, limits and inertias of a model, as tables."""

from __future__ import annotations

import argparse

from planner.io.model_file import load_model


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("model", help="robot model file (YAML)")


def run(args: argparse.Namespace) -> int:
    print(summary(load_model(args.model)))
    return 0


def summary(model) -> str:
    """A plain-text summary of a model: DH table, limits, mass properties."""
    lines = [f"robot {model.name} ({model.n} joints) from {model.source or '<memory>'}"]
    if model.description:
        lines.append(model.description)
    lines.append(f"gravity {list(model.gravity)} m/s^2, tool approach axis {model.tool_axis}")
    lines.append("")
    lines.append(f"{'joint':<8}{'type':<10}{'a [m]':>9}{'alpha':>9}{'d [m]':>9}{'theta':>9}")
    for j in model.joints:
        lines.append(f"{j.name:<8}{j.type:<10}{j.a:>9.4g}{j.alpha:>9.4g}{j.d:>9.4g}{j.theta:>9.4g}")
    lines.append("")
    lines.append(f"{'joint':<8}{'lower':>9}{'upper':>9}{'vel':>9}{'acc':>9}{'effort':>9}  units")
    for j in model.joints:
        L = j.limits
        acc = "-" if L.acceleration is None else f"{L.acceleration:.4g}"
        unit = "rad, N m" if j.is_revolute else "m, N"
        lines.append(
            f"{j.name:<8}{L.lower:>9.4g}{L.upper:>9.4g}{L.velocity:>9.4g}{acc:>9}"
            f"{L.effort:>9.4g}  {unit}"
        )
    lines.append("")
    lines.append(f"{'joint':<8}{'mass':>7}  {'com x, y, z [m]':<27}"
                 "inertia Ixx, Iyy, Izz, Ixy, Ixz, Iyz [kg m^2]")
    for j in model.joints:
        com = " ".join(f"{x:>8.4g}" for x in j.com)
        inertia = " ".join(f"{x:>8.4g}" for x in j.inertia)
        lines.append(f"{j.name:<8}{j.mass:>7.4g}  {com:<27}{inertia}")
    if model.payload.mass > 0:
        lines.append(f"payload {model.payload.mass:g} kg at {list(model.payload.position)} m")
    return "\n".join(lines)
