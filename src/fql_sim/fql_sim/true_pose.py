"""The emulated body's true pose on a topic, for tests and for judging the driver's
odometry: nav_msgs/Odometry on `true_pose`, the room's fixed frame `map` to `base_link`
(REP 105), where the driver's `odom` starts wherever the robot was switched on. A room
from a ROS map is in that map's frame: its origin is added."""

import rclpy
from nav_msgs.msg import Odometry

from fql_sonar.ros.odometry import BASE_FRAME, ODOM_QOS, odometry_message

TRUE_POSE_TOPIC = 'true_pose'
MAP_FRAME = 'map'


class TruePose:
    def __init__(self, origin=(0.0, 0.0)):
        """origin: where the room's (0, 0) lies in the map frame (a ROS map's origin)."""
        self.origin = origin
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('emulator', context=self.context)
        self.pub = self.node.create_publisher(Odometry, TRUE_POSE_TOPIC, ODOM_QOS)

    def publish(self, x, y, heading):
        msg = odometry_message(self.node.get_clock().now().to_msg(), x + self.origin[0],
                               y + self.origin[1], heading)
        msg.header.frame_id, msg.child_frame_id = MAP_FRAME, BASE_FRAME
        self.pub.publish(msg)

    def close(self):
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
