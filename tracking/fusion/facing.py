"""Front/rear detection per body and frame, and un-mirroring of rear views (the paper's 4.2.2).

The Kinect SDK "always presents the skeleton data as if the user were facing the camera":
in a rear view the joints sit where they were measured but their labels are exchanged left
for right. The labelled skeleton therefore *always* looks front-facing to its own camera, and
the shoulder line alone cannot tell front from rear. Three cues can, and are summed into one
score (positive: front):

* ``view`` (weight :attr:`FacingConfig.view`): the shoulder/hip line of the labelled skeleton
  against the camera's viewing direction. For a mirroring SDK it only says what the SDK
  believes (front); it is the tie-breaker when nothing else is known.
* ``feet``: the feet point forward. The vector ankle -> foot is physical, labels do not turn
  it; when the labelled forward (from the shoulder and hip lines) points against it, the
  labels are mirrored. Weighted by how long and how well tracked the foot vectors are, and
  only while the shins stand upright (kneeling, the feet point backwards).
* ``prior``: the person's left-right axis from the previous fused skeleton (consensus of all
  views). A labelled left-right axis against it means mirrored labels.
* ``motion``: people walk forwards. When the person moves faster than ``walk_speed``, a
  labelled forward against the direction of motion means mirrored labels. It carries the side
  views at the edge of the frustum, where one half of the body is out of view and neither the
  feet nor the shoulder line can be measured.
* ``collar``: the tracking states of the collar (shoulder) joints, the paper's discrete cue:
  both shoulders not Tracked count as weak rear evidence.

Vectors are horizontal: projected on the floor plane (the world's ``+y`` is up, see
:mod:`tracking.conventions`). The detection is invariant under any rotation of the whole
scene about the vertical.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from tracking import lastaxis
from tracking.body import MIRROR, Joint, TrackingState

FloatArray = npt.NDArray[np.float64]

#: Tracking states as plain ints (an IntEnum attribute costs a Python call in the hot path).
_NOT_TRACKED: Final = int(TrackingState.NotTracked)
_TRACKED: Final = int(TrackingState.Tracked)

_SL, _SR = int(Joint.ShoulderLeft), int(Joint.ShoulderRight)
_HL, _HR = int(Joint.HipLeft), int(Joint.HipRight)
_AL, _AR = int(Joint.AnkleLeft), int(Joint.AnkleRight)
_FL, _FR = int(Joint.FootLeft), int(Joint.FootRight)
_KL, _KR = int(Joint.KneeLeft), int(Joint.KneeRight)
_NECK = int(Joint.Neck)
#: Knees, ankles, feet (left, right each), gathered at once by :func:`feet_direction`.
_LEGS: Final = np.array([_KL, _KR, _AL, _AR, _FL, _FR])
#: The joints whose tracking says how far the feet cue can be trusted.
_FEET_ANKLES: Final = np.array([_FL, _FR, _AL, _AR])


@dataclass(frozen=True)
class FacingConfig:
    """Weights of the cues (see the module docstring); ``min_feet_m`` is the horizontal foot
    vector length (m, both feet summed) and ``walk_speed`` the speed (m/s) at which the feet
    and motion cues count fully."""

    view: float = 0.3
    feet: float = 1.0
    prior: float = 1.0
    motion: float = 1.0
    collar: float = 0.2
    min_feet_m: float = 0.12
    walk_speed: float = 0.6


def _xz(v: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Horizontal part of ``(..., 3)`` vectors (world ``+y`` up) as a unit ``(..., 3)`` vector
    with ``y = 0`` (NaN when it vanishes) and its length."""
    x, z = v[..., 0], v[..., 2]
    n = np.sqrt(x * x + z * z)
    inv = 1.0 / np.where(n > 1e-9, n, np.nan)
    out = v * inv[..., None]
    out[..., 1] = 0.0
    return out, n


def _pair_sum(p: FloatArray, a: int, b: int, c: int, d: int) -> FloatArray:
    """``(p[a] - p[b]) + (p[c] - p[d])`` over the joint axis, a NaN pair counting as zero."""
    v1 = p[..., a, :] - p[..., b, :]
    v2 = p[..., c, :] - p[..., d, :]
    ok1 = ~np.isnan(v1)
    ok2 = ~np.isnan(v2)
    s = np.where(ok1, v1, 0.0) + np.where(ok2, v2, 0.0)
    return np.asarray(np.where(ok1 | ok2, s, np.nan))


def _left_to_forward(lat: FloatArray) -> FloatArray:
    """``left x up`` for horizontal ``(..., 3)`` vectors and ``up = +y``: ``(-z, 0, x)``
    (the 3 x 3 product written out: as a matmul it is mostly call overhead)."""
    out = np.empty(np.shape(lat))
    out[..., 0] = -lat[..., 2]
    out[..., 1] = lat[..., 1]
    out[..., 2] = lat[..., 0]
    return out


def lateral_axis(positions: FloatArray) -> FloatArray:
    """``(..., 3)`` horizontal unit vector from the body's right to its left as labelled
    (shoulder and hip lines summed) of bodies ``(..., 25, 3)``; NaN when undefined."""
    return _xz(_pair_sum(np.asarray(positions, dtype=np.float64), _SL, _SR, _HL, _HR))[0]


