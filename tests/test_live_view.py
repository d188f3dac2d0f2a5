"""The live view as Foxglove sees it: a WebSocket client that speaks Foxglove's protocol
subscribes to the sim's topics through live_view and decodes what comes back."""

import asyncio
import socket
import struct

import pytest
from helpers import PARAMS, Probe, foxglove_subscribe, wait_for

websockets = pytest.importorskip('websockets')
typesys = pytest.importorskip('rosbags.typesys')
pytest.importorskip('foxglove')
pytestmark = pytest.mark.ros
STORE = typesys.get_typestore(typesys.Stores.ROS2_JAZZY)
MESSAGE_DATA = 0x01  # Foxglove WebSocket protocol: binary opcode of a message


def free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


async def watch(port, topics, messages, seconds=20.0):
    """Subscribe to topics once advertised; returns {topic: [(schema name, payload)]}
    once each has `messages` messages, or whatever came within `seconds`."""
    got, channels = {t: [] for t in topics}, {}
    async with websockets.connect(f'ws://127.0.0.1:{port}',
                                  subprotocols=['foxglove.sdk.v1']) as ws:
        loop = asyncio.get_running_loop()
        deadline = loop.time() + seconds
        while loop.time() < deadline and any(len(v) < messages for v in got.values()):
            try:
                frame = await asyncio.wait_for(ws.recv(), 0.5)
            except TimeoutError:
                continue
            if isinstance(frame, str):
                await foxglove_subscribe(ws, frame, channels, topics)
            elif frame[0] == MESSAGE_DATA:
                (sub,) = struct.unpack_from('<I', frame, 1)
                c = channels[sub]
                got[c['topic']].append((c['schemaName'], c['encoding'], frame[13:]))
    return got


def test_foxglove_gets_the_sims_messages_decodable_as_ros_2(launch):
    port = free_port()
    launch('fql_sim', 'sim', '--params-file', PARAMS / 'sim.yaml', '-p', 'mode:=realtime',
           '-p', 'rate_hz:=20.0')
    view = launch.plain('fql_sim', 'live_view', '--port', port)
    view.wait_output(f'ws://127.0.0.1:{port}')
    got = asyncio.run(watch(port, ['/sonar/front', '/map', '/sim/markers'], 3))
    assert len(got['/sonar/front']) >= 3 and got['/map'] and len(got['/sim/markers']) >= 3
    for topic, (schema, encoding, payload) in ((t, v[0]) for t, v in got.items()):
        assert encoding == 'cdr', topic
        msg = STORE.deserialize_cdr(bytes(payload), schema)
        if topic == '/sonar/front':
            assert schema == 'sensor_msgs/msg/Range'
            assert msg.header.frame_id == 'sonar_front_link' and msg.max_range > 0
        if topic == '/map':
            assert (msg.info.width, msg.info.height) == (40, 40)


def test_nobody_watching_costs_the_graph_no_subscription(launch):
    port = free_port()
    probe = Probe()
    try:
        launch('fql_sim', 'sim', '--params-file', PARAMS / 'sim.yaml', '-p', 'mode:=realtime',
               '-p', 'rate_hz:=20.0')
        view = launch.plain('fql_sim', 'live_view', '--port', port)
        view.wait_output(f'ws://127.0.0.1:{port}')
        wait_for(lambda: probe.node.count_publishers('/sonar/left') == 1, what='the sim')
        before = probe.node.count_subscribers('/sonar/left')
        assert len(asyncio.run(watch(port, ['/sonar/left'], 2))['/sonar/left']) >= 2
        # The client has gone: live_view drops its subscription again.
        wait_for(lambda: probe.node.count_subscribers('/sonar/left') == before, 10,
                 'the subscription dropped')
        assert before == 0
    finally:
        probe.close()


def test_a_port_in_use_is_a_clear_error(launch):
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        view = launch.plain('fql_sim', 'live_view', '--port', s.getsockname()[1])
        assert view.wait(20) == 1
    assert 'live_view: port' in view.output() and 'Address already in use' in view.output()
