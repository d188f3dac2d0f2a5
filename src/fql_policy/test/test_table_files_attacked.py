"""Table files against a local attacker: links planted beside the save path, and forged
recipes whose digest was recomputed."""

import os

import numpy as np
import pytest
import yaml

from fql_policy.qtable import (
    QTableError,
    digest,
    hold_save_path,
    keep_backup,
    load_q_table,
    save_q_table,
)


@pytest.fixture
def victim(tmp_path):
    path = tmp_path / 'victim.txt'
    path.write_text('precious\n')
    return path


def test_a_lock_file_that_is_a_link_is_refused_and_its_target_kept(tmp_path, victim):
    save = tmp_path / 'save'
    save.mkdir()
    (save / '.q.yaml.lock').symlink_to(victim)
    with pytest.raises(QTableError, match=r'lock file .*\.q\.yaml\.lock is a symbolic link'):
        hold_save_path(save / 'q.yaml')
    assert victim.read_text() == 'precious\n'


def test_a_lock_file_that_is_a_fifo_or_a_hard_link_is_refused(tmp_path, victim):
    os.mkfifo(tmp_path / '.a.yaml.lock')
    with pytest.raises(QTableError, match='is not a plain file of its own'):
        hold_save_path(tmp_path / 'a.yaml')  # without O_NONBLOCK the open would hang
    os.link(victim, tmp_path / '.b.yaml.lock')
    with pytest.raises(QTableError, match='is not a plain file of its own'):
        hold_save_path(tmp_path / 'b.yaml')
    assert victim.read_text() == 'precious\n'


def test_a_save_path_that_is_a_link_is_refused_naming_its_target(tmp_path, victim):
    (tmp_path / 'q.yaml').symlink_to(victim)
    with pytest.raises(QTableError, match=f'is a symbolic link \\(to {victim}\\)'):
        hold_save_path(tmp_path / 'q.yaml')


def test_no_backup_is_read_through_a_link(tmp_path, victim):
    (tmp_path / 'q.yaml').symlink_to(victim)
    with pytest.raises(QTableError, match='is a symbolic link: no backup is read through it'):
        keep_backup(tmp_path / 'q.yaml')
    assert not (tmp_path / 'q.yaml.bak').exists()


def test_a_backup_replaces_a_link_in_its_place_and_never_writes_through_it(tmp_path, victim):
    save_q_table(tmp_path / 'q.yaml', np.ones((27, 3)), fusion='fql', episodes=1, steps=1)
    (tmp_path / 'q.yaml.bak').symlink_to(victim)
    backup = keep_backup(tmp_path / 'q.yaml')
    assert not backup.is_symlink()
    assert backup.read_text() == (tmp_path / 'q.yaml').read_text()
    assert victim.read_text() == 'precious\n'


def forge(path, recipe):
    """Rewrite the table at path with this recipe and a recomputed digest, as an
    attacker who read qtable.py would."""
    doc = yaml.safe_load(path.read_text())
    params = doc['learner']['ros__parameters']
    params['recipe'] = recipe
    params['digest'] = digest(params)
    path.write_text(yaml.safe_dump(doc, sort_keys=False))


@pytest.mark.parametrize(('recipe', 'message'), [
    (['hc_sr04'], 'recipe must be a mapping of settings, got list'),
    ({'sonar_preset': 'sonar9000'}, "sonar preset must be one of ['hc_sr04', 'ideal'], "
                                    "got 'sonar9000'"),
    ({'map_family': 'mars'}, "map_family must be one of blobs, rooms, corridors, pillars, "
                             "furniture, slanted, indoor, got 'mars'"),
    ({'sonar_preset': 'hc_sr04', 'warp_drive': True}, 'unknown settings warp_drive'),
    ({'cone_deg': 'wide'}, "cone_deg must be a float, got 'wide'"),
    ({'commit_turns': 1}, 'commit_turns must be a bool, got 1'),
    ({'fusion': 'magic'}, 'fusion must be one of'),
    ({'gamma': 3.0}, 'gamma must be in [0.0, 1.0], got 3.0'),
])
def test_a_forged_recipe_is_refused_for_what_it_says(tmp_path, recipe, message):
    path = tmp_path / 'q.yaml'
    save_q_table(path, np.ones((27, 3)), recipe={'sonar_preset': 'hc_sr04'}, fusion='fql',
                 episodes=1, steps=1)
    forge(path, recipe)
    with pytest.raises(QTableError, match='recipe') as err:
        load_q_table(path)
    assert message in str(err.value)


def test_the_shipped_tables_recipes_pass_the_checks():
    from fql_policy.installed import params_file

    assert load_q_table(params_file('q_table.yaml'))[1]['recipe']['sonar_preset'] == 'hc_sr04'
    load_q_table(params_file('q_table_paper.yaml'))  # written before recipes: still loads
