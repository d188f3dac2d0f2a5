"""The live view's cost: lockstep training steps/s alone, with live_view and a Foxglove
client watching the view's topics, and watching every topic; runs interleaved.

    source ros2_ws/env.sh && python tests/bench/bench_live_view.py [--rounds 2] [--seconds 10]

Target: watching the view slows lockstep training by less than 10%. live_view forwards
at most 30 messages a second of a topic (--max-rate): the counts say what the client got.
"""

import argparse
import asyncio
import subprocess
import sys
import threading
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from bench_ros import exe, lockstep  # noqa: E402  (sets the ROS environment)
from helpers import foxglove_subscribe  # noqa: E402

PORT = 8779
VIEW = {'/map', '/sim/markers', '/learner/stats'}  # the 3D panel (robot, cones, path), a plot


class Viewer:
    """live_view and a client subscribed to every channel, counting what it gets."""

    def __init__(self, topics=None):
        self.topics = topics
        self.view = subprocess.Popen([exe('fql_sim', 'live_view'), '--port', str(PORT)],
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        self.counts, self.stop = {}, threading.Event()
        self.thread = threading.Thread(target=lambda: asyncio.run(self.watch()), daemon=True)
        self.thread.start()

    async def watch(self):
        import websockets

        for _ in range(100):
            try:
                ws = await websockets.connect(f'ws://127.0.0.1:{PORT}',
                                              subprotocols=['foxglove.sdk.v1'])
                break
            except OSError:
                await asyncio.sleep(0.1)
        channels = {}
        async with ws:
            while not self.stop.is_set():
                try:
                    frame = await asyncio.wait_for(ws.recv(), 0.2)
                except TimeoutError:
                    continue
                if isinstance(frame, str):
                    await foxglove_subscribe(ws, frame, channels, self.topics)
                else:
                    topic = channels[int.from_bytes(frame[1:5], 'little')]['topic']
                    self.counts[topic] = self.counts.get(topic, 0) + 1

    def close(self):
        self.stop.set()
        self.thread.join(5)
        self.view.terminate()
        self.view.wait()


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument('--rounds', type=int, default=2)
    p.add_argument('--seconds', type=float, default=10.0)
    args = p.parse_args()
    rates = {'alone': [], 'view': [], 'everything': []}
    for _ in range(args.rounds):
        for mode in rates:
            viewer = None if mode == 'alone' else Viewer(VIEW if mode == 'view' else None)
            try:
                steps_s = lockstep(args.seconds)[0]
            finally:
                if viewer:
                    viewer.close()
            rates[mode].append(steps_s)
            extra = f', client got {viewer.counts}' if viewer else ''
            print(f'{mode:8s} {steps_s:8.1f} steps/s{extra}', flush=True)
    alone, view, everything = (sum(v) / len(v) for v in rates.values())
    print(f'lockstep alone {alone:.1f} steps/s; watching the view (map, markers, '
          f'stats) {view:.1f}: slowdown {100 * (1 - view / alone):.1f}% (target < 10%); '
          f'watching every topic {everything:.1f}: {100 * (1 - everything / alone):.1f}%')


if __name__ == '__main__':
    main()
