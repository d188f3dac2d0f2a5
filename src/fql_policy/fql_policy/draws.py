"""The exploration draws `rng.random(n)` then `rng.integers(3, size=n)`, with numpy's
numbers, in one compiled call (ROS-free).

For one agent's 27 states the two numpy calls take 4.5 us, a quarter of a training step,
nearly all of it in `integers`' argument handling. This steps the Generator's PCG64 in
place (`fql_sim.pcg64`): `random` is a word's top 53 bits, and
`integers` below 2**32 is Lemire's method on 32-bit halves, the unused half kept in the
bit generator for the next call. The numbers, and the state left behind, are numpy's; a
test holds this to numpy's own calls.
"""

import numba
import numpy as np

from fql_sim import pcg64

N_ACTIONS = 3
_THRESHOLD = np.uint64((2**32 - N_ACTIONS) % N_ACTIONS)  # (UINT32_MAX - rng) % rng_excl
_LOW32 = np.uint64(0xFFFFFFFF)


def draw_into(rng, u, actions):
    """u[:] = rng.random(n), then actions[:] = rng.integers(3, size=n), and rng's state
    left as those two calls leave it: u float64 and actions int64, of one size n."""
    _draw(pcg64.state_address(rng), u, actions)


_inline = numba.njit(cache=True, nogil=True, inline='always')


@_inline
def _four(high, low, inc_high, inc_low):
    """The next four states, (high, low) each."""
    h0, l0 = pcg64.step(high, low, inc_high, inc_low)
    h1, l1 = pcg64.step(h0, l0, inc_high, inc_low)
    h2, l2 = pcg64.step(h1, l1, inc_high, inc_low)
    h3, l3 = pcg64.step(h2, l2, inc_high, inc_low)
    return h0, l0, h1, l1, h2, l2, h3, l3


@_inline
def _leap_four(h0, l0, h1, l1, h2, l2, h3, l3, leap_high, leap_low):
    """Four interleaved states, each four steps on."""
    h0, l0 = pcg64.leap(h0, l0, leap_high, leap_low)
    h1, l1 = pcg64.leap(h1, l1, leap_high, leap_low)
    h2, l2 = pcg64.leap(h2, l2, leap_high, leap_low)
    h3, l3 = pcg64.leap(h3, l3, leap_high, leap_low)
    return h0, l0, h1, l1, h2, l2, h3, l3


@_inline
def _lemire(bits):
    """Lemire's method on a 32-bit half: (accepted, the action)."""
    m = bits * np.uint64(N_ACTIONS)
    return m & _LOW32 >= _THRESHOLD, np.int64(m >> np.uint64(32))


@_inline
def _one_action(high, low, inc_high, inc_low, has_half, half):
    """An action from the kept half or new words, as numpy's next_uint32 gives them."""
    while True:
        if has_half:
            bits, has_half = half, False
        else:
            high, low = pcg64.step(high, low, inc_high, inc_low)
            word = pcg64.output(high, low)
            bits, half, has_half = word & _LOW32, word >> np.uint64(32), True
        accepted, action = _lemire(bits)
        if accepted:
            return action, high, low, has_half, half


@numba.njit(cache=True, nogil=True)
def _draw(address, u, actions):
    """Four interleaved states (`pcg64.leap`) give the words four at a time, where all
    four are sure to be taken: the uniforms' words, and the actions' while eight or more
    actions are to come (each takes one half or more). The rest come one at a time."""
    lcg, top = pcg64.views(address)
    high, low, inc_high, inc_low = lcg[1], lcg[0], lcg[3], lcg[2]
    jh, jl = pcg64.leap_increment(inc_high, inc_low)
    k, size = 0, u.shape[0]
    if size >= 8:
        h0, l0, h1, l1, h2, l2, h3, l3 = _four(high, low, inc_high, inc_low)
        while True:
            u[k] = pcg64.as_double(pcg64.output(h0, l0))
            u[k + 1] = pcg64.as_double(pcg64.output(h1, l1))
            u[k + 2] = pcg64.as_double(pcg64.output(h2, l2))
            u[k + 3] = pcg64.as_double(pcg64.output(h3, l3))
            k += 4
            if k + 4 > size:
                break
            h0, l0, h1, l1, h2, l2, h3, l3 = _leap_four(h0, l0, h1, l1, h2, l2, h3, l3, jh, jl)
        high, low = h3, l3
    while k < size:
        high, low = pcg64.step(high, low, inc_high, inc_low)
        u[k] = pcg64.as_double(pcg64.output(high, low))
        k += 1
    has_half, half = top[2] != 0, np.uint64(top[3])
    k, size = 0, actions.shape[0]
    while has_half and k < size:  # the half the last call kept
        actions[k], high, low, has_half, half = _one_action(high, low, inc_high, inc_low,
                                                            has_half, half)
        k += 1
    if size - k >= 8:
        h0, l0, h1, l1, h2, l2, h3, l3 = _four(high, low, inc_high, inc_low)
        while True:
            for word in (pcg64.output(h0, l0), pcg64.output(h1, l1), pcg64.output(h2, l2),
                         pcg64.output(h3, l3)):
                for bits in (word & _LOW32, word >> np.uint64(32)):
                    accepted, action = _lemire(bits)
                    if accepted:
                        actions[k] = action
                        k += 1
            if size - k < 8:
                break
            h0, l0, h1, l1, h2, l2, h3, l3 = _leap_four(h0, l0, h1, l1, h2, l2, h3, l3, jh, jl)
        high, low = h3, l3
    while k < size:
        actions[k], high, low, has_half, half = _one_action(high, low, inc_high, inc_low,
                                                            has_half, half)
        k += 1
    lcg[0], lcg[1] = low, high
    top[2], top[3] = np.uint32(1 if has_half else 0), np.uint32(half)
