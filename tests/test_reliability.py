"""Cases a user met by pushing the planner: many far obstacles, huge sweeps, an obstacle
inside the base, a start exactly at the clearance margin, very long lists.

Each runs as the user ran it: through the ``planner`` command's entry, on real files.
References are independent of the code under test: coal for distances, the DH table in
numpy for the link frames, :func:`itertools.product` for the order of a sweep's cases.
"""

from __future__ import annotations

import itertools
import re
from pathlib import Path

import numpy as np
import pytest
from geometry_reference import coal_distance
from test_obstacles import link_capsules

import planner
from planner.cli import main
from planner.errors import distinct_figures
from planner.geometry import Capsule, HalfSpace, Sphere, model_geometry, model_link_shapes
from planner.geometry.reach import MAX_OBSTACLES, arm_reach
from planner.io.yaml_reader import MAX_LIST_LENGTH
from planner.sweeps import read_sweep
from planner.sweeps.progress import Counts, SweepProgress
from planner.sweeps.spec import MAX_CASES

ROOT = Path(__file__).resolve().parents[1]
CHULA2 = ROOT / "models" / "chula2.yaml"
PUMA = ROOT / "models" / "puma560.yaml"
START = "start: {positions: [0, 0, 0, 0, 0]}\n"
GOAL = "goal: {positions: [1.5, -1.0, -0.15, 1.0, 0.5]}\n"


def scenario_file(folder: Path, body: str, name: str = "s.yaml") -> Path:
    path = folder / name
    path.write_text(f"robot: {CHULA2}\n{body}", encoding="utf-8")
    return path


def far_spheres(count: int, distance: float = 5.0) -> str:
    """``count`` spheres of radius 0.1 m on a grid at least ``distance`` from the base."""
    side = int(np.ceil(np.sqrt(count)))
    return "".join(f"  - {{center: [{distance + 0.3 * (i % side):.2f}, "
                   f"{distance + 0.3 * (i // side):.2f}, 0], radius: 0.1}}\n"
                   for i in range(count))


def run(argv, capsys):
    status = main([str(a) for a in argv])
    out = capsys.readouterr()
    return status, out.out, out.err


# -- the reach of the arm ---------------------------------------------------------------

@pytest.mark.parametrize("model_file", [CHULA2, PUMA], ids=["chula2", "puma560"])
def test_every_link_shape_stays_within_the_arm_reach(model_file):
    """At 2000 seeded joint positions in the range, every point of every moving shape
    (the capsules placed by the DH table in numpy) lies within ``arm_reach`` of the base."""
    model = planner.load_robot(model_file).model
    geo = model_geometry(model)
    reach = arm_reach(model, geo.shapes, geo.moving)
    moving = [geo.shapes[k] for k in geo.moving]
    rng = np.random.default_rng(7)
    lower, upper = model.sampling_range()
    farthest = 0.0
    for _ in range(2000):
        q = rng.uniform(lower, upper)
        for capsule, _ in link_capsules(model, moving, q):
            ends = max(np.linalg.norm(capsule.a), np.linalg.norm(capsule.b))
            farthest = max(farthest, ends + capsule.radius)
    assert farthest <= reach
    assert farthest > 0.6 * reach  # a bound, not a wild one (Chula 2: 0.79 of 1.17 m)


def test_an_obstacle_just_beyond_the_reach_is_clear_of_every_link():
    """A sphere just beyond reach + margin: coal finds every moving link farther from it
    than the margin at random joint positions (the reason it may be left out)."""
    model = planner.load_robot(CHULA2).model
    geo = model_geometry(model)
    reach = arm_reach(model, geo.shapes, geo.moving)
    margin = 0.005
    rng = np.random.default_rng(3)
    lower, upper = model.sampling_range()
    moving = [geo.shapes[k] for k in geo.moving]
    for _ in range(300):
        u = rng.normal(size=3)
        u /= np.linalg.norm(u)
        ball = Sphere(tuple((reach + margin + 0.05 + 1e-6) * u), 0.05)
        q = rng.uniform(lower, upper)
        for capsule, _ in link_capsules(model, moving, q):
            assert coal_distance(capsule, ball) > margin


