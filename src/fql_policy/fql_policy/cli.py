"""Command-line options shared by `train` and `evaluate`."""

import argparse

from fql_sim.world import WorldConfig


def add_world_options(parser):
    g = parser.add_argument_group('map')
    g.add_argument('--map', dest='map_path', help='a fixed map: .npy or text of 0/1 rows')
    g.add_argument('--clusters', type=int, default=WorldConfig.clusters,
                   help='obstacle blobs per random map (default %(default)s)')
    g.add_argument('--cluster-radius', type=float, default=WorldConfig.cluster_radius,
                   help='blob radius in cells (default %(default)s)')
    g.add_argument('--density', type=float, default=WorldConfig.density,
                   help='fill probability inside a blob (default %(default)s)')
    g.add_argument('--new-map-each-episode', action='store_true',
                   help='draw a new random map at every reset')


def world_config(args, **overrides):
    return WorldConfig(
        map_path=args.map_path,
        clusters=args.clusters,
        cluster_radius=args.cluster_radius,
        density=args.density,
        new_map_on_reset=args.new_map_each_episode,
        **overrides,
    )


def positive_int(text):
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f'must be >= 1, got {value}')
    return value
