"""All joint angles of a skeleton series, vectorised over frames.

:func:`compute_angles` is the one entry point: a :class:`~tracking.body.JointSeries` (or raw
arrays) in, a :class:`BodyAngles` out. Joints whose state is NotTracked are set to ``NaN`` before
any geometry, so every angle that needs them is ``NaN`` (missing), never zero.

Angles are in degrees: this is where skeleton geometry becomes ergonomic quantities, and every
method states its bands in degrees (:mod:`tracking.conventions` keeps radians for the tracking
math). Field names carry their unit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ergonomics._arrays import BoolArray, FloatArray
from ergonomics.angles._vectors import left_right
from ergonomics.angles.arms import arm_angles, arm_positions
from ergonomics.angles.frames import body_frames
from ergonomics.angles.legs import leg_angles, pelvis_speed
from ergonomics.angles.neck import neck_angles, neck_twist
from ergonomics.angles.trunk import trunk_angles
from ergonomics.angles.wrist import wrist_bend
from tracking.body import N_JOINTS, Joint, JointSeries, TrackingState
from tracking.conventions import NS_PER_S
from tracking.errors import ValidationError
from tracking.lastaxis import all_finite

#: Joints without which no posture can be scored at all.
CORE_JOINTS: tuple[Joint, ...] = (
    Joint.SpineBase,
    Joint.SpineShoulder,
    Joint.HipLeft,
    Joint.HipRight,
    Joint.ShoulderLeft,
    Joint.ShoulderRight,
)

#: Joints each angle group depends on (for the low-confidence masks).
_GROUP_JOINTS: dict[str, tuple[Joint, ...]] = {
    "trunk": CORE_JOINTS,
    "neck": (*CORE_JOINTS, Joint.Neck, Joint.Head),
    "arms": (
        *CORE_JOINTS,
        Joint.ElbowLeft,
        Joint.WristLeft,
        Joint.ElbowRight,
        Joint.WristRight,
    ),
    "legs": (
        Joint.HipLeft,
        Joint.KneeLeft,
        Joint.AnkleLeft,
        Joint.HipRight,
        Joint.KneeRight,
        Joint.AnkleRight,
    ),
}

WORLD_UP: tuple[float, float, float] = (0.0, 1.0, 0.0)


@dataclass(frozen=True, eq=False)
class BodyAngles:
    """Angles and body-relative distances of ``T`` frames.

    Per-body fields are ``(T,)``; per-side fields ``(T, 2)`` with column 0 = left, 1 = right.
    Degrees for ``*_deg``, metres for ``*_m``, seconds for ``t_s``. ``NaN`` = missing.
    See :mod:`ergonomics.angles.trunk`, ``neck``, ``arms``, ``wrist``, ``legs`` for the
    definitions and their sources.
    """

    t_s: FloatArray
    trunk_flexion_deg: FloatArray
    trunk_inclination_deg: FloatArray
    trunk_lateral_bend_deg: FloatArray
    trunk_twist_deg: FloatArray
    neck_flexion_deg: FloatArray
    neck_lateral_bend_deg: FloatArray
    neck_twist_deg: FloatArray
    head_inclination_deg: FloatArray
    upper_arm_flexion_deg: FloatArray
    upper_arm_abduction_deg: FloatArray
    upper_arm_elevation_deg: FloatArray
    shoulder_raise_deg: FloatArray
    elbow_flexion_deg: FloatArray
    wrist_bend_deg: FloatArray
    wrist_lateral_m: FloatArray
    shoulder_half_width_m: FloatArray
    wrist_above_shoulder_m: FloatArray
    wrist_above_head_m: FloatArray
    elbow_above_shoulder_m: FloatArray
    knee_flexion_deg: FloatArray
    ankle_height_m: FloatArray
    knee_above_ankle_m: FloatArray
    pelvis_speed_m_s: FloatArray
    low_confidence: Mapping[str, BoolArray] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.t_s.shape[0])

    def frame(self, i: int) -> dict[str, float | list[float]]:
        """Every angle of frame ``i`` as plain floats (per-side values as ``[left, right]``)."""
        out: dict[str, float | list[float]] = {}
        for name in ANGLE_FIELDS:
            v = getattr(self, name)[i]
            out[name] = [float(x) for x in v] if np.ndim(v) else float(v)
        return out

    def select(self, index: slice | npt.NDArray[np.bool_] | npt.NDArray[np.int64]) -> BodyAngles:
        """The frames ``index`` (a slice, mask or index array) as a new :class:`BodyAngles`."""
        kw = {name: getattr(self, name)[index] for name in ("t_s", *ANGLE_FIELDS)}
        low = {k: v[index] for k, v in self.low_confidence.items()}
        return BodyAngles(**kw, low_confidence=low)


#: Names of the angle/distance fields (everything but ``t_s`` and ``low_confidence``).
ANGLE_FIELDS: tuple[str, ...] = tuple(
    n for n in BodyAngles.__dataclass_fields__ if n not in ("t_s", "low_confidence")
)


def check_up(up: npt.ArrayLike) -> FloatArray:
    """``up`` as a unit ``(3,)`` vector; :class:`ValidationError` when it is not a direction."""
    arr = np.asarray(up, dtype=np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or np.linalg.norm(arr) < 1e-9:
        raise ValidationError(f"up: expected a finite non-zero 3-vector, got {up!r}")
    return np.asarray(arr / np.linalg.norm(arr))


def masked_positions(series: JointSeries) -> FloatArray:
    """``(T, 25, 3)`` float64 positions with NotTracked joints set to ``NaN``.

    Raises :class:`ValidationError` when a joint reported as Tracked or Inferred has a ``NaN``
    position (the two disagree, so the data is damaged), when timestamps do not increase, or
    when a core joint is missing in every frame.
    """
    pos = np.array(series.positions, dtype=np.float64)
    states = np.asarray(series.states)
    if pos.shape[0] == 0:
        raise ValidationError("series: no frames to analyse (T = 0)")
    finite = all_finite(pos)
    tracked = states != TrackingState.NotTracked
    bad = ~finite & tracked
    if bad.any():
        frames, joints = np.nonzero(bad)
        names = sorted({Joint(int(j)).name for j in joints})
        raise ValidationError(
            f"positions: NaN at joints marked Tracked/Inferred ({', '.join(names)}) in "
            f"{len(set(frames.tolist()))} frame(s), first at frame {int(frames[0])}"
        )
    ts = np.asarray(series.timestamp_ns)
    if ts.size > 1 and np.any(np.diff(ts) <= 0):
        raise ValidationError("timestamp_ns: timestamps must increase strictly")
    pos[~tracked] = np.nan
    # After the masking a joint is finite exactly where it was finite and not NotTracked.
    seen = finite & tracked
    never = [j.name for j in CORE_JOINTS if not seen[:, j].any()]
    if never:
        raise ValidationError(
            f"series: core joints never tracked ({', '.join(never)}); no posture can be computed"
        )
    return pos


def compute_angles(
    series: JointSeries,
    *,
    up: npt.ArrayLike = WORLD_UP,
    floor_offset_m: float = 0.0,
) -> BodyAngles:
    """Every angle of ``series`` (``T`` frames).

    Parameters
    ----------
    series
        Positions in metres in a frame where ``up`` is the vertical: the world frame (default
        ``up = +y``, floor at ``y = 0``) or a camera space with a known floor normal.
    up
        ``(3,)`` the upward vertical in the series' frame (need not be unit length).
    floor_offset_m
        Height of the frame's origin above the floor along ``up``: heights are
        ``p · up + floor_offset_m``. For a Kinect floor clip plane ``(a, b, c, d)`` pass
        ``up = (a, b, c)`` and ``floor_offset_m = d``.
    """
    return angles_from_positions(
        masked_positions(series), series, up=up, floor_offset_m=floor_offset_m
    )


def angles_from_positions(
    pos: FloatArray,
    series: JointSeries,
    *,
    up: npt.ArrayLike = WORLD_UP,
    floor_offset_m: float = 0.0,
) -> BodyAngles:
    """:func:`compute_angles` for positions already checked by :func:`masked_positions`
    (callers that need the masked positions too avoid checking them twice)."""
    u = check_up(up)
    if not np.isfinite(floor_offset_m):
        raise ValidationError(f"floor_offset_m: expected a finite number, got {floor_offset_m!r}")
    t_s = (np.asarray(series.timestamp_ns) - int(series.timestamp_ns[0])) / NS_PER_S
    frames = body_frames(pos, u)
    trunk_flex, trunk_incl, trunk_lat, trunk_twist = trunk_angles(pos, frames)
    neck_flex, neck_lat, head_incl = neck_angles(pos, frames)
    ua_flex, ua_abd, ua_elev, sh_raise, elbow = arm_angles(pos, frames)
    wrist_lat, half_width = arm_positions(pos, frames)
    knee, ankle_h, knee_above = leg_angles(pos, u, float(floor_offset_m))
    height = pos @ u
    shoulders = left_right(height, Joint.ShoulderLeft, Joint.ShoulderRight)
    wrists = left_right(height, Joint.WristLeft, Joint.WristRight)
    elbows = left_right(height, Joint.ElbowLeft, Joint.ElbowRight)
    states = np.asarray(series.states)
    low = {
        name: np.asarray((states[:, list(joints)] == TrackingState.Inferred).any(axis=1))
        for name, joints in _GROUP_JOINTS.items()
    }
    # Wrist bend and neck twist are low confidence by construction (module docstrings).
    low["wrist"] = np.ones(len(t_s), dtype=bool)
    low["neck_twist"] = np.ones(len(t_s), dtype=bool)
    ori = np.asarray(series.orientations, dtype=np.float64)
    if ori.shape[1] != N_JOINTS:
        raise ValidationError(f"orientations: expected 25 joints, got {ori.shape}")
    return BodyAngles(
        t_s=np.asarray(t_s, dtype=np.float64),
        trunk_flexion_deg=trunk_flex,
        trunk_inclination_deg=trunk_incl,
        trunk_lateral_bend_deg=trunk_lat,
        trunk_twist_deg=trunk_twist,
        neck_flexion_deg=neck_flex,
        neck_lateral_bend_deg=neck_lat,
        neck_twist_deg=neck_twist(ori),
        head_inclination_deg=head_incl,
        upper_arm_flexion_deg=ua_flex,
        upper_arm_abduction_deg=ua_abd,
        upper_arm_elevation_deg=ua_elev,
        shoulder_raise_deg=sh_raise,
        elbow_flexion_deg=elbow,
        wrist_bend_deg=wrist_bend(pos, states),
        wrist_lateral_m=wrist_lat,
        shoulder_half_width_m=half_width,
        wrist_above_shoulder_m=wrists - shoulders,
        wrist_above_head_m=wrists - height[:, Joint.Head, None],
        elbow_above_shoulder_m=elbows - shoulders,
        knee_flexion_deg=knee,
        ankle_height_m=ankle_h,
        knee_above_ankle_m=knee_above,
        pelvis_speed_m_s=pelvis_speed(pos, t_s, u),
        low_confidence=low,
    )
