"""The colcon workspace: real ament_python packages that `ros2 run` can find."""

import importlib.metadata
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from ament_index_python.packages import get_package_prefix

ROOT = Path(__file__).resolve().parents[1]
WS = ROOT / 'ros2_ws'
PACKAGES = ['cr6_driver', 'fql_policy', 'fql_sim', 'fql_sonar']


def test_colcon_sees_four_ament_python_packages():
    out = subprocess.run(
        ['colcon', 'list', '--base-paths', '../src'],
        cwd=WS, check=True, capture_output=True, text=True,
    ).stdout
    rows = sorted(line.split('\t') for line in out.splitlines())
    assert [(r[0], r[2]) for r in rows] == [(p, '(ros.ament_python)') for p in PACKAGES]


def test_the_driver_builds_without_the_simulator():
    out = subprocess.run(['colcon', 'list', '--names-only', '--base-paths', '../src',
                          '--packages-up-to', 'cr6_driver'],
                         cwd=WS, check=True, capture_output=True, text=True).stdout
    assert sorted(out.split()) == ['cr6_driver', 'fql_sonar']


@pytest.mark.parametrize('package', PACKAGES)
def test_package_is_in_the_ament_index(package):
    assert Path(get_package_prefix(package)) == WS / 'install' / package


@pytest.mark.parametrize('package', PACKAGES)
def test_console_scripts_land_where_ros2_run_looks(package):
    scripts = [
        ep.name
        for ep in importlib.metadata.distribution(package).entry_points
        if ep.group == 'console_scripts'
    ]
    lib = WS / 'install' / package / 'lib' / package
    for name in scripts:
        assert os.access(lib / name, os.X_OK), f'{lib / name} missing or not executable'


# fql_sonar is ROS-free but for its glue subpackage fql_sonar.ros; every other module is
# found, not listed, so a new one is guarded too.
CORE = ['fql_sim.world', 'fql_sim.batched', 'fql_policy.agent', 'fql_policy.agent_kernels',
        'fql_policy.fuzzify', 'fql_policy.online', 'fql_policy.qtable', 'fql_policy.recipe',
        'fql_policy.experiments', 'cr6_driver.ssc32', 'cr6_driver.sonar_line', 'cr6_driver.gait',
        'fql_sim.emulator']


def test_the_core_imports_no_rclpy():
    code = ('import importlib, pkgutil, sys\n'
            'import fql_sonar\n'
            "sonar = [m.name for m in pkgutil.walk_packages(fql_sonar.__path__, 'fql_sonar.')\n"
            "         if not m.name.startswith('fql_sonar.ros')]\n"
            f'for m in sonar + {CORE!r}: importlib.import_module(m)\n'
            "ros = ('rclpy', 'sensor_msgs', 'geometry_msgs')\n"
            "print(len(sonar), sorted(m for m in sys.modules if m.split('.')[0] in ros))")
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         check=True).stdout
    count, found = out.split(' ', 1)
    assert int(count) >= 5  # actions, fuzzy, ranges, reward, sonar_filter: discovery worked
    assert found.strip() == '[]'


def test_every_committed_symlink_stays_inside_the_repository():
    listed = subprocess.run(['git', 'ls-files', '-s'], cwd=ROOT, check=True,
                            capture_output=True, text=True).stdout.splitlines()
    links = [ROOT / row.split('\t', 1)[1] for row in listed if row.startswith('120000 ')]
    assert links, 'the calibration is shared with cr6_driver by a link; none were found'
    for link in links:
        target = os.readlink(link)
        assert not os.path.isabs(target), f'{link} points to the absolute path {target}'
        resolved = link.resolve()
        assert resolved.is_relative_to(ROOT) and resolved.exists(), f'{link} -> {target}'


@pytest.mark.parametrize(('node', 'module'), [('learner', 'fql_policy.learner_node'),
                                              ('sim', 'fql_sim.sim_node')])
