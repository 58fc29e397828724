r"""The tool targets: a via point or a goal given as a tool pose (``tool_position``, and
optionally ``tool_axis``) is reached exactly at the node that ends its phase.

- Collocation: at that node, the equalities of the kernel ``tool`` (the tool origin at
  the target's position, 3 rows) or ``tool_axis`` (5 equalities: the position and the
  approach axis normal to the target axis' two normals, then one row ``a . b >= 0``: the
  axis along the target's, not against it) of :mod:`planner.collocation.nlp.kernels`,
  compiled with the NLP's other kernels; the target's numbers (position, axis frame
  ``e1, e2, b``: :func:`planner.collocation.bounds.axis_frame`) are parameters. The
  rows and parameters sit where :class:`~planner.collocation.nlp.structure.Layout`
  puts them (``rows_target[i]``, ``p_target[i]``, before the duration sum's row). In
  the stage form, the goal's rows close the last node's.
- The check between points has nothing to measure (a target is an equality at one
  node, not a limit over the motion): it is not a check kind. Joint-space targets are
  fixed variables (:func:`planner.collocation.bounds.numeric_nlp`).

It is not one of the motion's limits (``limit = False``): :func:`~planner.constraints.
active` lists it with ``every=True``, for the methods.
"""

from __future__ import annotations

import numpy as np

from planner.constraints.base import Constraint, register_constraint


def _targets(problem) -> tuple:
    return (*problem.via, problem.goal)


class ToolTargets(Constraint):
    name = "tool_targets"
    per_joint = False
    unit_word = "tool target"
    key = "goal"
    place = "point"  # at the node of each target: its own blocks
    between = "bounded"  # equalities at a node: nothing between points
    limit = False

    def applies(self, ctx) -> bool:
        return False  # nothing to check between points

    def applies_to(self, problem) -> bool:
        from planner.problem import ToolTarget

        return any(isinstance(t, ToolTarget) for t in _targets(problem))

    def usage(self, samples, ctx, grid=None) -> np.ndarray:
        return np.zeros((len(samples.t), 0))

    # -- the collocation ----------------------------------------------------------------
    def blocks(self, lay, structure, interval_vars, w_index):
        """A block ``target{i}`` per tool target: its kernel on the scaled positions of
        the target's node, its rows ``lay.rows_target[i]``."""
        from planner.collocation.nlp.blocks import Block
        from planner.collocation.nlp.kernels import build_kernels

        kernels = build_kernels(structure.model, structure.scheme)
        out = []
        for i, kind in enumerate(structure.targets):
            if kind == "joint":
                continue
            qvars = lay.node[lay.target_node(i), :lay.n][:, None]
            fun = kernels.tool if kind == "tool" else kernels.tool_axis
            par = lay.p_target[i][: fun.size1_in(1)][:, None]
            out.append(Block(f"target{i}", fun, qvars, par, lay.rows_target[i][:, None]))
        return out

    def library_kernel(self, structure, block):
        return structure.targets[int(block[len("target"):])]  # 'tool' or 'tool_axis'

    def compiled(self, structure, block):
        from planner.collocation.nlp.compiled import compiled_kernel

        return compiled_kernel(structure.model, structure.scheme,
                               self.library_kernel(structure, block))

    def initial_factors(self, lay, structure):
        return None

    def fill_numbers(self, problem, built, factors, lbg, ubg, p):
        """Each tool target's numbers; its rows are equalities (0), the last of a target
        with an axis ``>= 0``."""
        from planner.collocation.bounds import axis_frame
        from planner.problem import ToolTarget

        lay = built.layout
        for i, target in enumerate(_targets(problem)):
            if not isinstance(target, ToolTarget):
                continue
            idx = lay.p_target[i]
            p[idx[:3]] = target.position
            if target.axis is not None:
                ubg[lay.rows_target[i][-1]] = np.inf  # along the target, not against it
                p[idx[3:]] = axis_frame(target.axis)

    def tighten(self, problem, factors, check, margin, midpoints):
        return ""  # exact at its node

    def stage_parameters(self, structure, take):
        from planner.collocation.nlp.structure import TOOL_PARAMS

        if structure.goal == "joint":
            return take(0)
        return take(3 if structure.goal == "tool" else TOOL_PARAMS)

    def stage_rows(self, structure, P, par):
        from planner.collocation.nlp.kernels import build_kernels

        n = structure.model.n

        def end(z) -> list:  # the goal's, after every other row of the last node
            if structure.goal == "joint":
                return []
            kernels = build_kernels(structure.model, structure.scheme)
            fun = kernels.tool if structure.goal == "tool" else kernels.tool_axis
            out = fun(z[:n], P[par])
            if structure.goal == "tool":
                return [("target", out, True)]
            return [("target", out[:5], True), ("target_along", out[5:], False)]

        return (lambda z: []), (lambda u: []), end


TOOL_TARGETS = register_constraint(ToolTargets(), check=False)

__all__ = ["TOOL_TARGETS", "ToolTargets"]