# -- via points at a stop of the range ---------------------------------------------

def test_a_via_point_at_the_quills_upper_stop_is_passed_at_rest(tmp_path, capsys):
    """The quill (d3) rises to its upper stop (0 m) at the second of three via points:
    the plan passes it at rest there, and no exported row leaves the range (it was
    refused after 6 mesh rounds and some 3900 IPOPT iterations: with a free velocity
    there, the interpolant went past the stop, by 1.2e-8 of the half-range)."""
    path = scenario_file(tmp_path, "start: {positions: [0, 0, -0.1, 0, 0]}\n" + GOAL
                         + "via:\n  - {positions: [0.5, -0.3, -0.05, 0.3, 0.2]}\n"
                         "  - {positions: [0.8, -0.5, 0.0, 0.5, 0.3]}\n"
                         "  - {positions: [1.1, -0.7, -0.05, 0.7, 0.4]}\n"
                         "collocation: {intervals: 24}\n")
    status, _, err = run(["plan", path, "--out", tmp_path / "out", "--no-animation", "-q"],
                         capsys)
    assert status == 0, err
    data = planner.read_trajectory_json(tmp_path / "out" / "trajectory.json")
    d3 = np.array([p[2] for p in data["positions"]])
    assert d3.max() <= 0.0 and d3.max() > -1e-3  # it reaches the stop, never past it
    table = np.genfromtxt(tmp_path / "out" / "trajectory.csv", delimiter=",", names=True)
    assert table["pos_d3"].max() <= 0.0


# -- many obstacles -----------------------------------------------------------------

def test_thousands_of_far_obstacles_are_counted_in_one_short_line(tmp_path, capsys):
    path = scenario_file(tmp_path, START + GOAL + "obstacles:\n"
                         "  - {center: [0.40, 0.05, 0.05], radius: 0.05, name: ball}\n"
                         + far_spheres(3000))
    status, out, err = run(["check", path], capsys)
    assert status == 0, err
    assert out.count("\n") == 1 and len(out) < 1000, len(out)
    assert "1 obstacles kept 0.005 m clear: sphere 'ball'" in out
    assert "3000 obstacles out of reach of every link" in out


def test_far_obstacles_change_nothing_in_the_plan(tmp_path, capsys):
    """The pick-and-place ball with 400 far spheres plans the very motion planned with
    the ball alone; the files say how many were left out, and coal finds the motion far
    from each of them."""
    base = (ROOT / "scenarios" / "pick_and_place.yaml").read_text(encoding="utf-8")
    base = base.replace("../models/", f"{ROOT}/models/")
    assert base.rstrip().endswith("avoided")  # the obstacles come last: far ones follow
    alone = tmp_path / "alone.yaml"
    alone.write_text(base, encoding="utf-8")
    crowded = tmp_path / "crowded.yaml"
    crowded.write_text(base + far_spheres(400, 3.0), encoding="utf-8")
    results = {}
    for path in (alone, crowded):
        status, _, err = run(["plan", path, "--out", tmp_path / path.stem, "--intervals",
                              "16", "--no-animation", "-q"], capsys)
        assert status == 0, err
        results[path.stem] = planner.read_trajectory_json(
            tmp_path / path.stem / "trajectory.json")
    a, c = results["alone"]["meta"], results["crowded"]["meta"]
    assert c["duration"] == a["duration"] and c["obstacles"] == a["obstacles"]
    assert (a["obstacles_out_of_reach"], c["obstacles_out_of_reach"]) == (0, 400)
    report = (tmp_path / "crowded" / "report.txt").read_text(encoding="utf-8")
    assert "400 obstacles out of reach of every link: left out" in report
    problem = planner.load_scenario(crowded)
    assert len(problem.obstacles) == 1 and len(problem.far_obstacles) == 400
    shapes = [s for s in model_link_shapes(problem.robot.model) if s.link > 0]
    for q in results["crowded"]["positions"][::5]:
        for capsule, _ in link_capsules(problem.robot.model, shapes, q):
            for far in problem.far_obstacles[::20]:
                assert coal_distance(capsule, far) > problem.clearance


