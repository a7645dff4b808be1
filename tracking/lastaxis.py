"""Reductions over a short last axis (3-vectors, quaternions), written out component by
component.

numpy reduces a contiguous last axis of length 3 or 4 one group at a time: on the
``(sensors, bodies, 25, 3)`` arrays of a fusion tick ``x.sum(axis=-1)`` costs about six times
``x[..., 0] + x[..., 1] + x[..., 2]`` (16 us against 2.5 us for 6 x 6 x 25 joints, numpy 2.4,
one core), and ``np.linalg.norm(x, axis=-1)`` and ``np.isfinite(x).all(axis=-1)`` likewise.
The written-out sums add in numpy's order (sequentially: it sums fewer than eight terms
that way), so the results are bit-identical to ``np.sum(a * b, axis=-1)`` and
``np.linalg.norm``. On a few dozen vectors (one person's joints) the call overhead is what
counts and ``np.sum`` (two calls instead of six) is the faster: :func:`dot` takes it there.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]


#: Up to this many values (vectors x components) :func:`dot` reduces with ``np.sum``.
_FEW = 128


def dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """``(...)`` the sum over the last axis of ``a * b`` (``(..., D)``, broadcast)."""
    if a.size <= _FEW and b.size <= _FEW:
        return np.asarray((a * b).sum(axis=-1))
    out = a[..., 0] * b[..., 0]
    for i in range(1, a.shape[-1]):
        out += a[..., i] * b[..., i]
    return np.asarray(out)


def norm(x: FloatArray) -> FloatArray:
    """``(...)`` Euclidean length of vectors ``(..., D)``."""
    return np.asarray(np.sqrt(dot(x, x)))


def all_finite(x: FloatArray) -> npt.NDArray[np.bool_]:
    """``(...)`` whether every component of ``(..., D)`` (``D >= 2``) is finite."""
    f = np.isfinite(x)
    out = f[..., 0] & f[..., 1]
    for i in range(2, x.shape[-1]):
        out &= f[..., i]
    return out
