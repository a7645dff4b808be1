"""ISO 11226 and EN 1005-4 zones on synthetic postures with known angles."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ergonomics._arrays import onsets
from ergonomics.angles import compute_angles, posture_flags
from ergonomics.methods import en1005_4, iso11226
from ergonomics.methods.zones import Zone
from ergonomics.synthetic import synthetic_series
from tracking.body import Joint, TrackingState


def _iso(**angles: float) -> dict[str, float]:
    a = compute_angles(synthetic_series(1, **angles))
    return {z.body_part: float(z.zone[0]) for z in iso11226.assess(a, posture_flags(a))}


@pytest.mark.parametrize(
    ("flex", "zone"),
    [
        (20.0, Zone.ACCEPTABLE),
        (21.0, Zone.CONDITIONAL),
        (60.0, Zone.CONDITIONAL),
        (61.0, Zone.NOT_RECOMMENDED),
    ],
)
def test_iso_trunk_inclination(flex: float, zone: Zone) -> None:
    assert _iso(trunk_flexion=flex, neck_flexion=-flex + 0.0)["trunk inclination"] == zone


@pytest.mark.parametrize(
    ("elev", "zone"),
    [(20.0, Zone.ACCEPTABLE), (40.0, Zone.CONDITIONAL), (61.0, Zone.NOT_RECOMMENDED)],
)
def test_iso_upper_arm(elev: float, zone: Zone) -> None:
    assert _iso(upper_arm_flexion=elev)["upper arm elevation"] == zone


def test_iso_holding_time_curve() -> None:
    assert iso11226.holding_time_s("trunk", np.array([20.0, 60.0])).tolist() == [240.0, 60.0]
    a = compute_angles(synthetic_series(1, trunk_flexion=40.0, neck_flexion=-40.0))
    z = {s.body_part: s for s in iso11226.assess(a, posture_flags(a))}["trunk inclination"]
    assert z.max_hold_s[0] == pytest.approx(150.0)


def test_iso_kneeling_and_raised_shoulder_not_recommended() -> None:
    assert _iso(knee_flexion=(90.0, 0.0))["kneeling or squatting"] == Zone.NOT_RECOMMENDED
    assert _iso(shoulder_raise=15.0)["shoulder raised"] == Zone.NOT_RECOMMENDED


def _en(frames: int, **angles: object) -> dict[str, object]:
    a = compute_angles(synthetic_series(frames, **angles))  # type: ignore[arg-type]
    return {z.body_part: z for z in en1005_4.assess(a)}


def test_en_arm_frequency_decides_the_mid_band() -> None:
    t = np.arange(1800)
    slow = _en(1800, upper_arm_flexion=np.where(t % 1800 < 300, 40.0, 0.0))["upper arm elevation"]
    fast = _en(1800, upper_arm_flexion=np.where(t % 300 < 60, 40.0, 0.0))["upper arm elevation"]
    assert np.nanmax(slow.zone) == Zone.ACCEPTABLE  # type: ignore[attr-defined]
    assert np.nanmax(fast.zone) == Zone.CONDITIONAL  # type: ignore[attr-defined]
    assert np.nanmax(fast.frequency_per_min) >= 2.0  # type: ignore[attr-defined]


def test_en_static_trunk_flexion_over_60_not_recommended() -> None:
    z = _en(300, trunk_flexion=70.0, neck_flexion=-70.0)["trunk flexion"]
    assert z.zone[-1] == Zone.NOT_RECOMMENDED  # type: ignore[attr-defined]


def test_en_asymmetry() -> None:
    z = _en(60, trunk_twist=15.0)["trunk asymmetry"]
    assert z.zone[0] == Zone.CONDITIONAL  # type: ignore[attr-defined]
    assert _en(60, trunk_twist=9.0)["trunk asymmetry"].zone[0] == Zone.ACCEPTABLE  # type: ignore[attr-defined]


def test_en_a_tracking_gap_is_no_movement() -> None:
    # The arm held at 40° for 20 s, with tracking gaps of 0.2 s every 2 s: no movement into
    # the 20-60° band happens after the first frame, so the band stays acceptable (< 2/min);
    # counting each return from a gap as a movement would read 30/min.
    frames = 600
    held = synthetic_series(frames, upper_arm_flexion=40.0)
    pos = np.array(held.positions)
    states = np.array(held.states)
    gaps = (np.arange(frames) % 60) >= 54
    gaps[:54] = False
    for j in (Joint.ElbowLeft, Joint.ElbowRight):
        pos[gaps, j] = np.nan
        states[gaps, j] = TrackingState.NotTracked
    a = compute_angles(dataclasses.replace(held, positions=pos, states=states))
    arm = {z.body_part: z for z in en1005_4.assess(a)}["upper arm elevation"]
    assert np.isnan(arm.zone[gaps]).all()
    assert np.nanmax(arm.frequency_per_min) < 2.0
    assert np.nanmax(arm.zone) == Zone.ACCEPTABLE


def test_onsets_skip_unknown_frames() -> None:
    mask = np.array([0, 1, 1, 0, 1, 0, 0, 1], dtype=bool)
    known = np.array([1, 1, 0, 0, 1, 1, 0, 1], dtype=bool)
    # Plain: every False -> True step. With known frames: frame 4 follows the known frame 1
    # (in range), so it is no onset; frame 7 follows the known frame 5 (out of range).
    assert np.flatnonzero(onsets(mask)).tolist() == [1, 4, 7]
    assert np.flatnonzero(onsets(mask, known)).tolist() == [1, 7]
    with pytest.raises(ValueError, match="known has shape"):
        onsets(mask, known[:3])