def test_with_every_obstacle_out_of_reach_the_links_are_still_kept_apart(tmp_path, capsys):
    """Obstacles all beyond reach: every one is left out (counted), and the
    self-collision pairs are still planned and checked (the files' closest pairs name
    them), since they do not ride on any obstacle."""
    path = scenario_file(tmp_path, START + GOAL + "collocation: {intervals: 16}\n"
                         "obstacles:\n" + far_spheres(5))
    status, out, err = run(["check", path], capsys)
    assert status == 0, err
    assert "obstacles kept" not in out and "5 obstacles out of reach" in out
    status, _, err = run(["plan", path, "--out", tmp_path / "out", "--no-animation", "-q"],
                         capsys)
    assert status == 0, err
    meta = planner.read_trajectory_json(tmp_path / "out" / "trajectory.json")["meta"]
    assert meta["obstacles_out_of_reach"] == 5 and meta["obstacles"] == []
    pairs = [c["pair"] for c in meta["clearance"]["closest"] if c["obstacle"] == "self"]
    assert pairs and meta["clearance"]["minimum"] > meta["clearance"]["margin"]
    report = (tmp_path / "out" / "report.txt").read_text(encoding="utf-8")
    assert "self: link" in report and "5 obstacles out of reach" in report


# The PUMA 560 folded at the elbow: its forearm ('link 3 d4') runs through the base
# post, 0.06 m deep by coal (the test below checks it), from a start clear of it. The
# scenarios below list one obstacle far out of reach: the links are kept apart with any
# obstacle given, none of them kept (without any, they are not checked).
FAR_BALL = "obstacles: [{center: [5, 5, 0], radius: 0.1}]\n"
PUMA_START = [-0.511, -0.572, -2.497, 2.963, 0.532, -2.465]
PUMA_FOLDED = [-0.511, -0.572, -3.697, 2.963, 0.532, -2.465]


def puma_capsules(q) -> dict[str, Capsule]:
    """The PUMA 560's base post and forearm capsules at ``q``, placed by the DH table in
    numpy (tests/test_obstacles.py)."""
    model = planner.load_robot(PUMA).model
    shapes = [s for s in model_link_shapes(model) if s.name in ("link 0 post", "link 3 d4")]
    placed = link_capsules(model, shapes, np.asarray(q, float))
    return {s.name: capsule for s, (capsule, _) in zip(shapes, placed, strict=True)}


def test_a_fixed_path_through_the_arm_itself_is_refused_with_obstacles_out_of_reach(
        tmp_path, capsys):
    """A retiming path whose waypoint folds the PUMA's forearm into its base post, every
    obstacle out of reach: refused (exit 3) naming the pair, nothing written."""
    folded = puma_capsules(PUMA_FOLDED)
    assert coal_distance(folded["link 0 post"], folded["link 3 d4"]) < -0.05
    clear = puma_capsules(PUMA_START)
    assert coal_distance(clear["link 0 post"], clear["link 3 d4"]) > 0.05
    path = tmp_path / "fold.yaml"
    path.write_text(f"robot: {PUMA}\nmethod: retime\nstart: {{positions: {PUMA_START}}}\n"
                    f"path: [{PUMA_FOLDED}]\ngoal: {{positions: {PUMA_START[:5] + [0.0]}}}\n"
                    + FAR_BALL, encoding="utf-8")
    status, out, err = run(["plan", path, "--out", tmp_path / "out", "--no-animation", "-q"],
                           capsys)
    assert status == 3, (out, err)
    assert "collides" in err and "link 3 d4" in err and "link 0 post" in err, err
    assert not (tmp_path / "out").exists()


