"""Lift geometry from the hands: H, V and A against hand-built positions."""

from __future__ import annotations

import numpy as np
import pytest

from ergonomics.inputs import LiftInput
from ergonomics.screening.lifting import detect_lifts, hand_geometry
from ergonomics.synthetic import synthetic_positions
from tracking.body import Joint
from tracking.errors import ValidationError

UP = np.array([0.0, 1.0, 0.0])


def test_h_v_a_of_hands_in_front_and_to_the_side() -> None:
    pos = synthetic_positions(2)
    ankles = pos[:, [Joint.AnkleLeft, Joint.AnkleRight]].mean(axis=1)
    # Frame 0: hands 40 cm straight ahead (-z) at 80 cm; frame 1: 30 cm ahead, 30 cm right.
    targets = [ankles[0] + [0.0, 0.0, -0.40], ankles[1] + [0.30, 0.0, -0.30]]
    for i, p in enumerate(targets):
        pos[i, Joint.HandLeft] = pos[i, Joint.HandRight] = [p[0], 0.80, p[2]]
    h, v, a, _ = hand_geometry(pos, UP, 0.0)
    assert (
        h[0] == pytest.approx(40.0)
        and v[0] == pytest.approx(80.0)
        and a[0] == pytest.approx(0.0, abs=1e-6)
    )
    assert h[1] == pytest.approx(np.hypot(30, 30)) and a[1] == pytest.approx(45.0)


def test_one_tracked_hand_is_used_alone() -> None:
    pos = synthetic_positions(1)
    pos[0, Joint.HandLeft] = np.nan
    _, v, _, mid = hand_geometry(pos, UP, 0.0)
    np.testing.assert_allclose(mid[0], pos[0, Joint.HandRight])
    assert np.isfinite(v[0])


def test_detects_a_lift_between_two_rests() -> None:
    t = np.arange(120) / 30.0
    height = np.where(t < 2.0, 0.3, 1.2)
    mid = np.stack([np.zeros(120), height, np.zeros(120)], axis=1)
    [(origin, destination)] = detect_lifts(mid, t, UP)
    assert height[origin] == 0.3 and height[destination] == 1.2
    assert detect_lifts(mid, t, UP, min_travel_m=1.0) == []


def test_an_entered_lift_geometry_is_whole_and_in_range() -> None:
    whole = {
        "h_origin_cm": 40.0,
        "v_origin_cm": 20.0,
        "h_destination_cm": 35.0,
        "v_destination_cm": 100.0,
        "a_deg": 30.0,
    }
    assert LiftInput(name="module", weight_kg=12.0, **whole).has_geometry
    assert not LiftInput(name="module", weight_kg=12.0).has_geometry
    with pytest.raises(ValidationError, match=r"needs all of .*missing h_origin_cm"):
        LiftInput(name="module", **{**whole, "h_origin_cm": None})
    with pytest.raises(ValidationError, match=r"a_deg: expected 0\.\.180, got 200"):
        LiftInput(name="module", **{**whole, "a_deg": 200.0})
