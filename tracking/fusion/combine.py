"""One fused joint from several views: weighted mean, fused orientation, confidence, state.

Every function works on arrays whose first axis is the view (sensor) axis ``S``; the rest
``(...)`` is typically ``(persons, 25)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from tracking import lastaxis
from tracking.body import TrackingState

FloatArray = npt.NDArray[np.float64]

#: Tracking states as plain ints (an IntEnum attribute costs a Python call in the hot path).
_NOT_TRACKED: Final = int(TrackingState.NotTracked)
_INFERRED: Final = int(TrackingState.Inferred)
_TRACKED: Final = int(TrackingState.Tracked)


@dataclass(frozen=True)
class Combined:
    """The fused joints.

    Attributes
    ----------
    positions : (..., 3)
        Weighted mean (m); NaN where no view has the joint.
    orientations : (..., 4)
        Weighted quaternion mean ``(x, y, z, w)``; NaN where no view has one.
    confidence : (...)
        In [0, 1]: ``1 - prod_s (1 - w_s)`` of the view weights clipped to [0, 1] (how likely
        at least one good view saw the joint); 0 for a fallback.
    states : (...)
        Tracked when Tracked views carry most of the weight, Inferred when any view has the
        joint, NotTracked otherwise.
    contributors : (S, ...)
        Which views carry weight.
    fallback : (...)
        True where every weight was zero and the plain mean of the available views was used.
    """

    positions: FloatArray
    orientations: FloatArray
    confidence: FloatArray
    states: npt.NDArray[np.uint8]
    contributors: npt.NDArray[np.bool_]
    fallback: npt.NDArray[np.bool_]


def weighted_mean(values: FloatArray, weights: FloatArray) -> FloatArray:
    """``(..., D)`` mean over the view axis 0 of ``values`` ``(S, ..., D)`` with ``weights``
    ``(S, ...)``; NaN values carry no weight; NaN where the weights sum to zero."""
    ok = np.asarray(lastaxis.all_finite(values))
    w = np.where(ok, weights, 0.0)
    return _mean_of_finite(values, ok, w)


def _mean_of_finite(values: FloatArray, ok: npt.NDArray[np.bool_], w: FloatArray) -> FloatArray:
    """:func:`weighted_mean` where ``ok`` (S, ...) marks the finite values and ``w`` is zero
    wherever ``ok`` is not (the masks computed once by the caller)."""
    total = w.sum(axis=0)
    s = (w[..., None] * np.where(ok[..., None], values, 0.0)).sum(axis=0)
    total[total <= 0] = np.nan  # NaN, not a division by zero: no warning to silence
    return np.asarray(s / total[..., None])


def quaternion_mean(quats: FloatArray, weights: FloatArray) -> FloatArray:
    """``(..., 4)`` weighted mean of unit quaternions ``(S, ..., 4)``: each is flipped into the
    hemisphere of the heaviest one, summed with its weight and normalised (the first-order
    approximation of the eigenvector mean, exact for equal rotations; Markley et al. 2007)."""
    ok = np.asarray(lastaxis.all_finite(quats))
    w = np.where(ok, weights, 0.0)
    q = np.where(ok[..., None], quats, 0.0)
    # The heaviest view's quaternion of every joint: a gather over the flattened (...) axes.
    flat = q.reshape(q.shape[0], -1, 4)
    ref = flat[w.argmax(axis=0).reshape(-1), np.arange(flat.shape[1])].reshape(q.shape[1:])
    dot = lastaxis.dot(q, ref)
    ws = np.where(dot < 0, -w, w)
    s = (ws[..., None] * q).sum(axis=0)
    n = lastaxis.norm(s)[..., None]
    n[n <= 1e-12] = np.nan
    return np.asarray(s / n)


def combine(
    positions: FloatArray,
    orientations: FloatArray,
    states: npt.NDArray[np.uint8],
    weights: FloatArray,
) -> Combined:
    """Fuse views ``(S, ..., 3)`` / ``(S, ..., 4)`` / ``(S, ...)`` with ``weights`` ``(S, ...)``.

    Fallback: where every weight of a joint is zero but some view has it, the plain mean of
    those views is used (flagged in :attr:`Combined.fallback`, confidence 0, state Inferred).
    """
    have = lastaxis.all_finite(positions) & (states != _NOT_TRACKED)
    w = np.where(have & (weights == weights), weights, 0.0)  # NaN weights (x != x) count 0
    total = w.sum(axis=0)
    fallback = (total <= 0) & have.any(axis=0)
    if fallback.any():
        w = np.where(fallback[None], have.astype(np.float64), w)
        total = w.sum(axis=0)
    # ``w`` is zero wherever a position is not finite (``have`` implies finite).
    pos = _mean_of_finite(positions, have, w)
    ori = quaternion_mean(orientations, w)
    # np.minimum/np.maximum: the same values as np.clip at a fraction of its call overhead.
    # np.multiply.reduce is np.prod without its Python-level wrapper.
    confidence = 1.0 - np.multiply.reduce(1.0 - np.minimum(np.maximum(w, 0.0), 1.0), axis=0)
    confidence[fallback] = 0.0
    tracked_share = np.where(states == _TRACKED, w, 0.0).sum(axis=0)
    out_states = np.where((tracked_share > 0.5 * total) & ~fallback, _TRACKED, _INFERRED)
    out_states[~(total > 0)] = _NOT_TRACKED
    return Combined(
        positions=pos,
        orientations=ori,
        confidence=confidence,
        states=out_states.astype(np.uint8),
        contributors=w > 0,
        fallback=fallback,
    )


def quaternion_multiply(a: FloatArray, b: FloatArray) -> FloatArray:
    """Hamilton product ``a * b`` of quaternions ``(..., 4)`` ``(x, y, z, w)`` (broadcast):
    the rotation ``b`` followed by ``a``."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a), -1, 0)
    bx, by, bz, bw = np.moveaxis(np.asarray(b), -1, 0)
    return np.stack(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ],
        axis=-1,
    )


