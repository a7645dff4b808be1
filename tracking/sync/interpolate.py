"""Bring a skeleton time series to other instants: linear for positions, spherical for
orientations, never across gaps (the paper's section 4.2.4).

A joint's state at an interpolated instant is the worse of its two neighbours' states. An
instant that falls in a gap longer than ``max_gap_ns``, before the first sample or after the
last one (beyond ``extrapolate_ns``) is NotTracked with NaN positions.
"""

from __future__ import annotations

from typing import Final

import numpy as np
import numpy.typing as npt

from tracking import lastaxis
from tracking.body import JointSeries, TrackingState
from tracking.conventions import KINECT2_PERIOD_NS
from tracking.errors import ValidationError

#: Longest interval interpolated across: 1.6 frame periods, so consecutive frames with
#: acquisition jitter are bridged and a dropped frame is a gap.
DEFAULT_MAX_GAP_NS: Final = int(1.6 * KINECT2_PERIOD_NS)
#: Up to this many quaternions :func:`slerp` broadcasts its weights (few numpy calls); beyond,
#: it works component by component (broadcasting (..., 1) against (..., 4) costs several
#: times the arithmetic on long arrays).
_FEW: Final = 1024


def slerp(
    q0: npt.NDArray[np.floating], q1: npt.NDArray[np.floating], u: npt.NDArray[np.floating]
) -> npt.NDArray[np.float64]:
    """Spherical interpolation of unit quaternions ``(..., 4)`` at fractions ``u`` (``(...)``,
    broadcast); the shorter arc; NaN where either end is NaN. ``u`` outside [0, 1] extrapolates.
    """
    a = np.asarray(q0, dtype=np.float64)
    b = np.asarray(q1, dtype=np.float64)
    t = np.asarray(u, dtype=np.float64)
    # The weights are formed per quaternion (...) and applied component by component: numpy
    # broadcasting a (..., 1) array against (..., 4) costs several times the arithmetic.
    dot = lastaxis.dot(a, b)
    flip = dot < 0  # the shorter arc: b's sign turned
    dot = np.abs(dot)
    with np.errstate(invalid="ignore", divide="ignore"):
        theta = np.arccos(np.clip(dot, -1.0, 1.0))
        sin = np.sin(theta)
        near = sin < 1e-6
        w0 = np.where(near, 1.0 - t, np.sin((1.0 - t) * theta) / np.where(near, 1.0, sin))
        w1 = np.where(near, t, np.sin(t * theta) / np.where(near, 1.0, sin))
        w1 = np.where(flip, -w1, w1)
        if w0.size <= _FEW:
            # A live tick's few quaternions: the same arithmetic in a quarter of the numpy
            # calls (the sum over four components adds in the same order either way).
            q = w0[..., None] * a + w1[..., None] * b
            return np.asarray(q / np.sqrt((q * q).sum(axis=-1))[..., None])
        parts = [w0 * a[..., i] + w1 * b[..., i] for i in range(4)]
        n = np.sqrt(
            ((parts[0] * parts[0] + parts[1] * parts[1]) + parts[2] * parts[2])
            + parts[3] * parts[3]
        )
        out = np.empty((*n.shape, 4))
        for i in range(4):
            np.divide(parts[i], n, out=out[..., i])
    return out


def interpolate_series(
    series: JointSeries,
    at_ns: npt.ArrayLike,
    *,
    max_gap_ns: int = DEFAULT_MAX_GAP_NS,
    extrapolate_ns: int = 0,
) -> JointSeries:
    """``series`` at the instants ``at_ns`` (``(M,)`` int64 ns, same clock).

    Timestamps of ``series`` must increase strictly. ``extrapolate_ns`` > 0 extends the last
    two samples linearly up to that far past the end (the low-latency mode of fusion).
    """
    at = np.asarray(at_ns, dtype=np.int64)
    if at.ndim != 1:
        raise ValidationError(f"at_ns: expected shape (M,), got {at.shape}")
    ts = series.timestamp_ns
    if ts.size and np.any(np.diff(ts) <= 0):
        raise ValidationError("series timestamps must increase strictly to be interpolated")
    if max_gap_ns <= 0 or extrapolate_ns < 0:
        raise ValidationError(
            f"max_gap_ns must be > 0 and extrapolate_ns >= 0, got {max_gap_ns}, {extrapolate_ns}"
        )
    m = at.shape[0]
    positions = np.full((m, 25, 3), np.nan)
    states = np.zeros((m, 25), dtype=np.uint8)
    orientations = np.full((m, 25, 4), np.nan)
    n = ts.shape[0]
    if n == 0 or m == 0:
        return JointSeries(at, positions, states, orientations)
    # Right neighbour index, then pick the bracketing pair (i0, i1) for every instant.
    right = np.searchsorted(ts, at, side="left")
    exact = (right < n) & (ts[np.minimum(right, n - 1)] == at)
    i1 = np.clip(right, 1, n - 1) if n > 1 else np.zeros(m, dtype=np.int64)
    i0 = np.maximum(i1 - 1, 0)
    inside = (right > 0) & (right < n)
    past_end = (right >= n) & (at - ts[-1] <= extrapolate_ns) & (n > 1)
    gap_ok = (ts[i1] - ts[i0]) <= max_gap_ns
    use = exact | ((inside | past_end) & gap_ok)
    if not use.any():
        return JointSeries(at, positions, states, orientations)
    span = np.maximum(ts[i1] - ts[i0], 1).astype(np.float64)
    u = np.where(exact, 0.0, (at - ts[i0]) / span)
    # An exact hit uses that sample alone (u = 0 on the pair (k, k+1) would also do, but the
    # last sample has no right neighbour).
    k0 = np.where(exact, np.minimum(right, n - 1), i0)
    k1 = np.where(exact, k0, i1)
    p0 = series.positions[k0].astype(np.float64)
    p1 = series.positions[k1].astype(np.float64)
    pos = p0 + u[:, None, None] * (p1 - p0)
    st = np.minimum(series.states[k0], series.states[k1])
    ori = slerp(series.orientations[k0], series.orientations[k1], u[:, None])
    positions[use] = pos[use]
    states[use] = st[use]
    orientations[use] = ori[use]
    missing = states == TrackingState.NotTracked
    positions[missing] = np.nan
    return JointSeries(at, positions, states, orientations)
