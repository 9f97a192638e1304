"""The exploration noise of the fused step: standard normals drawn inside compiled code.

A library generator is the slow part of a fused step (numpy's ziggurat and torch's randn take about
as long as the whole kernel). Here each pair of normals is a pure function of (key, draw, index):
SplitMix64's finaliser of a counter gives 64 random bits, two 24-bit uniforms of them go through
Box-Muller, and log, sin and cos are short polynomials, so the loops vectorise (libm calls would
not). Accuracy: a relative error of the transform below 1e-6; the largest |z| is
sqrt(2 ln 2^25) = 5.9 (a standard normal exceeds it with probability 4e-9).
tests/test_fused.py checks the moments, the distribution (Kolmogorov-Smirnov) and independence.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_LN2 = np.float32(math.log(2.0))
_HALF_SQRT2 = np.float32(0.5 * math.sqrt(2.0))
_TINY16 = np.float32(2.0**-16)
_TINY8 = np.float32(2.0**-8)


@numba.njit(cache=True, inline="always", error_model="numpy")
def mix64(x):
    """SplitMix64's finaliser: a bijection of uint64 whose outputs pass BigCrush for counter inputs."""
    x = (x ^ (x >> np.uint64(30))) * _M1
    x = (x ^ (x >> np.uint64(27))) * _M2
    return x ^ (x >> np.uint64(31))


@numba.njit(cache=True)
def stream_key(seed, draw):
    """The key of draw number ``draw`` of the stream ``seed``: every draw gets unrelated bits."""
    return mix64(mix64(np.uint64(seed) * _GOLDEN + np.uint64(1)) ^ (np.uint64(draw) * _M2 + _GOLDEN))


@numba.njit(cache=True, inline="always", error_model="numpy")
def _log_unit(u):
    """log u for u in [2^-25, 1], float32. u = 2^e m with m in [sqrt(1/2), sqrt(2)) by exact scalings
    (no bit casts: numba's type-based aliasing may reorder a float store and an int load of the same
    bytes), then log m = 2 atanh(s) = 2 (s + s^3/3 + ... + s^9/9), s = (m-1)/(m+1), |s| <= 0.172:
    error < 1e-9 before float32 rounding."""
    e = np.float32(0.0)
    # five branch-free halvings of the exponent range: each multiplies by 2^k where u < 2^-k
    f = np.float32(u < _TINY16)
    u = u * (np.float32(1.0) + f * np.float32(65535.0))
    e = e - f * np.float32(16.0)
    f = np.float32(u < _TINY8)
    u = u * (np.float32(1.0) + f * np.float32(255.0))
    e = e - f * np.float32(8.0)
    f = np.float32(u < np.float32(0.0625))
    u = u * (np.float32(1.0) + f * np.float32(15.0))
    e = e - f * np.float32(4.0)
    f = np.float32(u < np.float32(0.25))
    u = u * (np.float32(1.0) + f * np.float32(3.0))
    e = e - f * np.float32(2.0)
    f = np.float32(u < np.float32(0.5))
    u = u * (np.float32(1.0) + f * np.float32(1.0))
    e = e - f * np.float32(1.0)  # u in [1/2, 1] now
    f = np.float32(u <= _HALF_SQRT2)
    m = u * (np.float32(1.0) + f)
    e = e - f
    s = (m - np.float32(1.0)) / (m + np.float32(1.0))
    s2 = s * s
    series = np.float32(1.0 / 7.0) + s2 * np.float32(1.0 / 9.0)
    series = np.float32(1.0 / 5.0) + s2 * series
    series = np.float32(1.0 / 3.0) + s2 * series
    series = np.float32(1.0) + s2 * series
    return e * _LN2 + np.float32(2.0) * s * series


@numba.njit(cache=True, inline="always", error_model="numpy")
def _sin_cos_half_turn(phi):
    """sin and cos of phi in [-pi/2, pi/2], Taylor of degree 11 and 12: error < 6e-8."""
    p2 = phi * phi
    s = np.float32(1.0 / 362880.0) + p2 * np.float32(-1.0 / 39916800.0)
    s = np.float32(-1.0 / 5040.0) + p2 * s
    s = np.float32(1.0 / 120.0) + p2 * s
    s = np.float32(-1.0 / 6.0) + p2 * s
    s = phi * (np.float32(1.0) + p2 * s)
    c = np.float32(-1.0 / 3628800.0) + p2 * np.float32(1.0 / 479001600.0)
    c = np.float32(1.0 / 40320.0) + p2 * c
    c = np.float32(-1.0 / 720.0) + p2 * c
    c = np.float32(1.0 / 24.0) + p2 * c
    c = np.float32(-0.5) + p2 * c
    return s, np.float32(1.0) + p2 * c


_CHUNK = 2048  # pairs per block of fill_standard_normal: a fixed split, whatever the thread count


@numba.njit(cache=True, fastmath=True, error_model="numpy", nogil=True, parallel=True)
def fill_standard_normal(out, key):
    """Fill the float32 array ``out`` (even size, any shape, C-contiguous) with N(0, 1) samples. Pair j
    (values j and n + j) is Box-Muller of the 64 bits of counter j: the result depends on the key only.
    The pairs are filled in fixed blocks of _CHUNK spread over numba's threads, each block the same loop
    on one thread or two, so the same key gives the same bits at any planning.threads."""
    flat = out.reshape(-1)
    if flat.size % 2:
        raise ValueError("fill_standard_normal needs an even number of samples")
    key = np.uint64(key)  # a Python int arrives as int64, and int64 + uint64 is float64 in numba
    n = flat.size // 2
    first, second = flat[:n], flat[n:]
    for b in numba.prange((n + _CHUNK - 1) // _CHUNK):
        lo = b * _CHUNK
        hi = min(n, lo + _CHUNK)
        _fill_pairs(first[lo:hi], second[lo:hi], key + np.uint64(lo) * _GOLDEN)


@numba.njit(cache=True, fastmath=True, error_model="numpy", nogil=True)
def _fill_pairs(first, second, key):
    """Pairs j = 0, 1, ... of the block whose counter starts at ``key``: first[j], second[j]."""
    inv24 = np.float32(2.0**-24)
    half = np.float32(0.5)
    for j in range(first.shape[0]):
        x = mix64(key + np.uint64(j + 1) * _GOLDEN)  # 64 random bits -> two 24-bit uniforms
        u1 = (np.float32(x >> np.uint64(40)) + half) * inv24  # (0, 1]: its log is finite
        u2 = np.float32((x >> np.uint64(16)) & np.uint64(0xFFFFFF)) * inv24  # [0, 1)
        r = math.sqrt(np.float32(-2.0) * _log_unit(u1))
        # Box-Muller's angle theta = 2 pi u2 - pi; with phi = theta / 2:
        # cos theta = 1 - 2 sin^2 phi, sin theta = 2 sin phi cos phi
        sin_phi, cos_phi = _sin_cos_half_turn(np.float32(math.pi) * (u2 - half))
        first[j] = r * (np.float32(1.0) - np.float32(2.0) * sin_phi * sin_phi)
        second[j] = r * (np.float32(2.0) * sin_phi * cos_phi)
