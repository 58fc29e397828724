"""Visualisation with meshcat: the arm drawn from its DH model, the planned motion as an
animation, either in a self-contained offline HTML page (:func:`write_animation`) or in a
live viewer (:func:`show_live`). Nothing in the planner's core imports this package.
"""

from planner.viz._meshcat import scene_modules

with scene_modules():  # meshcat's scene modules without its live viewer
    from planner.viz.animation import AnimationScene, build_animation, show_live
    from planner.viz.html import write_animation
    from planner.viz.scene import SceneSizes, model_reach, robot_pieces

__all__ = [
    "AnimationScene",
    "SceneSizes",
    "build_animation",
    "model_reach",
    "robot_pieces",
    "show_live",
    "write_animation",
]
