"""The emulated body's true pose on a topic, for tests and for judging the driver's
odometry: nav_msgs/Odometry on `true_pose`, the room's fixed frame `map` to `base_link`
(REP 105), where the driver's `odom` starts wherever the robot was switched on."""

import rclpy
from nav_msgs.msg import Odometry

from fql_sonar.ros.odometry import BASE_FRAME, ODOM_QOS, odometry_message

TRUE_POSE_TOPIC = 'true_pose'
MAP_FRAME = 'map'


class TruePose:
    def __init__(self):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('emulator', context=self.context)
        self.pub = self.node.create_publisher(Odometry, TRUE_POSE_TOPIC, ODOM_QOS)

    def publish(self, x, y, heading):
        msg = odometry_message(self.node.get_clock().now().to_msg(), x, y, heading)
        msg.header.frame_id, msg.child_frame_id = MAP_FRAME, BASE_FRAME
        self.pub.publish(msg)

    def close(self):
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
