"""The exploration draws `rng.random(n)` then `rng.integers(3, size=n)`, with numpy's
numbers, in one compiled call (ROS-free).

For one agent's 27 states the two numpy calls take 4.5 us, a quarter of a training step,
nearly all of it in `integers`' argument handling. This calls the C functions of the bit
generator that numpy's calls do, at the addresses its ctypes interface gives, so the
numbers, and the state left behind, are numpy's: `random` is `next_double`, and
`integers` below 2**32 is Lemire's method on `next_uint32`, which keeps the unused half
of a word in the bit generator for the next call. A test holds this to numpy's own
calls; a numpy that changed its algorithms would fail it.
"""

import ctypes
import functools

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

N_ACTIONS = 3
_THRESHOLD = (2**32 - N_ACTIONS) % N_ACTIONS  # (UINT32_MAX - rng) % rng_excl in numpy


def uniforms_and_actions(rng, size):
    """(rng.random(size), rng.integers(3, size=size)), and rng's state left as those
    two calls leave it."""
    bits = rng.bit_generator.ctypes
    u, actions = np.empty(size), np.empty(size, dtype=np.int64)
    _draw(*_addresses(type(rng.bit_generator)), bits.state_address, u, actions)
    return u, actions


@functools.cache
def _addresses(bit_generator_type):
    """The next_double and next_uint32 of a kind of bit generator: one C function each
    for all its instances. Passed as numbers: numba unboxes a ctypes function in 2 us."""
    bits = bit_generator_type().ctypes
    return tuple(ctypes.cast(f, ctypes.c_void_p).value for f in (bits.next_double,
                                                                  bits.next_uint32))


def _caller(result, llvm_result):
    @intrinsic
    def call(typingctx, address, state):
        def codegen(context, builder, signature, args):
            void_p = ir.IntType(8).as_pointer()
            fn = builder.inttoptr(args[0], ir.FunctionType(llvm_result, [void_p]).as_pointer())
            return builder.call(fn, [builder.inttoptr(args[1], void_p)])
        return result(types.intp, types.intp), codegen
    return call


_next_double = _caller(types.float64, ir.DoubleType())
_next_uint32 = _caller(types.uint32, ir.IntType(32))


@numba.njit(cache=True, nogil=True)
def _draw(next_double, next_uint32, state, u, actions):
    for k in range(u.shape[0]):
        u[k] = _next_double(next_double, state)
    for k in range(actions.shape[0]):
        m = np.uint64(_next_uint32(next_uint32, state)) * np.uint64(N_ACTIONS)
        while m & np.uint64(0xFFFFFFFF) < np.uint64(_THRESHOLD):
            m = np.uint64(_next_uint32(next_uint32, state)) * np.uint64(N_ACTIONS)
        actions[k] = np.int64(m >> np.uint64(32))
