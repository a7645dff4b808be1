"""Neck and head angles relative to the trunk.

Definitions
-----------
* **Neck flexion** (RULA/REBA): the Neck → Head line in the trunk's sagittal plane, angle from the
  trunk axis, positive forward, negative in extension.
* **Neck lateral bending**: angle of that line out of the trunk's sagittal plane, positive right.
* **Head inclination** (ISO 11226:2000, 4.1): the Neck → Head line against the vertical, in the
  pelvis sagittal plane, positive forward.
* **Neck twist**: axial rotation of the Neck bone relative to the SpineShoulder bone, from the
  SDK joint orientations (a swing–twist split about the bone's ``y`` axis, which the Kinect v2 SDK
  points along the bone). Positions alone cannot show a head turn, so this is ``NaN`` wherever
  orientations are missing, and it is a low-confidence value (Kinect v2 has no face orientation
  in the body stream).
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from ergonomics.angles._vectors import FloatArray, asin_deg, atan2_deg, dot, unit
from ergonomics.angles.frames import BodyFrames
from tracking.body import Joint
from tracking.lastaxis import all_finite, norm


def neck_angles(
    positions: FloatArray, frames: BodyFrames
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``(neck_flexion, neck_lateral_bend, head_inclination)`` in degrees, each ``(T,)``."""
    neck = positions[:, Joint.Head] - positions[:, Joint.Neck]
    flexion = atan2_deg(dot(neck, frames.trunk_forward), dot(neck, frames.trunk_axis))
    lateral = asin_deg(dot(unit(neck), frames.trunk_right))
    head = atan2_deg(dot(neck, frames.pelvis_forward), dot(neck, frames.up))
    return flexion, lateral, head


def neck_twist(orientations: FloatArray) -> FloatArray:
    """Twist of the Neck bone about its axis relative to SpineShoulder, degrees, (-180, 180]."""
    q_parent = orientations[:, Joint.SpineShoulder]
    q_neck = orientations[:, Joint.Neck]
    out = np.full(orientations.shape[0], np.nan)
    ok = all_finite(q_parent) & all_finite(q_neck)
    ok &= (norm(q_parent) > 1e-9) & (norm(q_neck) > 1e-9)
    if ok.any():
        # Scalar-last (x, y, z, w) as the SDK and scipy use (tracking.conventions).
        rel = (Rotation.from_quat(q_parent[ok]).inv() * Rotation.from_quat(q_neck[ok])).as_quat()
        twist = 2.0 * np.degrees(np.arctan2(rel[:, 1], rel[:, 3]))
        out[ok] = (twist + 180.0) % 360.0 - 180.0
    return out
