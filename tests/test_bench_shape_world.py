"""The as-built bench, briefly: its rows are printed for both policies, a map given with
--maps is a row of its own, and --soft-sofa without a family that has a sofa is refused.
It asserts nothing about the figures' values (a handful of short episodes)."""

import re
import subprocess
import sys

from helpers import ROOT

BENCH = str(ROOT / 'tests' / 'bench' / 'bench_shape_world.py')
MAP = str(ROOT / 'src' / 'fql_sim' / 'maps' / 'office.yaml')


def bench(*args):
    return subprocess.run([sys.executable, BENCH, *args], capture_output=True, text=True,
                          timeout=600)


def test_a_short_bench_prints_a_row_per_family_map_and_policy():
    out = bench('--table', str(ROOT / 'params' / 'q_table_shapes.yaml'), '--episodes', '2',
                '--steps', '40', '--no-box', '--families', 'rooms', '--maps', MAP)
    assert out.returncode == 0, out.stdout + out.stderr
    rows = re.findall(r'^\| (\w+) \| (table|hand-written) \| ([\d.]+) / ([\d.]+) \|', out.stdout,
                      re.M)
    assert [r[:2] for r in rows] == [('rooms', 'table'), ('rooms', 'hand-written'),
                                    ('office', 'table'), ('office', 'hand-written')]
    assert all(0 <= float(v) <= 1 for r in rows for v in r[2:])
    assert re.search(r'^[\d,]+ env-steps/s over the whole run$', out.stdout, re.M)


def test_a_soft_sofa_without_furniture_is_refused_by_name():
    out = bench('--families', 'rooms', 'pillars', '--soft-sofa', '--no-box')
    assert out.returncode == 2
    assert "--soft-sofa makes the furniture family's sofa fabric" in out.stderr
    assert '--families rooms pillars' in out.stderr


def test_a_box_file_gives_the_corners_and_a_bad_one_is_refused(tmp_path):
    box = tmp_path / 'box.yaml'
    box.write_text('edge_m: {low: 0.3, high: 0.3, why: measured}\n'
                   'dropout: {low: 0.01, high: 0.01, why: measured}\n')
    out = bench('--table', str(ROOT / 'params' / 'q_table_shapes.yaml'), '--episodes', '1',
                '--corner-episodes', '1', '--steps', '20', '--families', 'rooms',
                '--policies', 'table', '--sonar-box-file', str(box))
    assert out.returncode == 0, out.stdout + out.stderr
    corner = re.search(r'^\| rooms \| table \| .* \| (.*) \|$', out.stdout, re.M).group(1)
    assert 'dropout 0.01 edge_m 0.3' in corner
    box.write_text('edge_m: {low: 0.3, high: 0.2, why: measured}\n')
    out = bench('--sonar-box-file', str(box))
    assert out.returncode == 2 and 'edge_m needs 0.0 <= low <= high' in out.stderr


def test_a_look_start_out_of_its_range_is_refused_by_name():
    out = bench('--look-start', '5', '--no-box')
    assert out.returncode == 2
    assert 'LookConfig: start must be in [0, 2], got 5' in out.stderr
