from fql_policy.indoor_report import seeds_meeting_targets


def row(family, mode, seed, survival, forward):
    return {'family': family, 'mode': mode, 'seed': seed, 'survival_rate': survival,
            'forward_fraction': forward}


def test_a_seed_meets_the_targets_only_on_every_random_family():
    seeds = [row('random, 8 blobs', 'robot', 0, 0.96, 0.6),
             row('random, 14 blobs', 'robot', 0, 0.95, 0.5),  # on the bounds: met
             row('random, 8 blobs', 'robot', 1, 1.0, 0.7),
             row('random, 14 blobs', 'robot', 1, 0.94, 0.7),  # survives too seldom
             row('corridors', 'robot', 0, 0.5, 0.1),  # not a random family
             row('random, 8 blobs', 'alone', 0, 0.9, 0.39),
             row('random, 8 blobs', 'alone', 1, 0.9, 0.4)]
    assert seeds_meeting_targets(seeds) == {'robot': (1, 2), 'alone': (1, 2)}
