"""Upper-arm and elbow angles, per side, relative to the trunk frame.

Definitions
-----------
* **Upper-arm elevation** (ISO 11226:2000, 4.3): angle between the upper arm (Shoulder → Elbow)
  and the downward trunk axis, unsigned.
* **Upper-arm flexion** (RULA/REBA): the elevation, negative (extension) when the arm points
  mainly backwards, i.e. its backward component exceeds its sideways one. Using the elevation
  rather than a sagittal projection keeps the angle defined for an arm raised sideways, which
  RULA scores by its elevation plus the abduction adjustment.
* **Upper-arm abduction**: angle of the upper arm out of the trunk's sagittal plane towards the
  arm's own side (negative: across the body).
* **Shoulder raise**: angle of SpineShoulder → Shoulder above the plane normal to the trunk axis
  (RULA/REBA "shoulder is raised", ISO 11226 "raised shoulder").
* **Elbow flexion**: angle between upper arm and forearm (Elbow → Wrist); 0 is a straight arm.

Side index 0 is the left arm, 1 the right arm.
"""

from __future__ import annotations

import numpy as np

from ergonomics.angles._vectors import (
    FloatArray,
    angle_between_deg,
    asin_deg,
    dot,
    left_right,
    unit,
)
from ergonomics.angles.frames import BodyFrames
from tracking.body import Joint

#: (shoulder, elbow, wrist) per side.
ARM_JOINTS = (
    (Joint.ShoulderLeft, Joint.ElbowLeft, Joint.WristLeft),
    (Joint.ShoulderRight, Joint.ElbowRight, Joint.WristRight),
)


def side_axes(frames: BodyFrames) -> FloatArray:
    """``(T, 2, 3)``: the trunk's lateral axis pointing to each side (left = −right)."""
    return np.stack([-frames.trunk_right, frames.trunk_right], axis=1)


def arm_angles(
    positions: FloatArray, frames: BodyFrames
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(flexion, abduction, elevation, shoulder_raise, elbow_flexion)``, degrees, ``(T, 2)``."""
    sh, el, wr = (left_right(positions, a, b) for a, b in zip(*ARM_JOINTS, strict=True))
    side = side_axes(frames)
    axis = frames.trunk_axis[:, None, :]
    fwd = frames.trunk_forward[:, None, :]
    upper = unit(el - sh)
    elevation = np.degrees(np.arccos(np.clip(-dot(upper, axis), -1.0, 1.0)))
    along_side = dot(upper, side)
    backwards = dot(upper, fwd) < -np.abs(along_side)
    flexion = np.where(backwards, -elevation, elevation)
    abduction = asin_deg(along_side)
    spine_shoulder = positions[:, Joint.SpineShoulder][:, None, :]
    raise_ = asin_deg(dot(unit(sh - spine_shoulder), axis))
    elbow = angle_between_deg(el - sh, wr - el)
    return np.asarray(flexion), abduction, np.asarray(elevation), raise_, elbow


def arm_positions(positions: FloatArray, frames: BodyFrames) -> tuple[FloatArray, FloatArray]:
    """``(wrist_lateral_m, shoulder_half_width_m)``, each ``(T, 2)``.

    ``wrist_lateral_m`` is the wrist's distance from the trunk midline (SpineShoulder) along the
    trunk's lateral axis towards the arm's own side: negative means the hand works across the
    body's midline (RULA lower-arm adjustment).
    """
    side = side_axes(frames)
    mid = positions[:, Joint.SpineShoulder][:, None, :]
    sh, _, wr = (left_right(positions, a, b) for a, b in zip(*ARM_JOINTS, strict=True))
    return dot(wr - mid, side), dot(sh - mid, side)
