"""numpy's PCG64 stepped in its own memory by compiled code, with numpy's numbers
(ROS-free).

A call into numpy's Generator costs a microsecond or more, and a call through the bit
generator's C function more than the generator's arithmetic. So kernels step numpy's
PCG64 as numpy's pcg64.h does (a 128-bit LCG with the XSL-RR output), on the state in
the bit generator itself: what a kernel draws, and the state it leaves, are what
numpy's calls would have drawn and left. Tests hold this to numpy's own calls; a numpy
that laid out its state otherwise would fail them.

numba caches a kernel by its own file alone: after changing this one, clear the
__pycache__ folders of fql_sim and fql_policy, or the cached kernels that inline it
(batched, maps, draws, kernels) keep the old code.

The state at `state_address(rng)` is pcg64.h's pcg64_state: a pointer to the LCG
(state, then increment, 128-bit, low words first), then has_uint32 and uinteger, the
half word `next_uint32` keeps for its next call.
"""

import ctypes

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

_inline = numba.njit(cache=True, nogil=True, inline='always')
_MULTIPLIER = (2549297995355413924 << 64) | 4865540595714422341  # PCG_DEFAULT_MULTIPLIER_128


def state_address(rng):
    """Where rng's PCG64 keeps its state; TypeError for another bit generator. Read off
    the bit generator's capsule, numpy's bitgen_t, whose first field it is: a tenth of the
    cost of the `ctypes` interface, which a new world would pay for each generator."""
    if type(rng.bit_generator) is not np.random.PCG64:
        raise TypeError(f'the kernels step PCG64, not {type(rng.bit_generator).__name__}')
    bitgen = _capsule_pointer(rng.bit_generator.capsule, b'BitGenerator')
    return ctypes.c_void_p.from_address(bitgen).value


_capsule_pointer = ctypes.pythonapi.PyCapsule_GetPointer
_capsule_pointer.restype, _capsule_pointer.argtypes = ctypes.c_void_p, (ctypes.py_object,
                                                                        ctypes.c_char_p)


@intrinsic
def _pointer(typingctx, address, kind):
    """The memory at an address as a pointer to kind (a numba type, given as a value)."""
    pointer = types.CPointer(kind.instance_type)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], context.get_value_type(pointer))
    return pointer(types.intp, kind), codegen


@intrinsic
def _mul_add(typingctx, x_high, x_low, y_high, y_low, z_high, z_low):
    """(high, low) of x * y + z mod 2**128, each given as (high, low) words."""
    def codegen(context, builder, signature, args):
        wide, word = ir.IntType(128), ir.IntType(64)

        def join(hi, lo):
            return builder.or_(builder.shl(builder.zext(hi, wide), wide(64)),
                               builder.zext(lo, wide))
        x, y, z = join(*args[:2]), join(*args[2:4]), join(*args[4:])
        out = builder.add(builder.mul(x, y), z)
        return context.make_tuple(builder, signature.return_type, (
            builder.trunc(builder.lshr(out, wide(64)), word), builder.trunc(out, word)))
    return types.UniTuple(types.uint64, 2)(*[types.uint64] * 6), codegen


def _split(x):
    return np.uint64(x >> 64), np.uint64(x & (2**64 - 1))


# A state four steps on, for four interleaved states: a state's next waits for its
# multiply, and four independent ones keep the multiplier busy.
_M_HIGH, _M_LOW = _split(_MULTIPLIER)
_M4_HIGH, _M4_LOW = _split(pow(_MULTIPLIER, 4, 2**128))
_SERIES_HIGH, _SERIES_LOW = _split(sum(pow(_MULTIPLIER, j, 2**128) for j in range(4)) % 2**128)
_ZERO = np.uint64(0)


@_inline
def views(address):
    """(the LCG's four words: state low, high, increment low, high; the pcg64_state as
    four uint32: its pointer's two, has_uint32, uinteger)."""
    top = numba.carray(_pointer(address, types.uint32), 4)
    lcg = numba.carray(_pointer(np.intp(numba.carray(_pointer(address, types.intp), 1)[0]),
                                types.uint64), 4)
    return lcg, top


@_inline
def output(high, low):
    """XSL-RR: the 64-bit word a state gives."""
    x, rot = high ^ low, high >> np.uint64(58)
    return (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))


@_inline
def step(high, low, inc_high, inc_low):
    """The next state (high, low)."""
    return _mul_add(high, low, _M_HIGH, _M_LOW, inc_high, inc_low)


@_inline
def leap_increment(inc_high, inc_low):
    """What `leap` adds: (1 + M + M^2 + M^3) inc."""
    return _mul_add(inc_high, inc_low, _SERIES_HIGH, _SERIES_LOW, _ZERO, _ZERO)


@_inline
def leap(high, low, leap_high, leap_low):
    """The state four steps on: M^4 s + leap_increment."""
    return _mul_add(high, low, _M4_HIGH, _M4_LOW, leap_high, leap_low)


@_inline
def jump(high, low, inc_high, inc_low, steps):
    """The state `steps` steps on, in log2(steps) rounds (Brown's LCG jump, as numpy's
    pcg_advance_lcg_128): s -> M^n s + (M^(n-1) + ... + 1) inc."""
    mult_high, mult_low, plus_high, plus_low = _M_HIGH, _M_LOW, inc_high, inc_low
    acc_mult_high, acc_mult_low, acc_plus_high, acc_plus_low = _ZERO, np.uint64(1), _ZERO, _ZERO
    while steps > 0:
        if steps & 1:
            acc_mult_high, acc_mult_low = _mul_add(acc_mult_high, acc_mult_low, mult_high,
                                                   mult_low, _ZERO, _ZERO)
            acc_plus_high, acc_plus_low = _mul_add(acc_plus_high, acc_plus_low, mult_high,
                                                   mult_low, plus_high, plus_low)
        plus_high, plus_low = _mul_add(mult_high, mult_low, plus_high, plus_low, plus_high,
                                       plus_low)
        mult_high, mult_low = _mul_add(mult_high, mult_low, mult_high, mult_low, _ZERO, _ZERO)
        steps >>= 1
    return _mul_add(acc_mult_high, acc_mult_low, high, low, acc_plus_high, acc_plus_low)


@_inline
def as_double(word):
    """numpy's next_double of a word: its top 53 bits over 2**53."""
    return (word >> np.uint64(11)) * (1.0 / 9007199254740992.0)


@_inline
def next_double(address):
    """rng.random() of the generator whose state is at address."""
    lcg, _ = views(address)
    high, low = step(lcg[1], lcg[0], lcg[3], lcg[2])
    lcg[0], lcg[1] = low, high
    return as_double(output(high, low))

