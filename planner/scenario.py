"""``planner.scenario``, kept for older scripts: the scenario reader is
:mod:`planner.io.scenario`."""

from planner.io.scenario import is_scenario, load_scenario, read_scenario, with_options

__all__ = ["is_scenario", "load_scenario", "read_scenario", "with_options"]
