"""Yes/no posture items derived from :class:`~ergonomics.angles.body.BodyAngles`.

Each flag is a float array: 1.0 yes, 0.0 no, ``NaN`` unknown (an input angle is missing).
The thresholds are :class:`~ergonomics.angles.thresholds.Thresholds`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ergonomics._arrays import FloatArray, either, flag
from ergonomics.angles.body import BodyAngles
from ergonomics.angles.thresholds import Thresholds


@dataclass(frozen=True, eq=False)
class PostureFlags:
    """Derived items; body fields ``(T,)``, per-side fields ``(T, 2)`` (left, right)."""

    trunk_twisted: FloatArray
    trunk_side_bent: FloatArray
    neck_twisted: FloatArray
    neck_side_bent: FloatArray
    shoulder_raised: FloatArray
    arm_abducted: FloatArray
    across_midline: FloatArray
    out_to_side: FloatArray
    wrist_above_shoulder: FloatArray
    wrist_above_head: FloatArray
    elbow_above_shoulder: FloatArray
    walking: FloatArray
    unilateral: FloatArray
    kneeling: FloatArray
    squatting: FloatArray
    knee_bent: FloatArray
    support_knee_bent: FloatArray


def posture_flags(a: BodyAngles, th: Thresholds | None = None) -> PostureFlags:
    """The yes/no items of ``a`` with thresholds ``th`` (defaults: :class:`Thresholds`)."""
    th = th or Thresholds()
    tw, lat = a.trunk_twist_deg, a.trunk_lateral_bend_deg
    ntw, nlat = a.neck_twist_deg, a.neck_lateral_bend_deg
    lateral, half = a.wrist_lateral_m, a.shoulder_half_width_m
    ankle = a.ankle_height_m
    diff = np.abs(ankle[:, 0] - ankle[:, 1])
    unilateral = flag(diff > th.unilateral_m, diff)
    kneeling_side = flag(a.knee_above_ankle_m < th.kneeling_m, a.knee_above_ankle_m)
    kneeling = either(kneeling_side[:, 0], kneeling_side[:, 1])
    knee_bent = flag(a.knee_flexion_deg > th.knee_bent_deg, a.knee_flexion_deg)
    both_deep = flag((a.knee_flexion_deg > th.squat_knee_deg).all(axis=1), *a.knee_flexion_deg.T)
    squatting = np.where(kneeling == 1.0, 0.0, both_deep)
    # The support leg is the one with the lower ankle (the other foot is lifted).
    support = np.where(ankle[:, 0] <= ankle[:, 1], 0, 1)
    support_knee = np.where(support == 1, knee_bent[:, 1], knee_bent[:, 0])
    support_bent = flag(support_knee == 1.0, support_knee, diff)
    return PostureFlags(
        trunk_twisted=flag(np.abs(tw) > th.twist_deg, tw),
        trunk_side_bent=flag(np.abs(lat) > th.side_bend_deg, lat),
        neck_twisted=flag(np.abs(ntw) > th.twist_deg, ntw),
        neck_side_bent=flag(np.abs(nlat) > th.side_bend_deg, nlat),
        shoulder_raised=flag(a.shoulder_raise_deg > th.shoulder_raise_deg, a.shoulder_raise_deg),
        arm_abducted=flag(a.upper_arm_abduction_deg > th.abduction_deg, a.upper_arm_abduction_deg),
        across_midline=flag(lateral < 0.0, lateral),
        out_to_side=flag(lateral > half + th.out_to_side_m, lateral, half),
        wrist_above_shoulder=flag(a.wrist_above_shoulder_m >= 0.0, a.wrist_above_shoulder_m),
        wrist_above_head=flag(a.wrist_above_head_m >= 0.0, a.wrist_above_head_m),
        elbow_above_shoulder=flag(a.elbow_above_shoulder_m >= 0.0, a.elbow_above_shoulder_m),
        walking=flag(a.pelvis_speed_m_s > th.walking_speed_m_s, a.pelvis_speed_m_s),
        unilateral=unilateral,
        kneeling=kneeling,
        squatting=np.asarray(squatting),
        knee_bent=knee_bent,
        support_knee_bent=support_bent,
    )
