"""Wrist bend from the Kinect v2 hand joints (low confidence), where they are reliable.

Kinect v2 gives only Hand, HandTip and Thumb beyond the wrist, so flexion/extension and
radial/ulnar deviation cannot be told apart and wrist twist cannot be seen at all (see the
ergonomics methods note, section 3.1). The value here is the total bend between the forearm
(Elbow → Wrist) and the hand axis (Wrist → HandTip), unsigned, in degrees.

The Wrist → HandTip segment is about 0.1 m long, so a hand-joint error of 10–20 mm already
turns it by 6–11°, a whole RULA wrist band. The bend is therefore measured only in frames where
the SDK reports all four joints (Elbow, Wrist, Hand, HandTip) as Tracked; where any of them is
Inferred or NotTracked it is ``NaN`` here, and the scoring uses the entered wrist bend, by
default neutral (:mod:`ergonomics.scoring`, as the methods note advises: "gate each scored item
on joint tracking confidence, and fall back to expert input when tracking is lost", section
3.2). Every consumer must treat even a measured value as low confidence; an entered wrist bend
overrides it.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from ergonomics.angles._vectors import FloatArray, angle_between_deg
from tracking.body import Joint, TrackingState

#: (elbow, wrist, hand, hand tip) per side, left then right.
HAND_JOINTS = (
    (Joint.ElbowLeft, Joint.WristLeft, Joint.HandLeft, Joint.HandTipLeft),
    (Joint.ElbowRight, Joint.WristRight, Joint.HandRight, Joint.HandTipRight),
)


def wrist_bend(positions: FloatArray, states: npt.NDArray[np.uint8] | None = None) -> FloatArray:
    """``(T, 2)`` total wrist bend in degrees (left, right); ``NaN`` where a joint of
    :data:`HAND_JOINTS` is missing or, given ``states`` ``(T, 25)``, not Tracked."""
    out = []
    for joints in HAND_JOINTS:
        elbow, wrist, _hand, tip = joints
        bend = angle_between_deg(
            positions[:, wrist] - positions[:, elbow], positions[:, tip] - positions[:, wrist]
        )
        if states is not None:
            tracked = (np.asarray(states)[:, list(joints)] == TrackingState.Tracked).all(axis=1)
            bend = np.where(tracked, bend, np.nan)
        out.append(bend)
    return np.stack(out, axis=1)