def test_a_tool_target_reached_only_through_the_post_is_not_planned(tmp_path, capsys):
    """A PUMA tool target next to its base post, every obstacle out of reach: the
    configurations that reach it put the forearm in the post (a plan that ignored the
    self pairs ended 13 mm inside it), so the plan fails (exit 3), saying which pair is
    in the way."""
    path = tmp_path / "tuck.yaml"
    path.write_text(f"robot: {PUMA}\nstart: {{positions: [2.248, 3.316, -0.367, 0.983, "
                    "0.605, -1.177]}\ngoal: {tool_position: [0.1967, -0.0052, 0.2838]}\n"
                    "collocation: {intervals: 20}\n" + FAR_BALL, encoding="utf-8")
    status, _, err = run(["plan", path, "--out", tmp_path / "out", "--no-animation", "-q"],
                         capsys)
    assert status == 3, err
    assert "puts link 0 post with link 3 d4 within the clearance margin" in err, err
    assert not (tmp_path / "out").exists()


def test_a_via_point_inside_the_arm_itself_is_refused_with_obstacles_out_of_reach(
        tmp_path, capsys):
    """A via point that puts the PUMA's forearm in its base post, every obstacle out of
    reach: an input error at that via point, naming the pair (exit 2), at ``check`` and
    ``plan``."""
    path = tmp_path / "fold.yaml"
    path.write_text(f"robot: {PUMA}\nstart: {{positions: {PUMA_START}}}\nvia:\n"
                    f"  - {{positions: {PUMA_FOLDED}}}\n"
                    f"goal: {{positions: {PUMA_START[:5] + [0.0]}}}\n" + FAR_BALL,
                    encoding="utf-8")
    for word in ("check", "plan"):
        status, _, err = run([word, path, *(["--out", tmp_path / "out"]
                                           if word == "plan" else [])], capsys)
        assert status == 2, err
        assert re.match(r"^planner: error: \S+fold\.yaml:4:\d+: via\[0\]\.positions: the "
                        r"via\[0\] is in collision: link 0 post with link 3 d4", err), err
    assert not (tmp_path / "out").exists()


def test_more_obstacles_within_reach_than_the_cap_is_refused_before_any_work(tmp_path,
                                                                             capsys):
    count = MAX_OBSTACLES + 1
    balls = "".join(f"  - {{center: [0.5, 0.5, {0.01 * i:.2f}], radius: 0.004}}\n"
                    for i in range(count))
    path = scenario_file(tmp_path, START + GOAL + "obstacles:\n" + balls
                         + far_spheres(100))
    for word in ("check", "plan"):
        status, out, err = run([word, path, *(["--out", tmp_path / "out"]
                                              if word == "plan" else [])], capsys)
        assert status == 2 and out == ""
        assert re.match(rf"^planner: error: \S+s\.yaml:4:1: obstacles: {count} of the "
                        rf"{count + 100} obstacles lie within reach of the arm .* at most "
                        rf"{MAX_OBSTACLES} are accepted", err), err
    assert not (tmp_path / "out").exists()


# -- the base ---------------------------------------------------------------------

def test_an_obstacle_inside_the_base_post_is_refused_and_coal_agrees(tmp_path, capsys):
    stool = Sphere((0.0, 0.12, 0.2), 0.1)
    post = next(s for s in model_link_shapes(planner.load_robot(CHULA2).model)
                if s.name == "link 0 post")
    assert coal_distance(Capsule(post.a, post.b, post.radius), stool) < 0
    path = scenario_file(tmp_path, START + GOAL + "obstacles:\n"
                         "  - {center: [0.0, 0.12, 0.2], radius: 0.1, name: stool}\n")
    for word in ("check", "plan"):
        status, _, err = run([word, path, *(["--out", tmp_path / "out"]
                                           if word == "plan" else [])], capsys)
        assert status == 2
        assert re.match(r"^planner: error: \S+s\.yaml:5:5: obstacles\[0\]: intersects the "
                        r"base's shape 'link 0 post' \(0\.02 m deep\)", err), err
    assert not (tmp_path / "out").exists()


