"""The true vertical from the skeleton, for recordings without a floor estimate.

Trunk and neck angles are measured against "up". A floor plane (the Kinect v2 SDK's floor clip
plane, or a registration's floor-aligned world) gives it; a recording without one (the Azure
Kinect body-tracking CSVs) has only the camera's own ``+y``, which is off by the camera's
pitch and roll (9-14 deg on a tripod tilted down at a person). The skeleton gives the
vertical back: a person standing upright has the line from the ankles to the neck along the
vertical (within a few degrees; the body's own sway averages out over many standing frames).

:func:`estimate_up`: standing frames are those whose ankle-to-neck length is within 5 % of
the recording's longest (95th percentile), with both knees nearly straight; ``up`` is the
normalised mean of their ankle-midpoint-to-neck directions, ``sd_deg`` the angular spread of
one frame's direction and ``ci95_deg`` the 95 % bound of the mean (spread over the square root
of the independent samples, one per half second); the floor lies at the feet's lowest points
(2nd percentile of the foot joints' heights along ``up``).
:func:`check_up_against_skeleton` compares the ``up`` an analysis uses with the skeleton's:
the angle between them, and whether the skeleton stands on its head (its neck below its
ankles along ``up``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from ergonomics.angles._vectors import left_right
from tracking.body import Joint
from tracking.lastaxis import all_finite, dot, norm

FloatArray = npt.NDArray[np.float64]

#: A frame is standing when its ankle-to-neck length is at least this share of the 95th pct.
STANDING_SHARE: Final = 0.95
#: Largest knee bend (deg, hip-knee-ankle from straight) of a standing frame.
MAX_KNEE_BEND_DEG: Final = 20.0
#: Fewest standing frames for an estimate.
MIN_STANDING: Final = 15
#: Frames per independent direction sample (about half a second at 30 Hz).
CORRELATED_FRAMES: Final = 15
#: 95 % bound (deg) beyond which the skeleton's up is too uncertain to rely on.
MAX_UP_CI95_DEG: Final = 3.0
#: Angle (deg) between the analysis' up and the skeleton's beyond which a warning is given.
MAX_UP_DISAGREEMENT_DEG: Final = 5.0


@dataclass(frozen=True)
class UpEstimate:
    """``up`` ``(3,)`` unit vector in the positions' frame, its per-frame spread and the 95 %
    bound of the mean (deg), the standing frames it came from, and ``source``."""

    up: FloatArray
    sd_deg: float
    ci95_deg: float
    standing_frames: int
    floor_offset_m: float = 0.0
    source: str = "skeleton: ankle-to-neck direction of standing frames, floor at the feet"


def _angle_deg(u: FloatArray, v: FloatArray) -> FloatArray:
    c = dot(u, v) / (norm(u) * norm(v))
    return np.asarray(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def estimate_up(positions: FloatArray) -> UpEstimate | str:
    """The vertical from ``positions`` ``(T, 25, 3)`` (m, NaN where a joint is missing), or
    a sentence saying why it cannot be estimated (module docstring)."""
    p = np.asarray(positions, dtype=np.float64)
    # The ankles' midpoint, or the one ankle seen (NaN where neither is: no empty-mean warning).
    both = left_right(p, Joint.AnkleLeft, Joint.AnkleRight)
    seen = all_finite(both)
    count = seen.sum(axis=1)
    summed = np.where(seen[..., None], both, 0.0).sum(axis=1)
    ankles = np.where(count[:, None] > 0, summed / np.maximum(count, 1)[:, None], np.nan)
    vec = p[:, Joint.Neck] - ankles
    length = norm(vec)
    bend = []
    for hip, knee, ankle in (
        (Joint.HipLeft, Joint.KneeLeft, Joint.AnkleLeft),
        (Joint.HipRight, Joint.KneeRight, Joint.AnkleRight),
    ):
        bend.append(180.0 - _angle_deg(p[:, hip] - p[:, knee], p[:, ankle] - p[:, knee]))
    knee_bend = np.fmax(*bend)
    ok = np.isfinite(length) & np.isfinite(knee_bend)
    if ok.sum() < MIN_STANDING:
        return f"only {int(ok.sum())} frames show the neck, hips, knees and ankles"
    tall = np.quantile(length[ok], 0.95)
    standing = ok & (length >= STANDING_SHARE * tall) & (knee_bend <= MAX_KNEE_BEND_DEG)
    n = int(standing.sum())
    if n < MIN_STANDING:
        return f"only {n} frames show the person standing upright ({MIN_STANDING} needed)"
    dirs = vec[standing] / length[standing, None]
    up = dirs.mean(axis=0)
    up /= np.linalg.norm(up)
    spread = float(np.sqrt(np.mean(_angle_deg(dirs, up[None]) ** 2)))
    n_eff = max(n / CORRELATED_FRAMES, 1.0)
    # Per axis the spread is spread / sqrt(2); the 2-D 95 % bound of the mean is 2.45 sd.
    ci95 = 2.45 * spread / np.sqrt(2.0) / np.sqrt(n_eff)
    # The floor: the feet's lowest points (2nd percentile of the foot joints' heights).
    feet = p[:, [Joint.FootLeft, Joint.FootRight]].reshape(-1, 3) @ up
    feet = feet[np.isfinite(feet)]
    offset = -float(np.quantile(feet, 0.02)) if feet.size else -float(np.nanmin(ankles @ up))
    return UpEstimate(up, spread, float(ci95), n, offset)


@dataclass(frozen=True)
class VerticalCheck:
    """Which ``up`` an analysis used and where it came from (``source``), the skeleton's own
    estimate (``None`` with ``reason`` when it has none), their ``angle_deg`` and warnings."""

    up: FloatArray
    source: str
    skeleton: UpEstimate | None
    angle_deg: float | None
    upside_down: bool
    warnings: tuple[str, ...]
    reason: str | None = None

    def to_dict(self) -> dict[str, object]:
        return {
            "up": [round(float(v), 4) for v in self.up],
            "source": self.source,
            "skeleton_up": None if self.skeleton is None
            else [round(float(v), 4) for v in self.skeleton.up],
            "skeleton_up_ci95_deg": None if self.skeleton is None
            else round(self.skeleton.ci95_deg, 2),
            "skeleton_standing_frames": None if self.skeleton is None
            else self.skeleton.standing_frames,
            "angle_to_skeleton_up_deg": None if self.angle_deg is None
            else round(self.angle_deg, 2),
            "upside_down": self.upside_down,
            "warnings": list(self.warnings),
            "reason": self.reason,
        }  # fmt: skip


def check_up_against_skeleton(
    positions: FloatArray, up: FloatArray, source: str, *, from_floor: bool = True
) -> VerticalCheck:
    """Compare the ``up`` ``(3,)`` an analysis uses (from ``source``) with the skeleton's.
    ``from_floor`` says whether that up rests on a measured floor (a floor clip plane, a
    registration's floor, the skeleton's own estimate); when it does not (a camera's own
    ``+y``) and the skeleton cannot check it either, that is warned about."""
    u = np.asarray(up, dtype=np.float64)
    u = u / np.linalg.norm(u)
    est = estimate_up(positions)
    warnings: list[str] = []
    if isinstance(est, str):
        if not from_floor:
            warnings.append(
                f"the up used ({source}) rests on no floor and the skeleton cannot check it "
                f"({est}): trunk and neck angles are off by the camera's tilt, unknown here; "
                "register the cameras on a floor or record a few seconds of upright standing"
            )
        return VerticalCheck(u, source, None, None, False, tuple(warnings), reason=est)
    angle = float(_angle_deg(u, est.up))
    upside_down = angle > 90.0
    if upside_down:
        warnings.append(
            f"the skeleton stands on its head against the up used ({source}; "
            f"{angle:.0f} deg apart): the scores are meaningless; check the camera's mounting "
            "or the registration's floor"
        )
    elif angle > max(MAX_UP_DISAGREEMENT_DEG, est.ci95_deg):
        warnings.append(
            f"the up used ({source}) is {angle:.1f} deg off the skeleton's standing vertical: "
            "trunk and neck angles are off by about as much; register the cameras on a floor "
            "(a recording with floor estimates) or analyse one camera's stream"
        )
    if est.ci95_deg > MAX_UP_CI95_DEG:
        warnings.append(
            f"the skeleton's vertical is uncertain by {est.ci95_deg:.1f} deg (95 %, "
            f"{est.standing_frames} standing frames): record the person standing upright for "
            "a few seconds"
        )
    return VerticalCheck(u, source, est, angle, upside_down, tuple(warnings))
