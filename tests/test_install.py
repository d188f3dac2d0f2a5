"""A plain (non-symlink) colcon build, run from another folder with its defaults."""

import os
import subprocess

import pytest
from helpers import ROOT, Proc, wait_for
from sensor_msgs.msg import Range

from fql_sonar.ros.messages import SONAR_QOS

pytestmark = pytest.mark.ros


@pytest.fixture(scope='module')
def plain_install(tmp_path_factory):
    base = tmp_path_factory.mktemp('plain')
    env = {k: v for k, v in os.environ.items() if k != 'COLCON_DEFAULTS_FILE'}
    subprocess.run(['colcon', 'build', '--base-paths', ROOT / 'src', '--build-base',
                    base / 'build', '--install-base', base / 'install'],
                   cwd=base, env=env, check=True, capture_output=True, timeout=300)
    return base / 'install'


@pytest.mark.parametrize('package, name', [
    ('cr6_driver', 'cr6_calibration.yaml'), ('fql_sim', 'sim.yaml'),
    *(('fql_policy', f) for f in ('q_table.yaml', 'q_table_paper.yaml', 'q_table_shapes.yaml',
                                  'learner.yaml', 'train_robot.yaml'))])
def test_the_params_files_are_real_files_under_share(plain_install, package, name):
    installed = plain_install / package / 'share' / package / 'params' / name
    assert installed.is_file() and not installed.is_symlink()
    assert installed.read_text() == (ROOT / 'params' / name).read_text()


def test_the_example_maps_are_real_files_under_share(plain_install):
    from fql_sim.example_maps import MAPS

    shipped = ROOT / 'src' / 'fql_sim' / 'maps'
    for name in MAPS:
        for suffix in ('.yaml', '.pgm'):
            installed = plain_install / 'fql_sim' / 'share' / 'fql_sim' / 'maps' / (name + suffix)
            assert installed.is_file() and not installed.is_symlink()
            assert installed.read_bytes() == (shipped / (name + suffix)).read_bytes()


def test_the_tools_find_the_shipped_table_from_another_folder(plain_install):
    cmd = (f'cd / && source {plain_install}/setup.bash && python3 -c "from '
           'fql_policy.installed import params_file; print(params_file(\'q_table.yaml\'))"')
    out = subprocess.run(['bash', '-c', cmd], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == str(plain_install / 'fql_policy' / 'share' / 'fql_policy' /
                                     'params' / 'q_table.yaml')


def test_driver_and_emulator_run_from_another_folder_with_their_defaults(
        plain_install, tmp_path, probe):
    link = tmp_path / 'cr6'
    procs = []
    for name, package, args in (('emulator', 'fql_sim', ['--link', link]),
                                ('driver', 'cr6_driver', ['--ros-args', '-p', f'port:={link}'])):
        cmd = (f'cd / && source {plain_install}/setup.bash && '
               f'exec {plain_install}/{package}/lib/{package}/{name} '
               + ' '.join(map(str, args)))
        procs.append(Proc(['bash', '-c', cmd], tmp_path / f'{name}.log'))
        if name == 'emulator':
            wait_for(link.exists, what='the emulator pty')
    try:
        fronts = probe.collect(Range, 'sonar/front', SONAR_QOS)
        wait_for(lambda: len(fronts) >= 5, what='Range from the plain install')
        for p in procs:
            assert p.popen.poll() is None, p.output()
            assert 'cannot read calibration' not in p.output()
    finally:
        for p in procs:
            p.stop()


@pytest.mark.parametrize('package, name', [('fql_sim', 'live_view'),
                                           ('fql_sim', 'sonar_stats'),
                                           ('fql_sim', 'edge_reach'),
                                           ('fql_sim', 'beam_width'),
                                           ('fql_sim', 'plane_limit'),
                                           ('fql_policy', 'table_search')])
def test_the_tools_run_from_another_folder(plain_install, package, name):
    cmd = (f'cd / && source {plain_install}/setup.bash && '
           f'exec {plain_install}/{package}/lib/{package}/{name} --help')
    out = subprocess.run(['bash', '-c', cmd], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith(f'usage: {name}')
