"""A self-contained HTML page per motion: meshcat's viewer script inlined, the scene and
the animation embedded as base64 msgpack meshcat commands, no server and no network.

The page creates a ``MeshCat.Viewer``, hands it every command with
``handle_command_bytearray``, aims the orbit controls at the motion's centre and opens the
viewer's animation controls (play, pause, reset, time scrubber). It then sets
``window.plannerAnimation = {viewer, duration, ready: true}`` for scripts and tests.
"""

from __future__ import annotations

import base64
import html
import json
import os
from pathlib import Path

from planner.errors import InputError
from planner.io.files import atomic_write
from planner.problem import Problem
from planner.robot import Robot
from planner.trajectory import Samples, Trajectory
from planner.viz.animation import AnimationScene, build_animation
from planner.viz.markers import CAMERA_FOV, CameraView

_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<link rel="icon" href="data:,">
<style>
body {{ margin: 0; overflow: hidden; font: 13px sans-serif; }}
#meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
#planner-info {{ position: absolute; left: 10px; bottom: 10px; padding: 6px 9px;
  background: rgba(255, 255, 255, 0.8); border-radius: 4px; color: #222;
  pointer-events: none; }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="planner-info">{info} &middot; <span id="planner-time">0.00</span> s
  / {duration:.2f} s &middot; space: play/pause</div>
<script>
{viewer_js}
</script>
<script id="planner-data" type="application/json">{data}</script>
<script>
(function () {{
  "use strict";
  const data = JSON.parse(document.getElementById("planner-data").textContent);
  const viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
  for (const text of data.commands) {{
    const raw = atob(text);
    const bytes = new Uint8Array(raw.length);
    for (let k = 0; k < raw.length; k++) bytes[k] = raw.charCodeAt(k);
    viewer.handle_command_bytearray(bytes);
  }}
  const aspect = window.innerWidth / Math.max(1, window.innerHeight);
  if (aspect < 1) {{  // a narrow window: the horizontal field of view limits the framing
    const v = data.fov * Math.PI / 360, h = Math.atan(Math.tan(v) * aspect);
    const s = Math.sin(v) / Math.sin(h), p = viewer.camera.position, t = data.target;
    p.set(t[0] + s * (p.x - t[0]), t[1] + s * (p.y - t[1]), t[2] + s * (p.z - t[2]));
  }}
  viewer.controls.target.set(data.target[0], data.target[1], data.target[2]);
  viewer.controls.update();
  // A scrub makes the clips playable again: the viewer pauses a clip that reached its
  // end and would otherwise ignore "play" once after the slider has been at the end.
  const seek = viewer.animator.seek.bind(viewer.animator);
  viewer.animator.seek = function (time) {{
    for (const action of this.actions) action.paused = false;
    seek(time);
  }};
  viewer.gui.open();
  const sceneFolder = viewer.gui.__folders["Scene"];
  if (sceneFolder) sceneFolder.close();
  const clock = document.getElementById("planner-time");
  (function tick() {{
    clock.textContent = viewer.animator.time.toFixed(2);
    requestAnimationFrame(tick);
  }})();
  window.addEventListener("keydown", function (e) {{
    if (e.code !== "Space") return;
    e.preventDefault();
    if (viewer.animator.playing) viewer.animator.pause(); else viewer.animator.play();
  }});
  viewer.set_dirty();
  window.plannerAnimation = {{ viewer: viewer, duration: data.duration, ready: true }};
}})();
</script>
</body>
</html>
"""


def viewer_script() -> str:
    """meshcat's viewer bundle (JavaScript) as shipped in the installed meshcat package."""
    from planner.viz._meshcat import viewer_assets

    path = viewer_assets() / "dist" / "main.min.js"
    text = path.read_text(encoding="utf-8")
    if "</script" in text.lower():  # would end the inline <script> element early
        raise RuntimeError(f"{path} contains '</script' and cannot be inlined")
    return text


def encode_command(command) -> str:
    """A meshcat command object as base64 of its msgpack encoding."""
    import umsgpack

    return base64.b64encode(umsgpack.packb(command.lower())).decode("ascii")


def render_page(scene: AnimationScene, *, title: str, info: str) -> str:
    """The HTML text of a page showing ``scene``."""
    data = {
        "commands": [encode_command(c) for c in scene.commands],
        "target": CameraView.y_up(scene.camera.target),
        "fov": CAMERA_FOV,
        "duration": scene.duration,
    }
    text = json.dumps(data, separators=(",", ":")).replace("</", "<\\/")
    return _PAGE.format(title=html.escape(title), info=html.escape(info),
                        duration=scene.duration, viewer_js=viewer_script(), data=text)


def write_animation(motion: Trajectory | Samples, path: str | os.PathLike, *, robot: Robot,
                    problem: Problem | None = None, rate: float | None = None) -> Path:
    """Write a self-contained HTML animation of a motion; it opens from disk, offline.

    Args:
        motion: the trajectory, or samples of it (times from 0 [s], positions (N, n)).
        path: the HTML file to write (its folder is created; the file is replaced whole).
        robot: the arm that moves.
        problem: when given, its targets, via points and obstacles are drawn too.
        rate: animation frames per second [1/s]; default 30. A 5-s motion then takes
            under 1 MB, 0.85 MB of it the viewer's script; the keys and the tool path
            add about 1.5 kB per link frame and second of motion.

    Returns:
        The path written.

    Raises:
        InputError: the motion does not fit the robot, or the rate is not positive.
    """
    path = Path(path)
    scene = build_animation(robot, motion, problem, rate=rate)
    name = problem.name if problem is not None else "motion"
    title = f"{robot.name}: {name}"
    info = f"{robot.name} · {name}"
    page = render_page(scene, title=title, info=info)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return atomic_write(path, page)
    except OSError as exc:
        raise InputError(f"cannot write the animation: {exc.strerror}",
                         file=str(path)) from exc
