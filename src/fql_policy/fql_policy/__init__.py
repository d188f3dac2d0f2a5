"""Fuzzy Q-learning agent and Q-table files (core: ROS-free)."""
