"""Knee flexion and the quantities leg-support, kneeling and squatting are judged from.

Definitions
-----------
* **Knee flexion**: angle between thigh (Hip → Knee) and shank (Knee → Ankle); 0 is straight.
* **Ankle height**: ankle above the floor along ``up`` (metres), given the floor offset.
* **Knee above ankle**: knee height minus ankle height; near zero when the shank lies on the floor
  (kneeling).
* **Pelvis speed**: horizontal speed of SpineBase (m/s), central differences over about a
  third of a second so that joint jitter does not read as walking.
"""

from __future__ import annotations

import numpy as np

from ergonomics.angles._vectors import FloatArray, angle_between_deg, dot, reject
from tracking.body import Joint
from tracking.lastaxis import norm

_LEG_JOINTS = (
    (Joint.HipLeft, Joint.KneeLeft, Joint.AnkleLeft),
    (Joint.HipRight, Joint.KneeRight, Joint.AnkleRight),
)


def leg_angles(
    positions: FloatArray, up: FloatArray, floor_offset_m: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(knee_flexion_deg, ankle_height_m, knee_above_ankle_m)``, each ``(T, 2)``."""
    hip = positions[:, [j[0] for j in _LEG_JOINTS]]
    knee = positions[:, [j[1] for j in _LEG_JOINTS]]
    ankle = positions[:, [j[2] for j in _LEG_JOINTS]]
    flexion = angle_between_deg(knee - hip, ankle - knee)
    ankle_h = dot(ankle, up) + floor_offset_m
    knee_h = dot(knee, up) + floor_offset_m
    return flexion, ankle_h, knee_h - ankle_h


def pelvis_speed(
    positions: FloatArray, t_s: FloatArray, up: FloatArray, half_window: int = 5
) -> FloatArray:
    """``(T,)`` horizontal SpineBase speed in m/s (``NaN`` where the pelvis is missing)."""
    n = positions.shape[0]
    pelvis = positions[:, Joint.SpineBase]
    if n < 2:
        return np.full(n, np.nan) if n else np.zeros(0)
    idx = np.arange(n)
    lo = np.maximum(idx - half_window, 0)
    hi = np.minimum(idx + half_window, n - 1)
    disp = reject(pelvis[hi] - pelvis[lo], np.broadcast_to(up, (n, 3)))
    dt = t_s[hi] - t_s[lo]
    with np.errstate(invalid="ignore", divide="ignore"):
        speed = norm(disp) / np.where(dt > 0, dt, np.nan)
    return np.asarray(speed)