def test_a_table_the_base_stands_on_is_accepted(tmp_path, capsys):
    path = scenario_file(tmp_path, START + GOAL + "obstacles:\n"
                         "  - {point: [0, 0, 0], normal: [0, 0, 1], name: table}\n")
    status, out, err = run(["check", path], capsys)
    assert status == 0, err
    assert "half-space 'table'" in out


def test_planner_info_says_which_shapes_are_fixed(capsys):
    status, out, _ = run(["info", CHULA2], capsys)
    assert status == 0
    fixed = [line for line in out.splitlines() if "(fixed: no joint moves it)" in line]
    assert [line.split(":")[0].strip() for line in fixed] == ["link 0 post"]


# -- a start at the margin ------------------------------------------------------------

# Chula 2 with its quill down (d3 = -0.25 m): link 5 and the quill's end lie 0.15 m high,
# radius 0.04 m, so 5 mm above the top (z = 0.105 m) of this box, by the exact distance.
LIFT = ("start: {positions: [0, 0, -0.25, 0, 0]}\n"
        "goal: {positions: [0, 0, 0, 0, 0]}\n"
        "obstacles:\n  - {center: [0.6, 0, 0.055], size: [0.2, 0.2, 0.1], name: part}\n"
        "clearance: 0.005\ncollocation: {intervals: 30}\n")


def test_a_start_exactly_at_the_margin_plans(tmp_path, capsys):
    path = scenario_file(tmp_path, LIFT)
    problem = planner.load_scenario(path)
    model = problem.robot.model
    shapes = [s for s in model_link_shapes(model) if s.link > 0]
    exact = min(coal_distance(c, problem.obstacles[0])
                for c, _ in link_capsules(model, shapes, problem.start.positions))
    assert abs(exact - 0.005) < 1e-12  # coal: the start is at the margin
    status, out, err = run(["check", path], capsys)
    assert status == 0, err
    status, _, err = run(["plan", path, "--out", tmp_path / "out", "--no-animation",
                          "--rate", "1000", "-q"], capsys)
    assert status == 0, err
    traj = planner.read_trajectory_json(tmp_path / "out" / "trajectory.json")
    lowest = min(coal_distance(c, problem.obstacles[0]) for q in traj["positions"]
                 for c, _ in link_capsules(model, shapes, q))
    assert lowest >= 0.005 - 1e-4, lowest  # every millisecond, within the check's 0.1 mm
    assert any("the start lies at the margin" in n for n in traj["meta"]["notes"])


def test_a_path_retimed_from_a_start_exactly_at_the_margin_is_accepted(tmp_path, capsys):
    """The retiming certifies its path by the exact distances, as the check between points
    does: the box's smoothed distance (4.66 mm) would refuse the start."""
    body = LIFT.replace("collocation: {intervals: 30}\n", "method: retime\npath:\n"
                        "  - [0, 0, -0.25, 0, 0]\n  - [0.3, 0, -0.2, 0, 0]\n"
                        "  - [0, 0, 0, 0, 0]\n")
    path = scenario_file(tmp_path, body)
    problem = planner.load_scenario(path)
    model = problem.robot.model
    shapes = [s for s in model_link_shapes(model) if s.link > 0]
    status, _, err = run(["check", path], capsys)
    assert status == 0, err
    status, out, err = run(["plan", path, "--out", tmp_path / "out", "--no-animation",
                            "--rate", "1000"], capsys)
    assert status == 0, err
    traj = planner.read_trajectory_json(tmp_path / "out" / "trajectory.json")
    lowest = min(coal_distance(c, problem.obstacles[0]) for q in traj["positions"]
                 for c, _ in link_capsules(model, shapes, q))
    assert lowest >= 0.005 - 1e-9, lowest
    # the report and the file give the exact distance at the start: at the margin
    assert re.search(r"obstacle 'part': link \S+ \S+, 5\.00 mm at 0 s", out), out
    assert traj["meta"]["clearance"]["minimum"] == pytest.approx(0.005, abs=1e-12)


