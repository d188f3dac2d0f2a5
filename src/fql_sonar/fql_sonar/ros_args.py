"""What a node's command line says, read without rcl (ROS-free): rcl parses it only
inside rclpy.init, too late to refuse a file before it is read."""

from pathlib import Path


def params_files(argv):
    """The --params-file paths in a command line's --ros-args sections, in order."""
    files, in_ros = [], False
    for k, arg in enumerate(argv):
        if arg == '--ros-args':
            in_ros = True
        elif arg == '--':
            in_ros = False
        elif in_ros and arg == '--params-file' and k + 1 < len(argv):
            files.append(Path(argv[k + 1]))
    return files
