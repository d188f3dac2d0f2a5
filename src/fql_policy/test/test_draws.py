import numpy as np
import pytest

from fql_policy.draws import draw_into


def uniforms_and_actions(rng, size):
    u, actions = np.empty(size), np.empty(size, dtype=np.int64)
    draw_into(rng, u, actions)
    return u, actions


# PCG64(0)'s word 1112387908 has a high half of 0, the one half `integers(3)` rejects:
# found by scanning the stream (12 s), so that the test can seek to it.
ZERO_HALF_WORD = 1112387908


def same_next_draws(ours, numpys):
    """The stream goes on alike: the next double, and integers, which start from the
    half word a call before may have left in the bit generator."""
    assert ours.random() == numpys.random()
    assert np.array_equal(ours.integers(3, size=3), numpys.integers(3, size=3))


@pytest.mark.parametrize('size', [0, 1, 2, 27, 28, 1024 * 27])
def test_the_draws_are_numpys_and_leave_the_stream_as_numpy_does(size):
    for seed in range(40):
        ours, numpys = np.random.default_rng(seed), np.random.default_rng(seed)
        for _ in range(3):  # an odd size leaves half a word for the next call
            u, actions = uniforms_and_actions(ours, size)
            assert np.array_equal(u, numpys.random(size))
            assert np.array_equal(actions, numpys.integers(3, size=size))
            assert actions.dtype == np.int64
        same_next_draws(ours, numpys)


# The zero half: left for the next call or rejected, by the one-at-a-time path (5, 6) or in
# a block of four words (20, 21)
@pytest.mark.parametrize('size', [5, 6, 20, 21])
def test_a_rejected_half_draws_the_next_as_numpy_does(size):
    def at_zero_half():
        bits = np.random.PCG64(0)
        bits.advance(ZERO_HALF_WORD - size - 2)  # the actions' third word
        return np.random.Generator(bits)

    words = at_zero_half().bit_generator.random_raw(size + 3)
    assert words[size + 2] >> np.uint64(32) == 0  # the premise: that word's high half is 0
    ours, numpys = at_zero_half(), at_zero_half()
    u, actions = uniforms_and_actions(ours, size)
    assert np.array_equal(u, numpys.random(size))
    assert np.array_equal(actions, numpys.integers(3, size=size))
    same_next_draws(ours, numpys)


def test_another_bit_generator_is_refused_by_name():
    with pytest.raises(TypeError, match='step PCG64, not MT19937'):
        uniforms_and_actions(np.random.Generator(np.random.MT19937(0)), 3)
