"""Reading and writing files: the one layer that knows about YAML and JSON.

- :mod:`planner.io.yaml_reader`: YAML 1.2 with line numbers; a typed reader whose errors
  name file, line, column and key; :func:`~planner.io.yaml_reader.read_fields` maps a
  mapping onto a dataclass whose fields declare their schema (:mod:`planner.options`).
- :mod:`planner.io.model_file`: robot model files into :class:`~planner.model.RobotModel`.
- :mod:`planner.io.scenario` and :mod:`planner.io.targets`: scenario files into a
  :class:`~planner.problem.Problem`.
- :mod:`planner.io.trajectory_files`: ``trajectory.csv``, ``.json`` and ``.npz``, and the
  one ``trajectory.json`` reader.
- :mod:`planner.io.files`: :func:`~planner.io.files.atomic_write`, the one way a file is
  written whole or not at all (the animation, the URDF export, the sweep table).

The core (model, dynamics, problem, solvers, trajectory) never imports this package.
"""

from planner.io.model_file import load_model, load_robot
from planner.io.scenario import load_scenario, read_scenario, with_options
from planner.io.trajectory_files import read_trajectory_json

__all__ = ["load_model", "load_robot", "load_scenario", "read_scenario",
           "read_trajectory_json", "with_options"]
