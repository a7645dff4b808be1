"""Trunk angles: flexion, inclination, lateral bending and twist.

Definitions
-----------
* **Trunk inclination** (ISO 11226:2000, 4.2): angle between the vertical and the trunk line
  (here SpineBase → SpineShoulder, the Kinect stand-ins for the greater trochanter → C7 line),
  unsigned, ``[0, 180]``.
* **Trunk flexion** (RULA/REBA "trunk flexion", McAtamney & Corlett 1993; Hignett & McAtamney
  2000): the trunk line projected on the pelvis sagittal plane, angle from the vertical, positive
  forward, negative in extension.
* **Lateral bending**: angle of the trunk line out of the pelvis sagittal plane, positive towards
  the right. Measured as ``asin`` so it stays defined when the trunk is bent far forward.
* **Twist** (axial rotation): angle from the hip line to the shoulder line about the trunk line,
  both projected on the plane normal to the trunk line, positive when the upper body turns to
  the left (right shoulder forward). Upright this is the horizontal-plane angle; bent forward
  the horizontal projection would mix lateral bending into the twist (at 60° flexion a 6°
  side bend reads as a 10° twist and flips RULA's and REBA's "twisted" flag), the trunk-normal
  plane does not.
"""

from __future__ import annotations

import numpy as np

from ergonomics.angles._vectors import FloatArray, asin_deg, atan2_deg, cross, dot, reject, unit
from ergonomics.angles.frames import BodyFrames
from tracking.body import Joint


def trunk_angles(
    positions: FloatArray, frames: BodyFrames
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """``(flexion, inclination, lateral_bend, twist)`` in degrees, each ``(T,)``."""
    trunk = positions[:, Joint.SpineShoulder] - positions[:, Joint.SpineBase]
    u, r, f = frames.up, frames.pelvis_right, frames.pelvis_forward
    flexion = atan2_deg(dot(trunk, f), dot(trunk, u))
    inclination = np.degrees(np.arccos(np.clip(dot(unit(trunk), u), -1.0, 1.0)))
    lateral = asin_deg(dot(unit(trunk), r))
    shoulders = positions[:, Joint.ShoulderRight] - positions[:, Joint.ShoulderLeft]
    axis = unit(trunk)
    s_t = unit(reject(shoulders, axis))
    r_t = unit(reject(r, axis))
    twist = atan2_deg(dot(axis, cross(r_t, s_t)), dot(r_t, s_t))
    return flexion, np.asarray(inclination), lateral, twist
