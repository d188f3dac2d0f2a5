"""Fuzzy sonar model of the FQL hexapod (ROS-free)."""

from fql_sonar.actions import Action

__all__ = ['Action']
