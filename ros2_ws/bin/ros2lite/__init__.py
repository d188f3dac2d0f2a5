"""ros2 run, ros2 topic and ros2 param dump, for installs without ros2cli."""
