"""Vector helpers over ``(..., 3)`` arrays; ``NaN`` in, ``NaN`` out, angles in degrees."""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from tracking.lastaxis import norm

FloatArray = npt.NDArray[np.float64]


def dot(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise dot product of ``(..., 3)`` arrays."""
    return np.asarray(np.einsum("...i,...i->...", a, b))


def unit(v: FloatArray) -> FloatArray:
    """``v`` scaled to length 1 along the last axis; zero-length vectors become ``NaN``."""
    n = norm(v)[..., None]
    with np.errstate(invalid="ignore", divide="ignore"):
        out = v / np.where(n > 1e-12, n, np.nan)
    return np.asarray(out)


def left_right(a: npt.NDArray[Any], left: int, right: int) -> npt.NDArray[Any]:
    """``a[:, [left, right]]`` (joints along axis 1) as a view, not a copy: the left and right
    joints of a Kinect pair lie 4 indices apart, so a strided slice holds both. Gathering two
    joints of ``(T, 25, 3)`` positions by a list costs as much as the arithmetic done on them;
    for reading only (the view shares memory with ``a``)."""
    if right <= left:
        raise ValueError(f"left_right: right joint {right} must come after left joint {left}")
    return a[:, left : right + 1 : right - left]


def reject(v: FloatArray, axis: FloatArray) -> FloatArray:
    """The part of ``v`` orthogonal to the unit vector(s) ``axis`` (Gram–Schmidt step)."""
    return np.asarray(v - dot(v, axis)[..., None] * axis)


def angle_between_deg(a: FloatArray, b: FloatArray) -> FloatArray:
    """Unsigned angle between ``a`` and ``b`` in degrees, in ``[0, 180]``."""
    c = np.clip(dot(unit(a), unit(b)), -1.0, 1.0)
    return np.asarray(np.degrees(np.arccos(c)))


def atan2_deg(y: FloatArray, x: FloatArray) -> FloatArray:
    """``atan2`` in degrees; ``NaN`` where both components are ``NaN`` or either is."""
    return np.asarray(np.degrees(np.arctan2(y, x)))


def asin_deg(x: FloatArray) -> FloatArray:
    """``asin`` in degrees of a cosine-like value, clipped to ``[-1, 1]`` against rounding."""
    return np.asarray(np.degrees(np.arcsin(np.clip(x, -1.0, 1.0))))


def cross(a: FloatArray, b: FloatArray) -> FloatArray:
    """Row-wise cross product."""
    return np.asarray(np.cross(a, b))
