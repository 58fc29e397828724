"""The scene and the animation commands: every part drawn where the kinematics puts it,
sizes that follow the model, keyframes equal to the forward kinematics, a small page."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import umsgpack
from dh_reference import dh_frames_numpy

from planner.dh import DHJoint, dh_model
from planner.model import JointLimits, RobotModel
from planner.problem import JointTarget, Problem, ToolTarget
from planner.robot import Robot
from planner.trajectory import Trajectory
from planner.viz import build_animation, model_reach, robot_pieces, show_live, write_animation
from planner.viz.markers import CAMERA_FOV

MAX_PAGE_BYTES = 3_000_000  # the budget for a 5-s motion


def chain_with_tilted_quill() -> Robot:
    """R-P-R with a prismatic joint on a tilted axis, non-zero a and d everywhere, a tool
    offset and a negative approach axis: what neither shipped arm has."""
    def joint(name, jtype, a, alpha, d, lower, upper):
        return DHJoint(name=name, type=jtype, a=a, alpha=alpha, d=d, theta=0.1,
                     limits=JointLimits(lower, upper, 1.0, None, 10.0), mass=1.0,
                     com=(0.0, 0.0, 0.0), inertia=(0.01, 0.01, 0.01, 0.0, 0.0, 0.0))
    offset = np.eye(4)
    offset[:3, 3] = [0.05, 0.0, 0.1]
    return Robot(dh_model(
        "tilted", (joint("j1", "revolute", 0.2, 0.7, 0.3, -2.0, 2.0),
                   joint("j2", "prismatic", 0.1, -0.4, 0.15, 0.05, 0.3),
                   joint("j3", "revolute", 0.25, 0.0, 0.05, -2.0, 2.0)),
        tool_offset=tuple(map(tuple, offset)), tool_axis="-z"))


@pytest.fixture(scope="module", params=["chula2", "puma560", "tilted"])
def arm(request, robots) -> Robot:
    return chain_with_tilted_quill() if request.param == "tilted" else robots[request.param]


def motion(robot: Robot, duration: float = 5.0, seed: int = 0) -> Trajectory:
    """A rest-to-rest quintic through a random interior knot, inside the joint limits."""
    rng = np.random.default_rng(seed)
    lo, hi = robot.model.lower(), robot.model.upper()
    q = lo + (hi - lo) * rng.uniform(0.1, 0.9, size=(3, robot.n))
    qd = np.zeros_like(q)
    qd[1] = (q[2] - q[0]) / duration
    return Trajectory.from_quintic(robot, [0.0, 0.4 * duration, duration], q, qd,
                                   np.zeros_like(q))


def ends(piece, base_T_frame) -> np.ndarray:
    """Base-frame end points (2, 3) of a cylinder piece (meshcat cylinders run along y)."""
    h = piece.geometry.height / 2
    local = np.array([[0, -h, 0, 1], [0, h, 0, 1]], float).T
    return (base_T_frame @ piece.frame_T_piece @ local)[:3].T


def same_segment(a, b, tol=1e-9) -> bool:
    return min(np.abs(a - b).max(), np.abs(a - b[::-1]).max()) < tol


def _posed(arm, q):
    """(link frames from Robot.frames, DH frames from the test's own DH formulas), 0..n."""
    return (np.concatenate([np.eye(4)[None], arm.frames(q)]),
            dh_frames_numpy(arm.model.dh, q))


def test_links_join_consecutive_joint_origins_as_fk_places_them(arm):
    """The d and a segments run DH origin i-1 -> foot -> DH origin i, for any q, posed
    by the link frames (on the axes) and compared with the DH table's own frames."""
    rng = np.random.default_rng(1)
    pieces = robot_pieces(arm.model)
    lo, hi = arm.model.lower(), arm.model.upper()
    for q in lo + (hi - lo) * rng.uniform(size=(4, arm.n)):
        frames, dh = _posed(arm, q)
        for i, j in enumerate(arm.model.dh, start=1):
            o_prev, o_i = dh[i - 1][:3, 3], dh[i][:3, 3]
            foot = o_prev + (j.d + (0 if j.is_revolute else q[i - 1])) * dh[i - 1][:3, 2]
            if j.is_revolute and abs(j.d) > 0:
                d_seg = next(p for p in pieces if p.frame == i - 1 and p.name == "d_segment")
                assert same_segment(ends(d_seg, frames[i - 1]), np.array([o_prev, foot]))
            if abs(j.a) > 0:
                a_seg = next(p for p in pieces if p.frame == i and p.name == "a_segment")
                assert same_segment(ends(a_seg, frames[i]), np.array([foot, o_i]))
            housing = next(p for p in pieces if p.frame == i - 1 and p.name == f"joint_{i}")
            axis = np.diff(ends(housing, frames[i - 1]), axis=0)[0]
            assert np.allclose(np.cross(axis, dh[i - 1][:3, 2]), 0, atol=1e-12)


def test_prismatic_rod_slides_through_its_fixed_sleeve(robots):
    for arm in (robots["chula2"], chain_with_tilted_quill()):
        pieces = robot_pieces(arm.model)
        for i, j in enumerate(arm.model.joints, start=1):
            if j.is_revolute:
                continue
            rod = next(p for p in pieces if p.frame == i and p.name == "rod")
            sleeve = next(p for p in pieces if p.frame == i - 1 and p.name == f"joint_{i}")
            q = np.zeros(arm.n)
            heights = []  # rod and sleeve extents along z_{i-1}, in DH frame i-1
            for value in (j.limits.lower, j.limits.upper):
                q[i - 1] = value
                frames, dh = _posed(arm, q)
                inv = np.linalg.inv(dh[i - 1])
                rod_ends = ends(rod, inv @ frames[i])
                sleeve_ends = ends(sleeve, inv @ frames[i - 1])
                rod_z, sleeve_z = np.sort(rod_ends[:, 2]), np.sort(sleeve_ends[:, 2])
                assert rod_z[0] <= sleeve_z[0] + 1e-12 and rod_z[1] >= sleeve_z[1] - 1e-12
                assert np.allclose(rod_ends[:, :2], 0, atol=1e-12)  # on the axis
                heights.append(rod_z)
            stroke = j.limits.upper - j.limits.lower
            assert np.allclose(heights[1] - heights[0], stroke)
            assert sleeve.geometry.radiusTop > rod.geometry.radiusTop > 0


def scaled(model: RobotModel, k: float) -> RobotModel:
    """Every length of the model times k (its DH table's, rebuilt into a chain)."""
    rows = tuple(dataclasses.replace(
        j, a=k * j.a, d=k * j.d,
        limits=j.limits if j.is_revolute else dataclasses.replace(
            j.limits, lower=k * j.limits.lower, upper=k * j.limits.upper)) for j in model.dh)
    offset = np.array(model.tool_offset)
    offset[:3, 3] *= k
    return dh_model(model.name, rows, tool_offset=tuple(map(tuple, offset)),
                    tool_axis=model.tool_axis)


def dimensions(piece) -> list[float]:
    geo = piece.geometry.lower({})
    keys = ("radius", "radiusTop", "radiusBottom", "height", "width", "depth")
    return [float(geo[k]) for k in keys if k in geo]


def test_every_size_follows_the_model_lengths(arm):
    k = 2.5
    small, large = robot_pieces(arm.model), robot_pieces(scaled(arm.model, k))
    assert model_reach(scaled(arm.model, k)) == pytest.approx(k * model_reach(arm.model))
    assert [(p.frame, p.name) for p in small] == [(p.frame, p.name) for p in large]
    for a, b in zip(small, large, strict=True):
        assert np.allclose(k * np.array(dimensions(a)), dimensions(b)), a.name
        assert np.allclose(k * a.frame_T_piece[:3, 3], b.frame_T_piece[:3, 3]), a.name
        assert np.allclose(a.frame_T_piece[:3, :3], b.frame_T_piece[:3, :3]), a.name


def a_problem(arm: Robot, traj: Trajectory) -> Problem:
    end = arm.fk(traj.evaluate(traj.duration).q[0])
    mid = traj.evaluate(traj.duration / 2).q[0]
    return Problem(robot=arm, start=JointTarget(traj.evaluate(0.0).q[0]),
                   goal=ToolTarget(end[:3, 3], end[:3, :3] @ arm.model.tool_axis_vector),
                   via=(JointTarget(mid),), obstacles=((np.array([0.2, -0.3, 0.4]), 0.08),))


def lowered(scene) -> dict[str, list[dict]]:
    """The scene's commands as the viewer receives them (msgpack round trip), by type."""
    out: dict[str, list[dict]] = {}
    for c in scene.commands:
        cmd = umsgpack.unpackb(umsgpack.packb(c.lower()))
        out.setdefault(cmd["type"], []).append(cmd)
    return out


def test_commands_draw_the_arm_the_problem_and_the_tool_path(arm):
    traj = motion(arm)
    scene = build_animation(arm, traj, a_problem(arm, traj))
    cmds = lowered(scene)
    drawn = {c["path"] for c in cmds["set_object"]}
    for p in robot_pieces(arm.model):
        prefix = "/meshcat/robot/" + ("base" if p.frame == 0 else f"link_{p.frame}")
        assert f"{prefix}/{p.name}" in drawn
    for name in ("start/point", "via_1/point", "goal/point", "goal/axis_head", "obstacle_1"):
        assert f"/meshcat/problem/{name}" in drawn
    assert {"/meshcat/floor/disc", "/meshcat/floor/grid", "/meshcat/path/tool"} <= drawn
    obstacle = next(c for c in cmds["set_object"] if c["path"].endswith("obstacle_1"))
    assert obstacle["object"]["geometries"][0]["radius"] == pytest.approx(0.08)
    line = next(c for c in cmds["set_object"] if c["path"] == "/meshcat/path/tool")
    raw = line["object"]["geometries"][0]["data"]["attributes"]["position"]["array"].data
    path = np.frombuffer(raw, "<f4").reshape(-1, 3)  # column-major (3, N)
    tool = arm.fk_batch(traj.evaluate(scene.t).q)[:, :3, 3]
    assert np.allclose(path, tool, atol=1e-6)


def test_animation_keys_are_the_forward_kinematics_at_the_frame_rate(arm):
    traj = motion(arm, duration=2.3)
    rate = 24.0
    scene = build_animation(arm, traj, rate=rate)
    (anim,) = lowered(scene)["set_animation"]
    assert len(anim["animations"]) == arm.n
    for i, clip in enumerate(anim["animations"], start=1):
        assert clip["path"] == f"/meshcat/robot/link_{i}"
        tracks = {tr["name"]: tr for tr in clip["clip"]["tracks"]}
        times = np.frombuffer(tracks[".position"]["times"].data, "<f4") / clip["clip"]["fps"]
        expected_t = np.append(np.arange(0, 2.3 - 1e-9, 1 / rate), 2.3)
        assert np.allclose(times, expected_t, atol=1e-6)
        pos = np.frombuffer(tracks[".position"]["values"].data, "<f4").reshape(-1, 3)
        quat = np.frombuffer(tracks[".quaternion"]["values"].data, "<f4").reshape(-1, 4)
        for k in range(0, len(times), 7):
            T = arm.frames(traj.evaluate(expected_t[k]).q[0])[i - 1]
            assert np.allclose(pos[k], T[:3, 3], atol=1e-6)
            x, y, z, w = quat[k]
            R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                          [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                          [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
            assert np.allclose(R, T[:3, :3], atol=1e-5)


def test_camera_sees_every_link_origin_of_the_whole_motion(arm):
    traj = motion(arm)
    for center in (True, False):
        scene = build_animation(arm, traj, a_problem(arm, traj), center_camera=center)
        eye, target = scene.camera.position, scene.camera.target
        forward = (target - eye) / np.linalg.norm(target - eye)
        right = np.cross(forward, [0, 0, 1])
        right /= np.linalg.norm(right)
        up = np.cross(right, forward)
        rel = np.vstack([scene.frames[:, :, :3, 3].reshape(-1, 3), scene.tool]) - eye
        depth = rel @ forward
        half = np.tan(np.radians(CAMERA_FOV) / 2)  # square view: both axes this wide
        assert np.all(depth > 0)
        assert np.all(np.abs(rel @ right) / depth < half)
        assert np.all(np.abs(rel @ up) / depth < half)


def test_page_is_self_contained_and_small(tmp_path, chula2):
    import meshcat

    traj = motion(chula2, duration=5.0)
    path = write_animation(traj, tmp_path / "sub" / "animation.html", robot=chula2,
                           problem=a_problem(chula2, traj))
    text = path.read_text(encoding="utf-8")
    bundle = (meshcat.viewer_assets_path() + "/dist/main.min.js")
    assert open(bundle, encoding="utf-8").read() in text
    assert path.stat().st_size < MAX_PAGE_BYTES
    assert "<script src" not in text and "fetch(" not in text.split("</script>", 1)[1]
    assert [p.name for p in path.parent.iterdir()] == ["animation.html"]


class RecordingWindow:
    def __init__(self):
        self.sent = []

    def send(self, command):
        self.sent.append(command.lower())


def test_show_live_sends_the_same_scene_framed_about_the_base(chula2):
    vis = type("Vis", (), {})()
    vis.window = RecordingWindow()
    traj = motion(chula2)
    scene = show_live(vis, chula2, traj)
    assert vis.window.sent[0] == {"type": "delete", "path": "/meshcat"}
    assert [c["type"] for c in vis.window.sent[1:]] == [c.lower()["type"] for c in scene.commands]
    assert np.allclose(scene.camera.target, 0)


def test_show_live_drives_a_real_meshcat_server_on_loopback(chula2):
    """The scene reaches meshcat's own server (127.0.0.1): the scene it hands back holds
    every object and the animation."""
    import base64
    import re

    import meshcat

    vis = meshcat.Visualizer()
    try:
        assert vis.url().startswith("http://127.0.0.1:")
        scene = show_live(vis, chula2, motion(chula2, duration=1.0))
        page = vis.static_html()
    finally:
        vis.window.server_proc.kill()
        vis.window.server_proc.wait()
    blobs = re.findall(r"octet-binary;base64,([A-Za-z0-9+/=]+)", page)
    held = [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]
    held_paths = {(c["type"], c["path"]) for c in held}
    sent = {(c["type"], c["path"]) for c in lowered(scene).get("set_object", [])}
    assert sent and sent <= held_paths
    assert any(c["type"] == "set_animation" and len(c["animations"]) == chula2.n for c in held)
