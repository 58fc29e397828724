r"""The clearance between the links and the obstacles (and between non-adjacent links):
every moving link shape keeps the margin ``problem.clearance`` [m] from every obstacle,
and the self-collision pairs from each other, over the whole motion.

- Check between points: the items are the entries of the problem's clearances
  (``"link 2 a vs obstacle 'pillar'"``, ``"link 1 a vs link 3 d"``), not joints. The
  usage of an entry with clearance ``c`` [m] against the margin ``m`` is
  ``1 + (m - c) / UNIT`` (at least 0), ``UNIT`` = 0.1 m: 1 at the margin, and the
  check's tolerance on the usage (0.1 %) is 0.1 mm of clearance. A plan is accepted only
  where every sampled clearance is at least the margin within 0.1 mm. The clearances are
  the exact distances (:mod:`planner.geometry.distance` without smoothing): the solvers
  keep the smoothed ones, never above the exact, at the margin, so a motion that starts
  at the margin (by the exact distance, as the scenario reader accepts) is judged by
  what it is, not by a value up to 0.35 mm lower.
- Collocation: per obstacle kind (and the self pairs), a compiled kernel at every
  collocation point and one for the certified bound over every interval, one copy per
  obstacle, whose numbers are parameters (:mod:`planner.collocation.nlp.clearance`,
  the implementation these hooks lay out, fill and tighten); the check between points
  raises the margin on an interval where the sampled clearance is short (by the
  deficit), not a fraction of a limit. The stage form puts the same kernels on its
  stages.
- Retiming: a fixed path that comes closer than the margin, or cannot be certified not
  to between its samples, is refused before it is timed
  (:func:`planner.retime.clearance.path_clearance_failure`).
- Report: a section of its own, a line per obstacle (closest link, smallest clearance,
  when), then the self pairs.

It is not one of the motion's limits (``limit = False``): :func:`~planner.constraints.
active` lists it with ``every=True``, for the methods.
"""

from __future__ import annotations

import numpy as np

from planner.constraints.base import Constraint, register_constraint

UNIT = 0.1  # [m] of clearance per unit of usage


def usage_to_clearance(usage, margin: float):
    """The clearance [m] a usage stands for (where the usage is above 0)."""
    return margin - (np.asarray(usage, float) - 1.0) * UNIT


def _clearances(ctx):
    from planner.geometry.model_shapes import problem_clearances  # the geometry sits above

    return None if ctx.problem is None else problem_clearances(ctx.problem, exact=True)