def test_each_params_file_holds_its_nodes_declared_parameters_at_their_defaults(node, module):
    import importlib

    import yaml

    # An optional parameter is commented out: a value in the file would count as given.
    declared = {p.name: p.default for p in importlib.import_module(module).PARAMS
                if not p.optional}
    doc = yaml.safe_load((ROOT / 'params' / f'{node}.yaml').read_text())
    assert doc[f'/**/{node}']['ros__parameters'] == declared


def test_the_main_job_trains_with_the_filter_the_reports_judge_tables_with():
    import yaml

    from fql_sonar.sonar_filter import FILTER_SETTINGS, ROBOT_FILTER

    doc = yaml.safe_load((ROOT / 'params' / 'train_robot.yaml').read_text())
    learner = doc['/**/learner']['ros__parameters']
    for field, *_ in FILTER_SETTINGS:
        if f'sonar_{field}' in learner:
            assert learner[f'sonar_{field}'] == getattr(ROBOT_FILTER, field), field
    assert learner['sonar_hold_scans'] == ROBOT_FILTER.hold_scans  # the filter is there


def test_the_scripts_keep_numpys_avx512_kernels_off():
    # They round sin and cos unlike the AVX2 ones, and the main job's table with them:
    # on an AVX-512 machine it would not be the shipped one.
    probe = ('from numpy._core._multiarray_umath import __cpu_features__ as f; '
             'print(f["X86_V4"], f["AVX512_ICL"])')
    out = subprocess.run(['bash', '-c', f'source {WS}/env.sh && python -c \'{probe}\''],
                         capture_output=True, text=True, timeout=60,
                         env={k: v for k, v in os.environ.items()
                              if k != 'NPY_DISABLE_CPU_FEATURES'})
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ['False', 'False']


_CALLER = 'import numba\nfrom callee import g\n\n\n@numba.njit(cache=True)\ndef f(x):\n' \
    '    return g(x) * 10\n'
_CALLEE = 'import numba\n\n\n@numba.njit(cache=True)\ndef g(x):\n    return x + {}\n'


def test_a_kernel_calling_an_edited_file_runs_the_new_code_once_set_up(tmp_path):
    """numba keys a cached kernel by its own file: a caller kept an edited callee's old
    code. setup.sh drops the cached kernels when a source changed
    (clear_stale_kernels.sh), as a user's edit or a pull changes one."""
    src = tmp_path / 'src'
    src.mkdir()
    (src / 'caller.py').write_text(_CALLER)
    env = {k: v for k, v in os.environ.items() if k != 'NUMBA_CACHE_DIR'}
    started = int(time.time())

    def run(add, set_up):
        callee = src / 'callee.py'
        callee.write_text(_CALLEE.format(add))
        # Each edit a second apart, as a user's are: Python's bytecode cache keys a source
        # by its whole second and size, and took two edits in one second for one (seen
        # once in a fresh clone, where bytecode is written).
        os.utime(callee, (started + add, started + add))
        if set_up:
            subprocess.run(['bash', str(WS / 'clear_stale_kernels.sh'), str(src),
                            str(tmp_path / 'stamp')], check=True, timeout=30)
        return subprocess.run([sys.executable, '-c', 'from caller import f; print(f(1))'],
                              cwd=src, env=env, capture_output=True, text=True, check=True,
                              timeout=120).stdout.strip()
    assert run(1, set_up=True) == '20'
    assert run(2, set_up=False) == '20'  # numba's cache alone: the callee's old code
    assert run(3, set_up=True) == '40'
    kept = list((src / '__pycache__').glob('*.nbi'))
    assert len(kept) == 2
    subprocess.run(['bash', str(WS / 'clear_stale_kernels.sh'), str(src),
                    str(tmp_path / 'stamp')], check=True, timeout=30)
    assert sorted((src / '__pycache__').glob('*.nbi')) == sorted(kept)  # nothing changed


def test_clearing_stale_kernels_refuses_a_missing_folder(tmp_path):
    out = subprocess.run(['bash', str(WS / 'clear_stale_kernels.sh'), str(tmp_path / 'no'),
                          str(tmp_path / 'stamp')], capture_output=True, text=True, timeout=30)
    assert out.returncode == 2 and 'no folder' in out.stderr
