"""CR-6 hexapod driver: protocols, gait, transport (core: ROS-free)."""