class ClearanceLimit(Constraint):
    name = "clearance"
    per_joint = False
    unit_word = "clearance margin"
    order = 10
    key = "clearance"
    place = "point"  # and over every interval: its own blocks (see the module docstring)
    between = "bounded"  # the certified bound between points, then the check
    limit = False
    report_section = True

    # -- the check between points --------------------------------------------------------
    def applies(self, ctx) -> bool:
        clear = _clearances(ctx)
        return clear is not None and clear.size > 0

    def applies_to(self, problem) -> bool:
        """With obstacles kept, or with self-collision pairs to keep apart
        (:func:`~planner.geometry.model_shapes.keeps_links_apart`: any obstacle given,
        even every one out of reach)."""
        from planner.geometry.model_shapes import keeps_links_apart  # geometry sits above

        return bool(problem.obstacles) or keeps_links_apart(problem)

    def items(self, ctx) -> tuple[str, ...]:
        return _clearances(ctx).names

    def usage(self, samples, ctx, grid=None) -> np.ndarray:
        c = _clearances(ctx).batch(samples.q)
        return np.maximum(1.0 + (ctx.problem.clearance - c) / UNIT, 0.0)

    def tightened(self, reference, usage, margin):
        return reference  # a clearance is raised by the method (a margin), not scaled

    # -- the collocation ----------------------------------------------------------------
    def blocks(self, lay, structure, interval_vars, w_index):
        """The clearance blocks (:func:`~planner.collocation.nlp.clearance.
        add_clearance_blocks`), after each obstacle's parameters
        (``lay.p_obstacle[kind]``: (count, size) indices); its rows are
        ``lay.clearance_rows``, also ``lay.constraint_rows['clearance']``."""
        from planner.collocation.nlp.clearance import add_clearance_blocks
        from planner.geometry import OBSTACLE_PARAMETERS

        for kind, count in structure.obstacle_kinds:
            size = OBSTACLE_PARAMETERS[kind]
            lay.p_obstacle[kind] = lay.np + np.arange(count * size).reshape(count, size)
            lay.np += count * size
        lay.p_constraint[self.name] = lay.p_obstacle
        out = add_clearance_blocks(lay, structure, interval_vars, w_index,
                                   between=structure.clearance_between)
        lay.constraint_rows[self.name] = lay.clearance_rows
        return out

    def compiled(self, structure, block):
        from planner.collocation.nlp.compiled import compiled_clearance

        place, kind = block.split("_", 2)[1:]  # clear_{node,mid,interval}_{kind}
        return compiled_clearance(structure.model, structure.scheme, kind,
                                  "interval" if place == "interval" else "point")

    def initial_factors(self, lay, structure):
        return None  # its margin per interval is PointFactors.clearance

    def fill_numbers(self, problem, built, factors, lbg, ubg, p):
        """The margins (raised per interval by ``factors.clearance``) and each
        obstacle's numbers (:func:`planner.geometry.obstacle_parameters`)."""
        from planner.collocation.nlp.clearance import fill_clearance_bounds
        from planner.geometry import obstacle_kind, obstacle_parameters

        lay = built.layout
        fill_clearance_bounds(lay, problem.clearance, factors.clearance, lbg, ubg)
        seen = dict.fromkeys(lay.p_obstacle, 0)
        for obstacle in problem.obstacles:
            kind = obstacle_kind(obstacle)
            p[lay.p_obstacle[kind][seen[kind]]] = obstacle_parameters(obstacle)
            seen[kind] += 1

    def tighten(self, problem, factors, check, margin, midpoints):
        from planner.collocation.nlp.clearance import tighten_clearance

        raised = tighten_clearance(factors.clearance, check, problem.clearance)
        return f"the clearance margin on {raised} intervals" if raised else ""

    def start_notes(self, problem, layout, factors):
        """A given start, via or goal at the margin lowers the margin next to it
        (:func:`~planner.collocation.nlp.clearance.relax_at_given_points`)."""
        from planner.collocation.nlp.clearance import relax_at_given_points

        if factors.clearance is None:
            return []
        return relax_at_given_points(factors.clearance, layout, problem)

    def stage_parameters(self, structure, take):
        from planner.geometry import OBSTACLE_PARAMETERS

        return {kind: take(count * OBSTACLE_PARAMETERS[kind]).reshape(count, -1)
                for kind, count in structure.obstacle_kinds}

    def stage_rows(self, structure, P, par):
        import casadi as ca

        from planner.collocation.nlp.clearance import SELF, clearance_groups, clearance_kernels

        n = structure.model.n
        groups = []  # (point kernel, interval kernel, parameters) per obstacle, self pairs
        for kind, count in clearance_groups(structure):
            point, interval = clearance_kernels(structure.model, structure.scheme, kind)
            for o in range(count):
                groups.append((point, interval, ca.SX(0, 1) if kind == SELF
                               else P[par[kind][o]]))
        w = ca.DM(1.0 / structure.N)

        def node(z) -> list:
            if not groups:
                return []
            return [("node", ca.vertcat(*[pk(z[:n], q) for pk, _, q in groups]), False)]

        def interval(u) -> list:
            if not groups or not structure.clearance_between:
                return []
            return [("interval", ca.vertcat(*[ik(u, ca.vertcat(w, q))
                                              for _, ik, q in groups]), False)]

        return node, interval, lambda z: []

    # -- the retiming, the report ---------------------------------------------------------
    def path_failure(self, problem, path) -> str:
        from planner.retime.clearance import path_clearance_failure

        return path_clearance_failure(problem, path)

    def report_lines(self, result) -> list[str]:
        """A line per obstacle (then the self pairs): closest link, smallest clearance,
        when; and how many obstacles were left out as out of reach."""
        from planner.geometry.motion import motion_clearance

        far = len(getattr(result.problem, "far_obstacles", ()))
        left_out = [f"  {far} obstacles out of reach of every link: left out (they cannot "
                    "come within the margin)"] if far else []
        summary = motion_clearance(result.problem, result.trajectory)
        if summary is None:
            return ["", "clearance:", *left_out] if far else []
        from planner.errors import distinct_figures

        out = ["", f"clearance (margin {summary.margin:g} m, smallest over the motion):"]
        margin_mm = summary.margin * 1000
        for a in summary.approaches:
            link = a.pair.split(" vs ")[0] if a.obstacle != "self" else a.pair
            mm = f"{a.clearance * 1000:.2f}"
            if mm == f"{margin_mm:.2f}" and a.clearance < summary.margin:
                # below the margin (within the check's tolerance): never read as at it
                mm = distinct_figures(a.clearance * 1000, margin_mm)[0]
            out.append(f"  {a.obstacle}: {link}, {mm} mm at {a.time:.4g} s")
        return out + left_out


CLEARANCE = register_constraint(ClearanceLimit())

__all__ = ["CLEARANCE", "UNIT", "ClearanceLimit", "usage_to_clearance"]
