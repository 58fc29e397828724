"""Whether a change moves the NLPs: every shipped collocation scenario's NLP, built by
this tree and by the code of commit ``REV``, compared number for number.

Each tree builds, in a fresh process with ``PLANNER_NO_COMPILE=1`` (the same CasADi
evaluation on both sides), the NLP of each ``scenarios/*.yaml`` that plans by
collocation, and evaluates at one seeded point its constraints g, their Jacobian (values
and pattern), the objective and its gradient, and fills the variable and row bounds and
the parameters of its first solve. A scenario is *identical* when every one of these
arrays is equal to the last bit; otherwise the script says where the rows differ (a
block of rows added or removed, and whether the others are equal). Run
``python benchmarks/compare_nlps.py --before REV``; it prints and writes nothing else.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
from results import code_trees

ROOT = Path(__file__).resolve().parents[1]

DUMP = r'''
import glob, json, os, sys
import numpy as np
import casadi as ca
import planner
from planner.collocation.bounds import PointFactors, numeric_nlp
from planner.collocation.method import CollocationSolve
from planner.collocation.settings import setting
root, out = sys.argv[1], sys.argv[2]
names = []
for path in sorted(glob.glob(f"{root}/scenarios/*.yaml")):
    problem = planner.load_scenario(path)
    if problem.method != "collocation":
        continue
    solve = CollocationSolve(problem)
    built = solve.build()
    lay = built.layout
    num = numeric_nlp(solve.nlp_problem, built, factors=PointFactors.ones(lay, built.structure),
                      fractions=solve.fractions, phase_guess=np.ones(lay.P),
                      regularization=setting(problem, "regularization"))
    x = np.random.default_rng(1).uniform(-0.5, 0.5, lay.nx)
    x[lay.t_interval] = 1.0
    g, jac = built.nlp.jac_g(x, num.p)
    f, grad = built.nlp.grad_f(x, num.p)
    jac = ca.DM(jac)
    name = os.path.basename(path)[:-5]
    np.savez(f"{out}/{name}.npz", g=np.asarray(g).ravel(), jv=np.asarray(jac.nonzeros()),
             jrow=np.asarray(jac.sparsity().row()), jcol=np.asarray(jac.sparsity().get_col()),
             f=np.asarray(f).ravel(), grad=np.asarray(grad).ravel(), lbx=num.lbx, ubx=num.ubx,
             lbg=num.lbg, ubg=num.ubg, p=num.p)
    names.append(name)
print(json.dumps(names))
'''

SAME_EVERYWHERE = ("f", "grad", "lbx", "ubx", "p")  # not indexed by rows


def dump(tree: Path, out: Path) -> list[str]:
    out.mkdir(parents=True)
    env = dict(os.environ, PYTHONPATH=str(tree), PLANNER_NO_COMPILE="1")
    proc = subprocess.run([sys.executable, "-c", DUMP, str(tree), str(out)], env=env,
                          cwd=tree, capture_output=True, text=True, timeout=3600)
    if proc.returncode != 0:
        raise RuntimeError(f"{tree}: {proc.stderr[-2000:]}")
    return json.loads(proc.stdout.strip().splitlines()[-1])


def rows_of(arrays, ng: int) -> list[dict[int, float]]:
    """The Jacobian's nonzeros per row: {column: value}."""
    rows: list[dict[int, float]] = [{} for _ in range(ng)]
    for r, c, v in zip(arrays["jrow"], arrays["jcol"], np.ravel(arrays["jv"]), strict=True):
        rows[int(r)][int(c)] = float(v)
    return rows


def compare(before, after) -> str:
    keys = ("g", "jv", "jrow", "jcol", "lbg", "ubg", *SAME_EVERYWHERE)
    if all(np.array_equal(before[k], after[k]) for k in keys):
        return f"identical ({len(after['g'])} rows)"
    others = ", ".join(f"{k} {'equal' if np.array_equal(before[k], after[k]) else 'DIFFERENT'}"
                       for k in SAME_EVERYWHERE)
    nb, na = len(before["g"]), len(after["g"])
    if na < nb:
        return f"{nb - na} rows fewer; {others}"
    first = next((i for i in range(nb) if before["g"][i] != after["g"][i]), nb)
    keep = np.r_[0:first, first + na - nb:na]
    rb, ra = rows_of(before, nb), rows_of(after, na)
    same = (np.array_equal(before["g"], after["g"][keep])
            and all(rb[i] == ra[j] for i, j in enumerate(keep))
            and np.array_equal(before["lbg"], after["lbg"][keep])
            and np.array_equal(before["ubg"], after["ubg"][keep]))
    return (f"{na - nb} rows added at row {first} of {nb}; the other rows "
            f"{'equal (g, Jacobian, bounds)' if same else 'DIFFERENT'}; {others}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--before", required=True, help="the commit to compare with")
    args = parser.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="compare_nlps_"))
    with code_trees(args.before, tmp) as trees:
        (label_b, tree_b), (_, tree_a) = trees.items()
        names = dump(tree_b, tmp / "before-nlps")
        dump(tree_a, tmp / "after-nlps")
    print(f"NLPs of the shipped collocation scenarios, {label_b} against this tree:")
    for name in names:
        before = np.load(tmp / "before-nlps" / f"{name}.npz")
        path = tmp / "after-nlps" / f"{name}.npz"
        print(f"- {name}: " + (compare(before, np.load(path)) if path.exists()
                                 else "not built by this tree"))


if __name__ == "__main__":
    main()
