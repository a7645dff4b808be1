"""Running median of the angles over a short window before they are scored.

Why: RULA, REBA and OWAS score *postures* an observer sees held, not single-frame spikes
(McAtamney & Corlett 1993 and Hignett & McAtamney 2000 score the posture held longest or
adopted most often; ISO 11226 and EN 1005-4 call a posture static only when it is held for
4 s or more). A markerless skeleton jitters by a few degrees from frame to frame (hand joints by
far more), so an angle that sits near a band edge flips the score back and forth within a
held posture. A centred running median over ``window_s`` (default 1 s,
:attr:`~ergonomics.angles.thresholds.Thresholds.posture_window_s`) removes excursions shorter
than half the window and keeps steps and plateaus where they are (a median, unlike a mean,
does not smear a step), which is the low-pass filtering the methods note recommends for
Kinect angles (``ergonomics-methods.md`` section 3.2, "Low-pass filter the angles").

It is applied in :func:`ergonomics.scoring.score_frames`, so every source (ground truth,
fused skeleton, one camera, a live window) goes through the same filter.

Missing data stays missing: a frame whose angle is ``NaN`` stays ``NaN``, and the median of a
frame is taken over the finite frames of its own run only (the values between two gaps), so a
value is never carried across a gap, and it is never invented.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
from scipy.ndimage import median_filter

from ergonomics._arrays import FloatArray, runs
from ergonomics.angles.body import ANGLE_FIELDS, BodyAngles


def window_frames(t_s: FloatArray, window_s: float) -> int:
    """Odd number of frames spanning ``window_s`` at the series' median frame period (>= 1)."""
    if window_s <= 0 or t_s.size < 2:
        return 1
    period = float(np.median(np.diff(t_s)))
    if not np.isfinite(period) or period <= 0:
        return 1
    n = round(window_s / period)
    return max(n | 1, 1)


def running_median(values: FloatArray, size: int) -> FloatArray:
    """Centred running median over ``size`` frames along axis 0 of ``values`` (``(T, ...)``).

    Each column is filtered within its runs of finite values (the window is cut at the ends of
    a run, repeating its end value, ``scipy.ndimage.median_filter`` mode ``nearest``); ``NaN``
    frames stay ``NaN``. ``size <= 1`` returns a copy.
    """
    v = np.array(values, dtype=np.float64)
    if size <= 1 or v.shape[0] < 2:
        return v
    flat = v.reshape(v.shape[0], -1)
    out = flat.copy()
    for c in range(flat.shape[1]):
        col = flat[:, c]
        finite = np.isfinite(col)
        if finite.all():
            out[:, c] = median_filter(col, size=size, mode="nearest")
            continue
        for start, stop in zip(*runs(finite), strict=True):
            if stop - start > 1:
                out[start:stop, c] = median_filter(col[start:stop], size=size, mode="nearest")
    return out.reshape(v.shape)


def smooth_angles(angles: BodyAngles, window_s: float) -> BodyAngles:
    """``angles`` with every angle and distance field replaced by its running median over
    ``window_s`` seconds (:func:`running_median`); ``t_s`` and the low-confidence masks are
    kept. ``window_s <= 0`` or a one-frame series returns ``angles`` itself."""
    size = window_frames(angles.t_s, window_s)
    if size <= 1:
        return angles
    # Any: dataclasses.replace types ** by the union of every field's type.
    smoothed: dict[str, Any] = {
        name: running_median(getattr(angles, name), size) for name in ANGLE_FIELDS
    }
    return dataclasses.replace(angles, **smoothed)