def quaternion_left_matrix(a: FloatArray) -> FloatArray:
    """``(..., 4, 4)`` the matrix ``L(a)`` of the left product: ``a * b = L(a) @ b`` for
    quaternions ``(x, y, z, w)``, so that one rotation applied to many quaternions is a single
    matrix product (:func:`quaternion_multiply` written as a linear map of ``b``)."""
    ax, ay, az, aw = np.moveaxis(np.asarray(a, dtype=np.float64), -1, 0)
    rows = [
        [aw, -az, ay, ax],
        [az, aw, -ax, ay],
        [-ay, ax, aw, az],
        [-ax, -ay, -az, aw],
    ]
    return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)


def fill_missing(
    positions: FloatArray,
    memory: FloatArray,
    weights: FloatArray | None = None,
    *,
    measured: npt.NDArray[np.bool_] | None = None,
) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
    """Fill joints no view has from the person's last known skeleton (short drop-outs).

    ``positions`` (P, 25, 3) with NaN joints, ``memory`` (P, 25, 3) each joint's last known
    position (NaN: never seen, or seen too long ago to be of use). The memory is moved
    rigidly onto the present joints (a turn about the vertical and a translation, least
    squares over the joints both have, weighted by ``weights`` (P, 25) if given), and the
    missing joints are taken from it. Returns the
    positions and ``(P, 25)`` which joints were filled. A person with fewer than three joints
    in common keeps its NaN joints. ``measured``: ``all_finite(positions)`` if the caller
    has it."""
    if measured is None:
        measured = np.asarray(lastaxis.all_finite(positions))
    missing = ~measured
    if not missing.any():  # the usual tick: nothing to fill, no fit to make
        return positions.copy(), missing
    both = np.asarray(measured & lastaxis.all_finite(memory))
    w = both * (1.0 if weights is None else np.where(both, weights, 0.0) + 1e-6 * both)
    total = w.sum(axis=1)
    ok = (both.sum(axis=1) >= 3) & (total > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        wn = w / np.where(total > 0, total, 1.0)[:, None]
    a = np.where(both[..., None], memory, 0.0)
    b = np.where(both[..., None], positions, 0.0)
    ca = np.matmul(wn[:, None], a)[:, 0]
    cb = np.matmul(wn[:, None], b)[:, 0]
    da, db = a - ca[:, None], b - cb[:, None]
    # Yaw about +y that best maps memory onto now (2-D Kabsch in the x-z plane).
    sin = (wn * (da[..., 2] * db[..., 0] - da[..., 0] * db[..., 2])).sum(axis=1)
    cos = (wn * (da[..., 0] * db[..., 0] + da[..., 2] * db[..., 2])).sum(axis=1)
    yaw = np.arctan2(sin, cos)
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    m = memory - ca[:, None]
    moved = np.stack([c * m[..., 0] + s * m[..., 2], m[..., 1], -s * m[..., 0] + c * m[..., 2]], -1)
    moved = moved + cb[:, None]
    fill = missing & ok[:, None] & lastaxis.all_finite(moved)
    return np.where(fill[..., None], moved, positions), fill
