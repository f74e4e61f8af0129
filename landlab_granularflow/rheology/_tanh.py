"""A hyperbolic tangent that numba can vectorise.

``math.tanh`` compiles to a call of the C library's scalar ``tanh`` (about
20 ns here), which keeps LLVM from vectorising a loop around it; the
Savage-Hutter switch evaluates one per node and stage. :func:`tanh` is
written in plain arithmetic, comparisons and selects, so a loop of it
compiles to SIMD code (about ten times faster on AVX-512), and agrees with
the C library to a few units in the last place (``tests/rheology/test_tanh.py``).

The method: ``tanh(a) = expm1(2a) / (expm1(2a) + 2)`` for ``a = |x|``, the
sign restored afterwards. ``expm1(y)`` for ``0 <= y <= 40`` is reduced as
``y = k ln 2 + r`` with ``|r| <= ln(2) / 2`` (Cody & Waite's two-part
``ln 2``), ``expm1(r)`` is its Taylor series to degree 13 (truncation below
2e-17 relative), and ``expm1(y) = 2^k expm1(r) + (2^k - 1)``, with ``2^k``
built from the bits of ``k`` by exact multiplications. ``|x|`` is capped
at 20, where ``tanh`` rounds to 1 in double precision.
"""

import math

import numba as nb
import numpy as np

_LN2_HIGH = 6.93147180369123816490e-01  # ln 2 to 32 bits: k * _LN2_HIGH is exact
_LN2_LOW = 1.90821492927058770002e-10  # ln 2 - _LN2_HIGH
_INVERSE_LN2 = 1.0 / math.log(2.0)
#: Beyond this ``tanh(x)`` is 1 to the bit (it rounds to 1 from 19.06).
_SATURATION = 20.0


@nb.njit(inline="always", cache=True, error_model="numpy")
def _expm1_reduced(r):
    """``exp(r) - 1`` for ``|r| <= ln(2) / 2``, Taylor to degree 13 (Horner)."""
    p = 1.0 / 6227020800.0  # 1/13!
    p = 1.0 / 479001600.0 + r * p
    p = 1.0 / 39916800.0 + r * p
    p = 1.0 / 3628800.0 + r * p
    p = 1.0 / 362880.0 + r * p
    p = 1.0 / 40320.0 + r * p
    p = 1.0 / 5040.0 + r * p
    p = 1.0 / 720.0 + r * p
    p = 1.0 / 120.0 + r * p
    p = 1.0 / 24.0 + r * p
    p = 1.0 / 6.0 + r * p
    p = 0.5 + r * p
    p = 1.0 + r * p
    return r * p


@nb.njit(inline="always", cache=True, error_model="numpy")
def _take_bit(power, k, bit):
    """Multiply ``power`` by ``2^bit`` and take ``bit`` off ``k`` if ``k >= bit``."""
    has_bit = k >= bit
    return (power * 2.0**bit if has_bit else power), (k - bit if has_bit else k)


@nb.njit(inline="always", cache=True, error_model="numpy")
def _power_of_two(k):
    """``2^k`` for a whole number ``0 <= k < 64`` held as a float, exactly.

    Written out bit by bit (a loop over the bits would not be unrolled, and
    the loop around the caller would not vectorise).
    """
    power, k = _take_bit(1.0, k, 32.0)
    power, k = _take_bit(power, k, 16.0)
    power, k = _take_bit(power, k, 8.0)
    power, k = _take_bit(power, k, 4.0)
    power, k = _take_bit(power, k, 2.0)
    power, k = _take_bit(power, k, 1.0)
    return power


@nb.njit(forceinline=True, cache=True, error_model="numpy")
def tanh(x):
    """``tanh(x)`` in double precision, within a few ulp of ``math.tanh``.

    NaN gives NaN, ``+-inf`` gives ``+-1``, ``-0.0`` gives ``-0.0``.

    Examples
    --------
    >>> import math
    >>> tanh(0.5) == math.tanh(0.5), tanh(-30.0), tanh(0.0)
    (True, -1.0, 0.0)
    """
    a = abs(x)
    a = _SATURATION if a > _SATURATION else a  # NaN stays NaN
    y = 2.0 * a
    k = np.floor(y * _INVERSE_LN2 + 0.5)
    r = (y - k * _LN2_HIGH) - k * _LN2_LOW
    power = _power_of_two(k)
    e = power * _expm1_reduced(r) + (power - 1.0)
    return math.copysign(e / (e + 2.0), x)
