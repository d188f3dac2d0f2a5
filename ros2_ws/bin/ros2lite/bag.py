"""ros2 bag record | play | info, on rosbags: rosbag2 version 9 (what Jazzy writes), mcap
or sqlite3 storage, messages stored as the CDR bytes that came over the wire."""

import datetime
import time
from pathlib import Path

import rclpy
import yaml
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from fql_sonar.ros.graph import matching_qos, message_class
from ros2lite.graph import command_node
from ros2lite.topic import absolute

EXTRAS = 'ros2 bag needs the rosbags library: bash ros2_ws/setup.sh --extras'
BAG_VERSION = 9  # rosbag2_storage in Jazzy writes metadata version 9
RECORD_DEPTH = 100  # a slow disk must not drop what a fast publisher sends
NS = 1_000_000_000


def rosbags():
    """The library, imported on use: it is an extra, and the other verbs work without it."""
    try:
        import rosbags.interfaces as interfaces
        import rosbags.rosbag2 as rosbag2
        import rosbags.typesys as typesys
    except ImportError:
        raise RuntimeError(EXTRAS) from None
    return interfaces, rosbag2, typesys


def add_parser(command):
    p = command('bag', 'Various rosbag related sub-commands')
    sub = p.add_subparsers(dest='bag_verb', metavar='verb', required=True)

    rec = sub.add_parser('record', help='Record ROS data to a bag')
    rec.add_argument('topics', nargs='*', help='List of topics to record')
    rec.add_argument('-a', '--all', action='store_true', help='Record all topics')
    rec.add_argument('-o', '--output', help='Destination of the bagfile to create '
                     '(default: rosbag2_YYYY_MM_DD-HH_MM_SS)')
    rec.add_argument('-s', '--storage', choices=['mcap', 'sqlite3'], default='mcap',
                     help="Storage identifier to be used (default: 'mcap')")
    rec.set_defaults(main=record_main)

    play = sub.add_parser('play', help='Play back ROS data from a bag')
    play.add_argument('bag_path', help='Bag to open')
    play.add_argument('-r', '--rate', type=float, default=1.0,
                      help='Rate at which to play back messages (default: 1.0)')
    play.add_argument('--topics', nargs='+', help='Topics to replay (default: all)')
    play.add_argument('-d', '--delay', type=float, default=0.0,
                      help='Sleep duration before play, in seconds (default: 0)')
    play.set_defaults(main=play_main)

    info = sub.add_parser('info', help='Print information about a bag to the screen')
    info.add_argument('bag_path', help='Bag to open')
    info.set_defaults(main=info_main)


def bag_qos(interfaces, qos):
    """rosbags' Qos for an rclpy profile (both carry rmw's enum values)."""
    def span(d):
        sec, nsec = divmod(d.nanoseconds, NS)
        return interfaces.QosTime(sec, nsec)
    return interfaces.Qos(
        interfaces.QosHistory(int(qos.history)), qos.depth,
        interfaces.QosReliability(int(qos.reliability)),
        interfaces.QosDurability(int(qos.durability)), span(qos.deadline), span(qos.lifespan),
        interfaces.QosLiveliness(int(qos.liveliness)), span(qos.liveliness_lease_duration),
        qos.avoid_ros_namespace_conventions)


def rclpy_qos(qos):
    """The profile to play a topic with: the reliability and durability its recorded
    publishers offered (discovery does not carry history or depth: keep last 10)."""
    profile = QoSProfile(depth=10)
    known = {'RELIABLE', 'BEST_EFFORT', 'TRANSIENT_LOCAL', 'VOLATILE'}
    if qos and qos[0].reliability.name in known:
        profile.reliability = ReliabilityPolicy[qos[0].reliability.name]
    if qos and qos[0].durability.name in known:
        profile.durability = DurabilityPolicy[qos[0].durability.name]
    return profile


def record_main(args):
    if bool(args.topics) == args.all:
        raise ValueError('Need to specify either topics to record or -a/--all')
    interfaces, rosbag2, typesys = rosbags()
    store = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
    out = Path(args.output or datetime.datetime.now().strftime('rosbag2_%Y_%m_%d-%H_%M_%S'))
    if out.exists():
        raise ValueError(f"Output folder '{out}' already exists.")
    wanted = {absolute(t) for t in args.topics}
    writer = rosbag2.Writer(out, version=BAG_VERSION,
                            storage_plugin=rosbag2.StoragePlugin[args.storage.upper()])
    writer.open()
    subscribed = {}
    with command_node('rosbag2_recorder') as node:
        try:
            print(f"[INFO] [rosbag2_recorder]: Recording to '{out}'...", flush=True)
            while rclpy.ok():
                for topic, types in node.get_topic_names_and_types():
                    if topic in subscribed or (wanted and topic not in wanted):
                        continue
                    if not node.count_publishers(topic):
                        continue  # its publishers' QoS decides ours: wait for one
                    subscribed[topic] = subscribe(node, writer, store, interfaces, topic,
                                                  types)
                rclpy.spin_once(node, timeout_sec=0.1)
                # ros2 bag's own loop: new topics are looked for every 100 ms
        finally:
            writer.close()
            print(f'[INFO] [rosbag2_recorder]: Wrote {sum(writer.counts.values())} messages '
                  f"on {len(writer.connections)} topics to '{out}'", flush=True)
    return 0