def test_a_clearance_just_below_the_margin_never_reads_as_the_margin(monkeypatch):
    from planner.constraints.clearance import CLEARANCE
    from planner.geometry import motion
    from planner.geometry.summary import ClosestApproach

    below = ClosestApproach("obstacle 'part'", "link 5 a vs obstacle 'part'", 0.0049996,
                            0.1, 3)
    above = ClosestApproach("self", "link 1 a vs link 3 d", 0.0050004, 0.2, 4)
    summary = motion.MotionClearance(0.005, np.zeros(1), np.zeros(1), [below, above])
    monkeypatch.setattr(motion, "motion_clearance", lambda problem, trajectory: summary)

    class Result:
        problem = None
        trajectory = None

    lines = CLEARANCE.report_lines(Result())
    assert "  obstacle 'part': link 5 a, 4.9996 mm at 0.1 s" in lines, lines
    assert "  self: link 1 a vs link 3 d, 5.00 mm at 0.2 s" in lines, lines


def test_a_start_inside_the_margin_is_refused_with_numbers_that_differ(tmp_path, capsys):
    path = scenario_file(tmp_path, LIFT.replace("0.055]", "0.05501]"))
    status, _, err = run(["check", path], capsys)
    assert status == 2
    m = re.search(r"start\.positions: the start is closer than the clearance margin: "
                  r"link \S+ \S+ with obstacle 'part' \(clearance (\S+) m, margin (\S+) m\)",
                  err)
    assert m, err
    assert m.group(1) != m.group(2) and abs(float(m.group(1)) - 0.00499) < 1e-9


def test_numbers_that_differ_are_printed_until_they_read_differently():
    assert distinct_figures(0.004999999999999984, 0.005) == ("0.00499999999999998", "0.005")
    assert distinct_figures(0.00495, 0.005) == ("0.00495", "0.005")
    assert distinct_figures(0.005, 0.005) == ("0.005", "0.005")
    for value in np.random.default_rng(1).uniform(0, 0.01, 200):
        a, b = distinct_figures(float(value), 0.005)
        assert (a != b) == (float(value) != 0.005) and float(a) == pytest.approx(value, rel=1e-3)


# -- sweeps -------------------------------------------------------------------------

def sweep_file(folder: Path, vary: str, mode: str = "product") -> Path:
    (folder / "base.yaml").write_text(f"robot: {CHULA2}\n" + START + GOAL, encoding="utf-8")
    path = folder / "grid.yaml"
    path.write_text(f"scenario: base.yaml\nmode: {mode}\nvary:\n{vary}", encoding="utf-8")
    return path


def test_a_sweep_of_too_many_cases_is_refused_before_any_case_is_made(tmp_path, capsys,
                                                                      monkeypatch):
    values = ", ".join(f"{0.5 + 0.005 * i:.3f}" for i in range(100))
    path = sweep_file(tmp_path, f"  payload.mass: [{values}]\n"
                                f"  limits.velocity_scale: [{values}]\n"
                                f"  limits.effort_scale: [{values}]\n")
    made = []
    monkeypatch.setattr("planner.sweeps.spec.Sweep.case",
                        lambda self, i: made.append(i))  # no case may be made
    for word in ("check", "sweep"):
        argv = [word, path, *(["--out", tmp_path / "out"] if word == "sweep" else [])]
        status, out, err = run(argv, capsys)
        assert status == 2 and out == ""
        assert re.match(rf"^planner: error: \S+grid\.yaml:3:1: vary: gives 1000000 cases "
                        rf"\(100 x 100 x 100\); at most {MAX_CASES} are accepted", err), err
    assert made == [] and not (tmp_path / "out").exists()


