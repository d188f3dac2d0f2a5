import math

import numpy as np
import pytest

from fql_sonar.sonar_filter import FilterConfig, SonarFilter

INF = math.inf


def run(filt, scans):
    return [filt(s).tolist() for s in scans]


def test_a_lost_echo_after_a_near_reading_is_held():
    f = SonarFilter(FilterConfig(hold_scans=2, hold_below_m=1.0))
    out = run(f, [[0.3, 0.2, 2.0], [INF, INF, INF]])
    assert out[1] == [0.3, 0.2, INF]  # 2.0 m was not near: its loss is open space


def test_a_real_opening_passes_after_hold_scans():
    f = SonarFilter(FilterConfig(hold_scans=2, hold_below_m=1.0))
    out = run(f, [[0.3] * 3, [INF] * 3, [INF] * 3, [INF] * 3, [INF] * 3])
    assert [o[1] for o in out] == [0.3, 0.3, 0.3, INF, INF]  # 2 scans late, then through


def test_a_finite_reading_ends_the_hold_and_is_the_new_one_to_hold():
    f = SonarFilter(FilterConfig(hold_scans=3))
    out = run(f, [[0.5] * 3, [INF] * 3, [0.4] * 3, [INF] * 3])
    assert [o[0] for o in out] == [0.5, 0.5, 0.4, 0.4]


def test_too_close_is_held_as_zero_and_nan_passes():
    f = SonarFilter(FilterConfig(hold_scans=1))
    out = run(f, [[-INF, 0.5, 0.5], [INF, math.nan, 0.5]])
    assert out[1][0] == 0.0 and math.isnan(out[1][1]) and out[1][2] == 0.5


def test_reset_forgets_per_row():
    f = SonarFilter(FilterConfig(hold_scans=3), shape=(2, 3))
    f(np.full((2, 3), 0.3))
    f.reset(rows=[1])
    out = f(np.full((2, 3), INF))
    assert out[0].tolist() == [0.3] * 3 and np.all(np.isinf(out[1]))


def test_zero_hold_scans_is_no_filter():
    f = SonarFilter(FilterConfig(hold_scans=0))
    assert run(f, [[0.3] * 3, [INF] * 3])[1] == [INF] * 3


@pytest.mark.parametrize(('kwargs', 'message'), [
    ({'hold_scans': -1}, r'hold_scans must be in \[0, 100\], got -1'),
    ({'hold_below_m': 0.0}, r'hold_below_m must be in \[0.001, 100.0\], got 0.0'),
    ({'contact_below_m': -0.1}, r'contact_below_m must be in \[0.0, 100.0\]'),
])
def test_bad_settings_are_refused(kwargs, message):
    with pytest.raises(ValueError, match=message):
        FilterConfig(**kwargs)


def test_a_front_echo_lost_at_contact_while_walking_reads_zero():
    f = SonarFilter(FilterConfig(hold_scans=3, contact_below_m=0.1))
    assert f([0.5, 0.08, 0.5], walked=True)[1] == 0.08
    assert f([0.5, INF, 0.5], walked=True)[1] == 0.0  # walked into what it heard at 8 cm
    g = SonarFilter(FilterConfig(hold_scans=3, contact_below_m=0.1))
    g([0.5, 0.08, 0.5])
    assert g([0.5, INF, 0.5], walked=False)[1] == 0.08  # turning in place: only held
    h = SonarFilter(FilterConfig(hold_scans=3, contact_below_m=0.1))
    h([0.5, 0.3, 0.5])
    assert h([0.5, INF, 0.5], walked=True)[1] == 0.3  # 30 cm away: one stride cannot touch


def test_contact_is_judged_per_row():
    f = SonarFilter(FilterConfig(hold_scans=3, contact_below_m=0.1), shape=(2, 3))
    f(np.full((2, 3), 0.05))
    out = f(np.full((2, 3), INF), walked=np.array([True, False]))
    assert out[:, 1].tolist() == [0.0, 0.05]


def test_contact_below_must_be_within_the_hold():
    with pytest.raises(ValueError, match='contact_below_m'):
        FilterConfig(hold_below_m=0.5, contact_below_m=0.6)


def test_a_reset_row_starts_from_its_first_scan():
    f = SonarFilter(FilterConfig(hold_scans=2), shape=(2, 3))
    f(np.full((2, 3), 0.3))
    f.reset(np.array([False, True]), first=np.full((1, 3), 0.6))
    out = f(np.full((2, 3), INF))
    assert out[:, 0].tolist() == [0.3, 0.6]  # each row holds its own last reading


class NumpyFilter:
    """The filter as it was written in numpy, before it was compiled: the reference."""

    def __init__(self, config, shape):
        self.config, self.last, self.held = config, np.full(shape, np.inf), np.zeros(shape, int)

    def __call__(self, ranges_m, walked=False, rows=None):
        index = slice(None) if rows is None else rows
        last, held = self.last[index], self.held[index]
        r = np.array(ranges_m, dtype=float)
        cfg = self.config
        lost = np.isposinf(r)
        hold = lost & (last < cfg.hold_below_m) & (held < cfg.hold_scans)
        out = np.where(hold, last, r)
        contact = np.asarray(walked) & lost[..., 1] & (last[..., 1] < cfg.contact_below_m)
        out[..., 1] = np.where(contact, 0.0, out[..., 1])
        self.held[index] = np.where(hold, held + 1, 0)
        seen = np.isfinite(r) | np.isneginf(r)
        self.last[index] = np.where(seen, np.maximum(r, 0.0), np.where(lost & ~hold, np.inf, last))
        return out


def test_the_compiled_filter_gives_the_numpy_filters_readings():
    rng = np.random.default_rng(7)
    config = FilterConfig(hold_scans=2, hold_below_m=1.0, contact_below_m=0.1)
    ours, reference = SonarFilter(config, (8, 3)), NumpyFilter(config, (8, 3))
    values = np.array([INF, -INF, math.nan, 0.0, 0.05, 0.3, 0.9, 1.5])
    for _ in range(400):
        rows = np.sort(rng.choice(8, size=rng.integers(1, 9), replace=False))
        scans = rng.choice(values, size=(len(rows), 3), p=[.3, .05, .05, .05, .15, .15, .15, .1])
        walked = rng.random(len(rows)) < 0.5
        assert np.array_equal(ours(scans, walked, rows=rows), reference(scans, walked, rows=rows),
                              equal_nan=True)
        assert np.array_equal(ours.last, reference.last, equal_nan=True)
        assert np.array_equal(ours.held, reference.held)
