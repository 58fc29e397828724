"""Exporting a plan: trajectory files (CSV, JSON, NPZ), report and logs, written atomically."""

from planner.export.folder import Staging, check_output_folder
from planner.export.outputs import OUTPUT_FILES, write_outputs
from planner.io.trajectory_files import csv_header, read_trajectory_json, time_from_start

__all__ = [
    "OUTPUT_FILES",
    "Staging",
    "check_output_folder",
    "csv_header",
    "read_trajectory_json",
    "time_from_start",
    "write_outputs",
]
