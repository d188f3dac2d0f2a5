import numpy as np
import pytest

from fql_policy.policies import HAND_RULES
from fql_policy.qtable import load_q_table
from fql_policy.table_search import main, rule_table, score, search


def test_a_rule_table_is_one_for_each_states_action():
    q = rule_table(HAND_RULES)
    assert q.shape == (27, 3) and q.sum() == 27
    assert (q.argmax(axis=1) == HAND_RULES).all()


def test_forward_counts_up_to_the_minimum_only():
    figures = {'mean_steps_before_collision': 500.0, 'forward_fraction': 0.8}
    assert score(figures, 1000, 0.5, 2.0) == 0.5 + 2.0 * 0.5
    figures['forward_fraction'] = 0.25
    assert score(figures, 1000, 0.5, 2.0) == 0.5 + 2.0 * 0.25


def test_coordinate_ascent_finds_a_separable_optimum_and_keeps_each_step():
    target = np.arange(27) % 3
    kept = []
    rules, best = search(lambda r: float((r == target).sum()), np.zeros(27, dtype=int), 3,
                         lambda line: None, kept.append)
    assert (rules == target).all() and best == 27.0
    assert (kept[-1] == target).all()
    assert len(kept) == int((target != 0).sum())  # one improvement per wrong state


def test_the_search_stops_at_the_top_score():
    calls = []
    rules, best = search(lambda r: calls.append(1) or float(r[0] == 2), np.zeros(27, dtype=int),
                         3, lambda line: None, top=1.0)
    assert best == 1.0 and rules[0] == 2
    assert len(calls) == 3  # the start, state 0 -> L, state 0 -> R: then it stops


def test_the_search_stops_when_a_sweep_changes_nothing():
    calls = []
    search(lambda r: calls.append(1) or 0.0, HAND_RULES, 5, lambda line: None)
    assert len(calls) == 1 + 27 * 2  # the start, then one sweep of every alternative


def test_a_small_search_writes_a_table_the_tools_load(tmp_path, capsys):
    out = tmp_path / 'table.yaml'
    main(['--out', str(out), '--episodes', '2', '--steps-per-episode', '20', '--sweeps', '1',
          '--sonar-preset', 'hc_sr04', '--hold-scans', '3'])
    q, meta = load_q_table(out)
    assert meta['fusion'] == 'fql' and sorted(np.unique(q)) == [0.0, 1.0]
    recipe = meta['recipe']  # the world it was searched in
    assert (recipe['sonar_preset'], recipe['cone_deg'], recipe['sonar_hold_scans'],
            recipe['steps_per_episode']) == ('hc_sr04', 30.0, 3, 20)
    assert (meta['episodes'], meta['steps']) == (0, 0)  # the learner refuses a file without
    assert f'wrote {out}' in capsys.readouterr().out


def test_bad_world_options_are_a_clear_error(tmp_path):
    with pytest.raises(SystemExit, match='table_search: '):
        main(['--out', str(tmp_path / 't.yaml'), '--hold-scans', '-1'])
