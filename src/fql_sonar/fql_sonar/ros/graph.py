"""Reading a running graph: message classes by type name, and a QoS that every publisher
of a topic can serve (the ros2 subset's echo, hz and bag record, and live_view)."""

import importlib

from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy


def message_class(type_name):
    """'sensor_msgs/msg/Range' (or 'sensor_msgs/Range') -> the class."""
    parts = type_name.split('/')
    if len(parts) == 2:
        parts = [parts[0], 'msg', parts[1]]
    if len(parts) != 3 or not all(parts):
        raise RuntimeError(f"The passed message type '{type_name}' is invalid")
    try:
        return getattr(importlib.import_module(f'{parts[0]}.{parts[1]}'), parts[2])
    except (ImportError, AttributeError) as err:
        raise RuntimeError(f"The passed message type '{type_name}' is invalid") from err


def matching_qos(infos, reliability=None, durability=None):
    """A profile that every publisher in infos (get_publishers_info_by_topic) can serve,
    as ros2 topic echo picks it; reliability and durability ('reliable', 'volatile', ...)
    override."""
    qos = QoSProfile(depth=10)
    if reliability:
        qos.reliability = ReliabilityPolicy[reliability.upper()]
    elif not infos or any(i.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT
                          for i in infos):
        # With no publisher yet, best effort: it hears a reliable publisher too, where a
        # reliable reader would never hear the best-effort sonar that starts later.
        qos.reliability = ReliabilityPolicy.BEST_EFFORT
    if durability:
        qos.durability = DurabilityPolicy[durability.upper()]
    elif infos and all(i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                       for i in infos):
        qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
    return qos
