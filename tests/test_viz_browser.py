"""The animation page in a real browser: Debian's chromium, headless, WebGL through
SwiftShader, driven by Playwright.

The page opens from disk; every request is intercepted (only the page's own file may
load) and every script error is recorded. At several times the test scrubs the viewer's
time slider, renders the canvas with the arm shown and hidden (floor, targets and path
hidden in both), and checks that each point of the arm's skeleton, from the forward
kinematics at that time and projected through the page's camera, lands on arm pixels,
and that the arm moves. Screenshots go to tests/artifacts/.

Runs wherever /usr/bin/chromium exists; skipped without it unless CI is set, where a
missing browser fails.
"""

from __future__ import annotations

import base64
import io
import os
from pathlib import Path

import numpy as np
import pytest
from dh_reference import dh_frames_numpy

from planner.problem import JointTarget, Problem, ToolTarget
from planner.trajectory import Trajectory
from planner.viz import write_animation
from planner.viz.markers import CAMERA_FOV

CHROMIUM = Path("/usr/bin/chromium")
FLAGS = ["--headless", "--no-sandbox", "--use-angle=swiftshader",
         "--enable-unsafe-swiftshader", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--no-first-run"]
ARTIFACTS = Path(__file__).resolve().parent / "artifacts"
DURATION = 5.0
TIMES = (0.0, 1.5, 3.0, DURATION)  # multiples of the 1/30 s frame period: exact keys
NOT_ARM = (("meshcat", "floor"), ("meshcat", "problem"), ("meshcat", "path"))


def require_browser() -> None:
    if not CHROMIUM.exists():
        if os.environ.get("CI"):
            pytest.fail(f"CI is set but {CHROMIUM} is missing: install Debian's chromium")
        pytest.skip(f"{CHROMIUM} is not installed")


@pytest.fixture(scope="module")
def motion(robots):
    robot = robots["chula2"]
    q0 = np.zeros(robot.n)
    q1 = np.array([1.5, -1.0, -0.15, 1.0, 0.5])
    traj = Trajectory.from_quintic(robot, [0.0, DURATION], [q0, q1], np.zeros((2, robot.n)),
                                   np.zeros((2, robot.n)))
    end = robot.fk(q1)
    problem = Problem(robot=robot, start=JointTarget(q0),
                      goal=ToolTarget(end[:3, 3], end[:3, :3] @ robot.model.tool_axis_vector),
                      obstacles=((np.array([0.35, -0.35, 0.25]), 0.08),), name="demo")
    return robot, traj, problem


@pytest.fixture(scope="module")
def page(motion, tmp_path_factory):
    """The animation page loaded in chromium, with its requests and errors recorded."""
    require_browser()
    from playwright.sync_api import sync_playwright

    robot, traj, problem = motion
    folder = tmp_path_factory.mktemp("browser")
    html = write_animation(traj, folder / "animation.html", robot=robot, problem=problem)
    url = html.resolve().as_uri()
    record = {"requests": [], "errors": [], "websockets": [], "url": url}

    def route(r):
        record["requests"].append(r.request.url)
        r.continue_() if r.request.url == url else r.abort()

    with sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(folder / "profile"), executable_path=str(CHROMIUM), headless=True,
            args=FLAGS, viewport={"width": 960, "height": 640}, service_workers="block")
        try:
            context.route("**/*", route)
            p = context.new_page()
            p.on("pageerror", lambda e: record["errors"].append(f"pageerror: {e}"))
            p.on("console", lambda m: m.type == "error" and record["errors"].append(m.text))
            p.on("websocket", lambda w: record["websockets"].append(w.url))
            p.on("request", lambda r: record["requests"].append(r.url))
            p.goto(url)
            p.wait_for_function("window.plannerAnimation && window.plannerAnimation.ready")
            p.evaluate("plannerAnimation.viewer.animator.pause()")
            yield p, record
        finally:
            context.close()


def canvas(p, arm_visible: bool) -> np.ndarray:
    """The rendered canvas (H, W, 4) uint8, with only the arm (or nothing) shown."""
    from PIL import Image

    shown = [["meshcat", "robot"], arm_visible]
    url = p.evaluate("""([hidden, shown]) => { const v = plannerAnimation.viewer;
        for (const path of hidden) v.set_property(path, "visible", false);
        v.set_property(shown[0], "visible", shown[1]);
        const image = v.capture_image();
        for (const path of hidden) v.set_property(path, "visible", true);
        v.set_property(shown[0], "visible", true);
        v.set_dirty();
        return image; }""", [[list(x) for x in NOT_ARM], shown])
    data = base64.b64decode(url.split(",", 1)[1])
    return np.array(Image.open(io.BytesIO(data)).convert("RGBA"))


def scrub(p, t: float) -> float:
    """Move the viewer's time slider to t [s] (as a user would); the animator's time."""
    return p.evaluate("""t => { const a = plannerAnimation.viewer.animator;
        a.time_scrubber.setValue(t); return a.time; }""", t)


def skeleton(robot, q) -> np.ndarray:
    """Points on the drawn arm's axes at q: every origin, foot and segment midpoint (M, 3)."""
    frames = dh_frames_numpy(robot.model.dh, q)
    points = [frames[0][:3, 3]]
    for i, j in enumerate(robot.model.dh, start=1):
        o_prev, o_i = frames[i - 1][:3, 3], frames[i][:3, 3]
        foot = o_prev + (j.d + (0.0 if j.is_revolute else q[i - 1])) * frames[i - 1][:3, 2]
        points += [(o_prev + foot) / 2, foot, (foot + o_i) / 2, o_i]
    return np.array(points)