@pytest.mark.parametrize("mode", ["product", "zip"])
def test_the_cases_made_one_at_a_time_are_the_combinations_in_order(tmp_path, mode):
    vary = ("  payload.mass: [0.0, 0.5, 1.0]\n  limits.velocity_scale: [1.0, 0.9, 0.8]\n"
            if mode == "zip" else
            "  payload.mass: [0.0, 0.5, 1.0]\n  limits.velocity_scale: [1.0, 0.9]\n"
            "  limits.effort_scale: [1.0, 0.8, 0.6, 0.4]\n")
    sw = read_sweep(sweep_file(tmp_path, vary, mode))
    columns = [sw.values[k] for k in sw.keys]
    expected = (list(zip(*columns, strict=True)) if mode == "zip"
                else list(itertools.product(*columns)))
    made = [sw.case(i) for i in range(sw.size)]
    assert [tuple(c.values.values()) for c in made] == expected
    assert [c.data["payload"]["mass"] for c in made] == [e[0] for e in expected]


def test_reading_a_sweep_shows_its_progress():
    """A terminal shows how many cases are read while nothing is solved yet."""
    import io

    stream = io.StringIO()
    bar = SweepProgress(stream, live=True, min_interval=0.0)
    bar.validating(Counts(total=400, done=100, failed=0, resumed=0, elapsed=2.0,
                          phase="validating"))
    shown = stream.getvalue()
    assert "checking [" in shown and "100/400 cases read" in shown and "50 cases/s" in shown


def test_a_sweep_whose_cases_fail_still_exits_0(tmp_path, capsys):
    """docs/sweep-format.md: exit 0 when the sweep ran, a failed case being a row of the
    table."""
    path = sweep_file(tmp_path, "  goal: [{tool_position: [3.0, 0.0, 0.4]}, "
                                "{tool_position: [0.0, 3.0, 0.4]}]\n")
    status, _, err = run(["sweep", path, "--out", tmp_path / "out", "--workers", "1", "-q"],
                         capsys)
    assert status == 0, err
    rows = (tmp_path / "out" / "results.csv").read_text(encoding="utf-8").splitlines()
    assert len(rows) == 3 and all(",false,unreachable," in r for r in rows[1:]), rows


# -- long lists -----------------------------------------------------------------------

@pytest.mark.parametrize("where", ["goal.positions", "obstacles", "path[1]"])
def test_a_list_too_long_is_named_by_its_key(tmp_path, capsys, where):
    many = MAX_LIST_LENGTH + 1
    if where == "goal.positions":
        body = START + "goal: {positions: [" + ", ".join(["0"] * many) + "]}\n"
        at = "3:19"
    elif where == "obstacles":
        body = START + GOAL + "obstacles:\n" + far_spheres(many)
        at = "5:3"
    else:
        body = (START + GOAL + "method: retime\npath:\n  - [0.1, 0, 0, 0, 0]\n  - ["
                + ", ".join(["0"] * many) + "]\n")
        at = "7:5"
    path = scenario_file(tmp_path, body)
    status, _, err = run(["check", path], capsys)
    assert status == 2
    assert err.startswith(f"planner: error: {path}:{at}: {where}: the list has more than "
                          f"{MAX_LIST_LENGTH} entries"), err


def test_a_half_space_at_the_margin_reads_as_its_exact_distance(tmp_path, capsys):
    """A wall 5 mm from the tool by the exact distance (the smoothed one is 4.95 mm): the
    start is accepted."""
    wall = HalfSpace((0.675, 0.0, 0.0), (-1.0, 0.0, 0.0), name="wall")
    model = planner.load_robot(CHULA2).model
    shapes = [s for s in model_link_shapes(model) if s.link > 0]
    exact = min(coal_distance(c, wall) for c, _ in link_capsules(model, shapes, np.zeros(5)))
    assert abs(exact - 0.005) < 1e-12
    path = scenario_file(tmp_path, START + GOAL + "obstacles:\n  - {point: [0.675, 0, 0], "
                         "normal: [-1, 0, 0], name: wall}\nclearance: 0.005\n")
    status, _, err = run(["check", path], capsys)
    assert status == 0, err
