"""Closed-form motion profiles: baselines and references for the planners."""

from planner.profiles.seven_segment import SevenSegment, seven_segment

__all__ = ["SevenSegment", "seven_segment"]
