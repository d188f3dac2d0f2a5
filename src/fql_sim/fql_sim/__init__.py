"""40x40 grid world with a particle robot and three sonars (core: ROS-free)."""