def project(p, points: np.ndarray) -> np.ndarray:
    """Pixel (column, row) of base-frame points (M, 3) through the page's camera."""
    return np.array(p.evaluate("""points => { const v = plannerAnimation.viewer;
        const THREE = MeshCat.THREE, el = v.renderer.domElement;
        v.scene.updateMatrixWorld(); v.camera.updateMatrixWorld();
        return points.map(x => { const s = new THREE.Vector3(x[0], x[1], x[2])
            .applyMatrix4(v.scene.matrixWorld).project(v.camera);
            return [(s.x + 1) / 2 * el.width, (1 - s.y) / 2 * el.height]; }); }""",
                               points.tolist()))


def on_mask(mask: np.ndarray, pixels: np.ndarray) -> np.ndarray:
    """Whether each pixel (M, 2), or one of its 8 neighbours (rounding), is set in mask."""
    hits = []
    for c, r in np.rint(pixels).astype(int):
        window = mask[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2]
        hits.append(bool(window.any()))
    return np.array(hits)


def test_page_opens_offline_without_errors(page):
    p, record = page
    assert set(record["requests"]) == {record["url"]}, record["requests"]
    assert record["websockets"] == [] and record["errors"] == []
    renderer = p.evaluate("""() => { const gl = plannerAnimation.viewer.renderer.getContext();
        const ext = gl.getExtension("WEBGL_debug_renderer_info");
        return gl.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : gl.RENDERER); }""")
    print("WebGL renderer:", renderer)
    assert p.evaluate("plannerAnimation.duration") == pytest.approx(DURATION)
    assert p.evaluate("plannerAnimation.viewer.camera.fov") == CAMERA_FOV  # framing assumes it


def test_arm_is_drawn_where_the_kinematics_puts_it_and_moves(page, motion):
    p, record = page
    robot, traj, _ = motion
    ARTIFACTS.mkdir(exist_ok=True)
    empty = canvas(p, arm_visible=False)
    assert np.array_equal(empty, canvas(p, arm_visible=False))  # rendering is repeatable
    masks, points = [], []
    for t in TIMES:
        assert scrub(p, t) == pytest.approx(t)
        mask = np.any(canvas(p, arm_visible=True) != empty, axis=2)
        pixels = project(p, skeleton(robot, traj.evaluate(t).q[0]))
        inside = (pixels >= 0).all(1) & (pixels < [mask.shape[1], mask.shape[0]]).all(1)
        assert inside.all(), f"t = {t}: the camera does not see the whole arm"
        hit = on_mask(mask, pixels)
        assert hit.all(), f"t = {t}: no arm drawn at skeleton points {np.flatnonzero(~hit)}"
        assert mask.mean() < 0.5  # the arm, not the whole picture
        border = np.concatenate([mask[0], mask[-1], mask[:, 0], mask[:, -1]])
        assert not border.any(), f"t = {t}: the arm runs off the picture"
        masks.append(mask)
        points.append(pixels)
        p.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
        p.screenshot(path=str(ARTIFACTS / f"animation_t{t:.1f}.png"))
    for k in range(1, len(TIMES)):
        assert np.any(masks[k] != masks[k - 1]), f"the arm did not move by t = {TIMES[k]}"
    # at the end, parts of the arm are where no part of it was at the start
    assert np.any(~on_mask(masks[0], points[-1]))
    assert record["errors"] == []


def test_a_narrow_window_still_shows_the_whole_arm(page):
    p, record = page
    p.set_viewport_size({"width": 280, "height": 700})
    try:
        p.reload()
        p.wait_for_function("window.plannerAnimation && window.plannerAnimation.ready")
        p.evaluate("plannerAnimation.viewer.animator.pause()")
        empty = canvas(p, arm_visible=False)
        for t in TIMES:
            scrub(p, t)
            mask = np.any(canvas(p, arm_visible=True) != empty, axis=2)
            assert mask.any()
            border = np.concatenate([mask[0], mask[-1], mask[:, 0], mask[:, -1]])
            assert not border.any(), f"t = {t}: the arm runs off a narrow picture"
    finally:
        p.set_viewport_size({"width": 960, "height": 640})
        p.reload()
        p.wait_for_function("window.plannerAnimation && window.plannerAnimation.ready")
        p.evaluate("plannerAnimation.viewer.animator.pause()")
    assert set(record["requests"]) == {record["url"]} and record["errors"] == []


def test_play_pause_and_reset_controls_drive_the_animation(page):
    p, record = page
    scrub(p, 0.0)

    def button(name):  # a button of the viewer's control panel, clicked as a user would
        p.locator(f"li.cr.function span.property-name:text-is('{name}')").click()

    button("play")
    p.wait_for_function("plannerAnimation.viewer.animator.time > 0")
    button("pause")
    paused_at = p.evaluate("plannerAnimation.viewer.animator.time")
    p.evaluate("new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    assert p.evaluate("plannerAnimation.viewer.animator.time") == paused_at
    assert not p.evaluate("plannerAnimation.viewer.animator.playing")
    button("reset")
    assert p.evaluate("plannerAnimation.viewer.animator.time") == 0
    p.keyboard.press("Space")
    p.wait_for_function("plannerAnimation.viewer.animator.playing")
    p.keyboard.press("Space")
    assert not p.evaluate("plannerAnimation.viewer.animator.playing")
    assert record["errors"] == []
