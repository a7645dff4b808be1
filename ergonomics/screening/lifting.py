"""Stress screening of a lift (e.g. a battery module): NIOSH lifting index and EAWS load points
from the tracked hands plus the entered weight.

Measured (NIOSH Applications Manual definitions, section 2.5.3 of the methods note):

* **H**: horizontal distance from the midpoint between the ankles to the point on the floor
  below the midpoint of the hands (Kinect Hand joints, the palm centres);
* **V**: height of the hands' midpoint above the floor;
* **D**: ``|V destination − V origin|``;
* **A**: angle between the ankle-midpoint → hands line and the mid-sagittal line, on the floor.
  The manual defines the sagittal line by the neutral body position, so the feet (Ankle →
  Foot) give the forward direction, the pelvis where the feet are missing.
* **F**: lifts per minute over the analysed time (unless entered).

Lifts are found where the hands rest (speed below ``still_m_s`` for at least ``min_still_s``)
at two heights at least ``min_travel_m`` apart, one after the other; origin and destination can
instead be entered as instants. Weight, coupling, duration category and significant control are
entered.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ergonomics._arrays import FloatArray, runs
from ergonomics.angles._vectors import left_right
from ergonomics.angles.body import BodyAngles
from ergonomics.inputs import LiftInput, StationInput
from ergonomics.methods import eaws, kim, niosh
from ergonomics.provenance import Sourced, derived, entered, measured
from tracking.body import Joint
from tracking.errors import ValidationError
from tracking.lastaxis import all_finite, norm


@dataclass(frozen=True)
class HandPoint:
    """NIOSH geometry at one frame (cm, degrees)."""

    frame: int
    time_s: float
    h_cm: float
    v_cm: float
    a_deg: float


@dataclass(frozen=True)
class LiftEvent:
    """One lift from ``origin`` to ``destination``."""

    origin: HandPoint
    destination: HandPoint


@dataclass(frozen=True)
class LiftScreening:
    """Screening result of one entered lift."""

    name: str
    events: tuple[LiftEvent, ...]
    geometry: dict[str, Sourced[float]]
    frequency_per_min: Sourced[float]
    rnle: niosh.NioshResult | None
    lift: niosh.Lift | None
    eaws_load_points: Sourced[float]
    kim_posture_points: Sourced[float]
    note: str = ""


def _horizontal(v: FloatArray, up: FloatArray) -> FloatArray:
    return np.asarray(v - (v @ up)[..., None] * up)


def hand_geometry(
    positions: FloatArray, up: FloatArray, floor_offset_m: float
) -> tuple[FloatArray, ...]:
    """``(H_cm, V_cm, A_deg, hands_mid)`` per frame; ``hands_mid`` is ``(T, 3)`` metres."""
    hands = left_right(positions, Joint.HandLeft, Joint.HandRight)
    # The midpoint of the tracked hands; one hand alone where the other is missing.
    seen = all_finite(hands)
    count = seen.sum(axis=1).astype(np.float64)
    total = np.where(seen[..., None], hands, 0.0).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mid = total / np.where(count > 0, count, np.nan)[:, None]
    ankles = left_right(positions, Joint.AnkleLeft, Joint.AnkleRight).mean(axis=1)
    rel = _horizontal(mid - ankles, up)
    h = norm(rel) * 100.0
    v = (mid @ up + floor_offset_m) * 100.0
    feet = left_right(positions, Joint.FootLeft, Joint.FootRight) - left_right(
        positions, Joint.AnkleLeft, Joint.AnkleRight
    )
    fwd = _horizontal(feet.mean(axis=1), up)
    hip = positions[:, Joint.HipRight] - positions[:, Joint.HipLeft]
    pelvis_fwd = np.cross(up, _horizontal(hip, up))
    fwd = np.where(np.isnan(fwd).any(axis=-1, keepdims=True), pelvis_fwd, fwd)
    cos = np.einsum("ij,ij->i", rel, fwd) / (norm(rel) * norm(fwd))
    a = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return h, v, a, mid


def _running_mean(x: FloatArray, half: int) -> FloatArray:
    """Centred NaN-aware running mean of ``(T, 3)`` ``x`` over ``2 half + 1`` frames."""
    ok = all_finite(x)
    c = np.concatenate([np.zeros((1, 3)), np.cumsum(np.where(ok[:, None], x, 0.0), axis=0)])
    k = np.concatenate([[0], np.cumsum(ok)])
    idx = np.arange(x.shape[0])
    lo, hi = np.maximum(idx - half, 0), np.minimum(idx + half, x.shape[0] - 1) + 1
    count = (k[hi] - k[lo]).astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        out = (c[hi] - c[lo]) / count[:, None]
    return np.where(ok[:, None], out, np.nan)


def detect_lifts(
    hands_mid: FloatArray,
    t_s: FloatArray,
    up: FloatArray,
    *,
    still_m_s: float = 0.15,
    min_still_s: float = 0.3,
    min_travel_m: float = 0.25,
    smooth_s: float = 0.3,
) -> list[tuple[int, int]]:
    """``(origin_frame, destination_frame)`` of each lift or lowering in the hand trajectory.

    The hands' midpoint is first averaged over ``smooth_s`` (centred): Kinect Hand joints jitter
    by 10-20 mm from frame to frame, which over the speed's four-frame difference alone reads as
    0.1-0.5 m/s while the hands rest.
    """
    n = hands_mid.shape[0]
    if n < 3:
        return []
    span = float(t_s[-1] - t_s[0])
    fps = (n - 1) / span if span > 0 else 30.0
    half = max(round(smooth_s * fps / 2), 0)
    mid = _running_mean(hands_mid, half) if half > 0 else hands_mid
    idx = np.arange(n)
    step = max(2, half)
    lo, hi = np.maximum(idx - step, 0), np.minimum(idx + step, n - 1)
    speed = norm(mid[hi] - mid[lo]) / np.maximum(t_s[hi] - t_s[lo], 1e-9)
    starts, stops = runs(np.nan_to_num(speed, nan=np.inf) < still_m_s)
    rests = [
        (a, b) for a, b in zip(starts, stops, strict=True) if t_s[b - 1] - t_s[a] >= min_still_s
    ]
    height = hands_mid @ up
    out = []
    for (a0, b0), (a1, b1) in itertools.pairwise(rests):
        if abs(np.nanmean(height[a1:b1]) - np.nanmean(height[a0:b0])) >= min_travel_m:
            out.append((int(b0 - 1), int(a1)))
    return out


def _point(frame: int, t_s: FloatArray, h: FloatArray, v: FloatArray, a: FloatArray) -> HandPoint:
    return HandPoint(frame, float(t_s[frame]), float(h[frame]), float(v[frame]), float(a[frame]))


def kim_posture_points(angles: BodyAngles, frame: int, kneeling_or_squatting: bool) -> float:
    """KIM-LHC 2001 posture rating at the lift's origin: 1 upright, 2 slightly bent or twisted,
    4 far bent (> 60°) or bent and twisted, 8 far bent and twisted or kneeling/crouching."""
    incl = float(angles.trunk_inclination_deg[frame])
    twisted = abs(float(angles.trunk_twist_deg[frame])) > 20.0
    if kneeling_or_squatting or (incl > 60.0 and twisted):
        return kim.POSTURE_RATINGS["bent and twisted"]
    if incl > 60.0 or (incl > 20.0 and twisted):
        return kim.POSTURE_RATINGS["low bent"]
    if incl > 20.0 or twisted:
        return kim.POSTURE_RATINGS["slightly bent"]
    return kim.POSTURE_RATINGS["upright"]


#: Minutes of lifting per shift assumed for each NIOSH duration category (EAWS/KIM time rating).
LIFTING_MINUTES = {"short": 60.0, "moderate": 120.0}


def screen_lift(
    lift: LiftInput,
    positions: FloatArray,
    angles: BodyAngles,
    station: StationInput,
    *,
    up: FloatArray,
    floor_offset_m: float = 0.0,
    kneeling_or_squatting: FloatArray | None = None,
) -> LiftScreening:
    """NIOSH and EAWS section 3 screening of ``lift`` against the tracked hands."""
    t_s = angles.t_s
    h, v, a, mid = hand_geometry(positions, up, floor_offset_m)
    if lift.has_geometry:  # measured at the workplace for this task: it comes first
        pairs = []
        how = "entered geometry"
    elif lift.origin_s is not None and lift.destination_s is not None:
        pairs = [
            (
                int(np.argmin(np.abs(t_s - lift.origin_s))),
                int(np.argmin(np.abs(t_s - lift.destination_s))),
            )
        ]
        how = "entered instants"
    else:
        pairs = detect_lifts(mid, t_s, up)
        how = "detected from the hand trajectory"
    events = tuple(LiftEvent(_point(o, t_s, h, v, a), _point(d, t_s, h, v, a)) for o, d in pairs)
    minutes = max(float(t_s[-1] - t_s[0]) / 60.0, 1e-9) if t_s.size > 1 else 1e-9
    freq = (
        lift.sourced("frequency_per_min")
        if lift.frequency_per_min is not None
        else derived(len(events) / minutes, f"{len(events)} lift(s) in {minutes:.2f} min")
    )
    if not events and not lift.has_geometry:
        note = (
            "no lift found in the hand trajectory: enter the lift's origin and destination "
            "(heights, distances, asymmetry) with its task on the station form"
        )
        return LiftScreening(
            lift.name, events, {}, freq, None, None, entered(0.0, note), entered(0.0), note
        )
    if events:
        ev = events[0]
        origin, destination = ev.origin, ev.destination
        geo = {
            "h_origin_cm": measured(origin.h_cm),
            "v_origin_cm": measured(origin.v_cm),
            "a_origin_deg": measured(origin.a_deg),
            "h_destination_cm": measured(destination.h_cm),
            "v_destination_cm": measured(destination.v_cm),
            "a_destination_deg": measured(destination.a_deg),
        }
        if not all(np.isfinite(g.value) for g in geo.values()):
            raise ValidationError(
                f"lift {lift.name!r}: hands or ankles not tracked at the lift's origin/destination"
            )
    else:  # the geometry entered with the task at the station
        geo = {
            "h_origin_cm": entered(float(lift.h_origin_cm or 0.0)),
            "v_origin_cm": entered(float(lift.v_origin_cm or 0.0)),
            "a_origin_deg": entered(float(lift.a_deg or 0.0)),
            "h_destination_cm": entered(float(lift.h_destination_cm or 0.0)),
            "v_destination_cm": entered(float(lift.v_destination_cm or 0.0)),
            "a_destination_deg": entered(float(lift.a_deg or 0.0)),
        }
        if lift.frequency_per_min is None:
            freq = entered(0.2, "default")  # NIOSH's lowest frequency: no lift seen to count
    rnle = niosh.Lift(
        load=lift.weight_kg,
        max_load=lift.max_weight_kg,
        h_origin=float(geo["h_origin_cm"].value),
        v_origin=float(geo["v_origin_cm"].value),
        v_destination=float(geo["v_destination_cm"].value),
        a_origin=float(geo["a_origin_deg"].value),
        h_destination=float(geo["h_destination_cm"].value),
        a_destination=float(geo["a_destination_deg"].value),
        frequency=float(freq.value),
        duration=lift.duration,
        coupling=lift.coupling,
        significant_control=lift.significant_control,
    )
    result = niosh.lifting_index(rnle, rounding="none")
    if events:
        frame = events[0].origin.frame
        kneel = bool(kneeling_or_squatting is not None and kneeling_or_squatting[frame] == 1.0)
        posture: Sourced[float] = derived(
            kim_posture_points(angles, frame, kneel), "trunk posture at the origin"
        )
    else:  # no frame of the lift to read the trunk at
        posture = entered(kim.POSTURE_RATINGS["upright"], "default")
    ops = float(freq.value) * LIFTING_MINUTES.get(lift.duration, station.shift_min)
    points = eaws.load_handling_points(
        lift.weight_kg,
        gender=station.gender,
        posture_points=float(posture.value),
        operations_per_shift=ops,
        condition_points=lift.condition_points,
    )
    return LiftScreening(
        lift.name,
        events,
        geo,
        freq,
        result,
        rnle,
        derived(
            points, f"KIM-LHC 2001 scheme, {ops:.0f} lifts per shift (EAWS section 3 estimate)"
        ),
        posture,
        how,
    )
