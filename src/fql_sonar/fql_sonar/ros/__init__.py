"""The nodes' shared ROS glue: topics, QoS and message conversions (`messages`), the
parameter table (`params`) and the process life cycle (`lifecycle`). The only part of
fql_sonar that imports rclpy or message types; the rest of the package is the ROS-free
fuzzy model."""