def subscribe(node, writer, store, interfaces, topic, types):
    """A raw subscription that writes what it hears; None (and a warning) if it cannot."""
    if len(types) != 1 or types[0] not in store.types:
        print(f"[WARN] [rosbag2_recorder]: Topic '{topic}' not recorded: type "
              f"{', '.join(types)} is not one a Jazzy install ships", flush=True)
        return None
    qos = matching_qos(node.get_publishers_info_by_topic(topic))
    qos.depth = RECORD_DEPTH
    offered = [bag_qos(interfaces, i.qos_profile) for i in node.get_publishers_info_by_topic(topic)]
    conn = writer.add_connection(topic, types[0], typestore=store, offered_qos_profiles=offered)
    clock = node.get_clock()

    def write(data):
        writer.write(conn, clock.now().nanoseconds, data)

    print(f"[INFO] [rosbag2_recorder]: Subscribed to topic '{topic}'", flush=True)
    return node.create_subscription(message_class(types[0]), topic, write, qos, raw=True)


def open_bag(rosbag2, path):
    try:
        reader = rosbag2.Reader(Path(path))
        reader.open()
    except (rosbag2.ReaderError, OSError) as err:
        raise RuntimeError(f"Could not open '{path}' as a rosbag2 bag: {err}") from None
    return reader


def play_main(args):
    if not args.rate > 0:
        raise ValueError(f'rate must be > 0, got {args.rate}')
    _, rosbag2, _ = rosbags()
    reader = open_bag(rosbag2, args.bag_path)
    wanted = {absolute(t) for t in args.topics or ()}
    conns = [c for c in reader.connections if not wanted or c.topic in wanted]
    with command_node('rosbag2_player') as node:
        pubs = {c.id: node.create_publisher(message_class(c.msgtype), c.topic,
                                            rclpy_qos(c.ext.offered_qos_profiles))
                for c in conns}
        time.sleep(args.delay)
        start = None
        for conn, stamp, data in reader.messages(connections=conns):
            if not rclpy.ok():
                break
            if start is None:
                start = (time.monotonic(), stamp)
            due = start[0] + (stamp - start[1]) / NS / args.rate
            time.sleep(max(0.0, due - time.monotonic()))
            pubs[conn.id].publish(bytes(data))
        time.sleep(0.3)  # let the last reliable messages reach their readers
    reader.close()
    return 0


def info_main(args):
    _, rosbag2, _ = rosbags()
    reader = open_bag(rosbag2, args.bag_path)
    for line in info_lines(reader, Path(args.bag_path)):
        print(line)
    reader.close()
    return 0


def info_lines(reader, path):
    """ros2 bag info's layout, from the bag's metadata."""
    files = sorted(p for p in path.iterdir() if p.name != 'metadata.yaml')
    size = sum(p.stat().st_size for p in path.iterdir())

    def when(ns):
        sec, ms = divmod(ns // 1_000_000, 1000)
        t = datetime.datetime.fromtimestamp(sec)
        return f'{t:%b %d %Y %H:%M:%S}.{ms:03d} ({sec}.{ms:03d})'

    yield ''
    yield f'Files:             {", ".join(p.name for p in files)}'
    yield f'Bag size:          {size / 1024:.1f} KiB'
    meta = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    yield f'Storage id:        {meta["storage_identifier"]}'
    yield f'ROS Distro:        {reader.ros_distro or "unknown"}'
    yield f'Duration:          {reader.duration / NS:.3f}s'
    yield f'Start:             {when(reader.start_time)}'
    yield f'End:               {when(reader.end_time)}'
    yield f'Messages:          {reader.message_count}'
    rows = [f'Topic: {c.topic} | Type: {c.msgtype} | Count: {c.msgcount} | '
            f'Serialization Format: {c.ext.serialization_format}' for c in reader.connections]
    yield 'Topic information: ' + ('\n                   '.join(rows))
    yield 'Service:           0'
    yield 'Service information: '