def lateral_axis_of_four(four: FloatArray) -> FloatArray:
    """:func:`lateral_axis` of bodies given only by their shoulders and hips ``(..., 4, 3)``,
    in the order left shoulder, right shoulder, left hip, right hip."""
    return _xz(_pair_sum(four, 0, 1, 2, 3))[0]


def forward_axis(positions: FloatArray) -> FloatArray:
    """``(..., 3)`` the labelled forward direction, ``left x up`` (horizontal, unit)."""
    return _left_to_forward(lateral_axis(positions))


def feet_direction(positions: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Horizontal ankle -> foot direction of the feet of upright legs, summed:
    ``(unit (..., 3), length (...))``; labels do not change it (both feet point the same way).
    A leg counts only while its shin stands upright (knee at least 0.7 of the shin length
    above the ankle): a kneeling leg's foot points backwards."""
    legs = np.asarray(positions, dtype=np.float64)[..., _LEGS, :]  # one gather: (..., 6, 3)
    knee, ankle, foot = legs[..., 0:2, :], legs[..., 2:4, :], legs[..., 4:6, :]
    shin = knee - ankle  # (..., 2, 3): both legs
    upright = shin[..., 1] > 0.7 * lastaxis.norm(shin)  # NaN compares False, silently
    v = foot - ankle
    nan = np.isnan(v)
    use = upright & ~(nan[..., 0] | nan[..., 1] | nan[..., 2])
    v = np.where(use[..., None], v, 0.0)
    return _xz(v[..., 0, :] + v[..., 1, :])


def _dot(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(a[..., 0] * b[..., 0] + a[..., 2] * b[..., 2])


def user_rotation(positions: FloatArray, camera_position: FloatArray) -> FloatArray:
    """``(...)`` eq. (2)'s ``phi``: signed angle (rad, about ``+y``) from the direction
    "towards the camera" to the body's forward direction, in ``(-pi, pi]``; 0 = facing the
    camera, ``+-pi`` = back to it. Bodies ``(..., 25, 3)``, cameras ``(..., 3)``, world frame."""
    fwd = forward_axis(positions)
    to_cam, _ = _xz(np.asarray(camera_position) - positions[..., _NECK, :])
    cos = _dot(fwd, to_cam)
    sin = to_cam[..., 2] * fwd[..., 0] - to_cam[..., 0] * fwd[..., 2]
    return np.asarray(np.arctan2(sin, cos))


def rear_score(
    positions: FloatArray,
    states: npt.NDArray[np.uint8],
    camera_position: FloatArray,
    prior_lateral: FloatArray | None = None,
    velocity: FloatArray | None = None,
    config: FacingConfig = FacingConfig(),
    *,
    lateral: FloatArray | None = None,
) -> FloatArray:
    """``(...)`` front/rear evidence of labelled bodies ``(..., 25, 3)`` (world frame, ``+y``
    up): positive says the labels are as measured (a front view), negative says mirrored (a
    rear view). ``camera_position`` ``(..., 3)``; ``prior_lateral`` ``(..., 3)`` the person's
    right-to-left axis and ``velocity`` ``(..., 3)`` (m/s) its motion, if known (NaN rows:
    unknown). ``lateral``: :func:`lateral_axis` of ``positions`` if the caller has it."""
    lat = lateral_axis(positions) if lateral is None else lateral
    fwd = _left_to_forward(lat)
    to_cam, _ = _xz(np.asarray(camera_position) - positions[..., _NECK, :])
    view = _dot(fwd, to_cam)
    score = config.view * np.where(np.isnan(view), 0.0, view)
    feet, length = feet_direction(positions)
    k = (states[..., _FEET_ANKLES] != _NOT_TRACKED).view(np.uint8)
    feet_ok = (k[..., 0] + k[..., 1] + k[..., 2] + k[..., 3]) / 4.0
    # Lengths are >= 0: np.minimum alone clips them (np.clip costs several times its call).
    reliability = np.minimum(np.where(np.isnan(length), 0.0, length) / config.min_feet_m, 1.0)
    along = _dot(fwd, feet)
    score = score + config.feet * reliability * feet_ok * np.where(np.isnan(along), 0.0, along)
    if prior_lateral is not None:
        agree = _dot(lat, prior_lateral)
        score = score + config.prior * np.where(np.isnan(agree), 0.0, agree)
    if velocity is not None:
        heading, speed = _xz(velocity)
        moving = np.minimum(np.where(np.isnan(speed), 0.0, speed) / config.walk_speed, 1.0)
        ahead = _dot(fwd, heading)
        score = score + config.motion * moving * np.where(np.isnan(ahead), 0.0, ahead)
    collar_lost = (states[..., _SL] != _TRACKED) & (states[..., _SR] != _TRACKED)
    return np.asarray(score - config.collar * collar_lost)


def unmirror(values: npt.NDArray[np.generic], rear: npt.ArrayLike) -> npt.NDArray[np.generic]:
    """Exchange left and right labels of rear views: ``values`` ``(..., 25, *rest)`` where the
    leading axes ``(...)`` match ``rear``; rows of front views are returned unchanged.
    Applying it twice with the same ``rear`` is the identity."""
    rear = np.asarray(rear, dtype=bool)
    arr = np.asarray(values)
    extra = arr.ndim - rear.ndim - 1
    mask = rear.reshape(rear.shape + (1,) * (extra + 1))
    return np.asarray(np.where(mask, arr[(..., MIRROR) + (slice(None),) * extra], arr))
