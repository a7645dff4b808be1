"""Angle geometry: known synthetic angles are recovered; invariances; NaN propagation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ergonomics.angles import compute_angles, posture_flags
from ergonomics.synthetic import synthetic_positions, synthetic_series
from tracking.body import Joint, JointSeries, TrackingState
from tracking.errors import ValidationError

angle = st.floats(min_value=-30.0, max_value=80.0, allow_nan=False)
yaw = st.floats(min_value=-180.0, max_value=180.0, allow_nan=False)
FAST = settings(max_examples=40, deadline=None)


def _rotated(series: JointSeries, rot: np.ndarray, shift: np.ndarray) -> JointSeries:
    return JointSeries(
        timestamp_ns=series.timestamp_ns,
        positions=series.positions @ rot.T + shift,
        states=series.states,
        orientations=series.orientations,
    )


def _rot_y(deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


@FAST
@given(flexion=angle)
def test_known_trunk_flexion_is_recovered(flexion: float) -> None:
    a = compute_angles(synthetic_series(1, trunk_flexion=flexion))
    assert a.trunk_flexion_deg[0] == pytest.approx(flexion, abs=1e-6)
    assert a.trunk_inclination_deg[0] == pytest.approx(abs(flexion), abs=1e-6)


@FAST
@given(lateral=st.floats(min_value=-40, max_value=40), flexion=angle)
def test_known_lateral_bend_is_recovered_at_any_flexion(lateral: float, flexion: float) -> None:
    a = compute_angles(synthetic_series(1, trunk_flexion=flexion, trunk_lateral=lateral))
    assert a.trunk_lateral_bend_deg[0] == pytest.approx(lateral, abs=1e-6)
    assert a.trunk_flexion_deg[0] == pytest.approx(flexion, abs=1e-6)


@FAST
@given(
    twist=st.floats(min_value=-60, max_value=60),
    flexion=st.floats(min_value=0, max_value=80),
    lateral=st.floats(min_value=-20, max_value=20),
)
def test_twist_is_measured_about_the_trunk_line_at_any_flexion(
    twist: float, flexion: float, lateral: float
) -> None:
    a = compute_angles(
        synthetic_series(1, trunk_twist=twist, trunk_flexion=flexion, trunk_lateral=lateral)
    )
    assert a.trunk_twist_deg[0] == pytest.approx(twist, abs=1e-6)


def test_side_bend_bent_forward_is_no_twist() -> None:
    # Bent 60° forward with a 6° side bend: the shoulder line's horizontal projection turns by
    # about 10°, but the trunk has not turned about its own axis.
    a = compute_angles(synthetic_series(1, trunk_flexion=60.0, trunk_lateral=6.0))
    assert abs(a.trunk_twist_deg[0]) < 1e-6


@given(twist=st.floats(min_value=-60, max_value=60))
def test_known_twist_is_recovered_upright(twist: float) -> None:
    a = compute_angles(synthetic_series(1, trunk_twist=twist))
    assert a.trunk_twist_deg[0] == pytest.approx(twist, abs=1e-6)


@FAST
@given(flexion=angle, turn=yaw, x=st.floats(-3, 3), z=st.floats(-3, 3))
def test_rotation_about_vertical_leaves_angles_unchanged(
    flexion: float, turn: float, x: float, z: float
) -> None:
    base = synthetic_series(1, trunk_flexion=flexion, upper_arm_flexion=(30, 100), knee_flexion=40)
    moved = _rotated(base, _rot_y(turn), np.array([x, 0.0, z]))
    a, b = compute_angles(base), compute_angles(moved)
    for name in (
        "trunk_flexion_deg",
        "trunk_twist_deg",
        "upper_arm_flexion_deg",
        "knee_flexion_deg",
    ):
        np.testing.assert_allclose(getattr(b, name), getattr(a, name), atol=1e-6)


@FAST
@given(flexion=angle, ax=st.floats(-1, 1), ay=st.floats(-1, 1), az=st.floats(-1, 1), ang=yaw)
def test_camera_space_with_known_up_gives_world_angles(
    flexion: float, ax: float, ay: float, az: float, ang: float
) -> None:
    axis = np.array([ax, ay, az])
    if np.linalg.norm(axis) < 0.1:
        axis = np.array([1.0, 0.0, 0.0])
    axis = axis / np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    t = np.radians(ang)
    rot = np.eye(3) + np.sin(t) * k + (1 - np.cos(t)) * k @ k
    base = synthetic_series(1, trunk_flexion=flexion, neck_flexion=20, elbow_flexion=70)
    cam = _rotated(base, rot, np.array([0.5, -1.0, 2.5]))
    up = rot @ np.array([0.0, 1.0, 0.0])
    offset = -float(np.array([0.5, -1.0, 2.5]) @ up)
    a, b = compute_angles(base), compute_angles(cam, up=up * 3.0, floor_offset_m=offset)
    np.testing.assert_allclose(b.trunk_flexion_deg, a.trunk_flexion_deg, atol=1e-6)
    np.testing.assert_allclose(b.neck_flexion_deg, a.neck_flexion_deg, atol=1e-6)
    np.testing.assert_allclose(b.ankle_height_m, a.ankle_height_m, atol=1e-9)


@FAST
@given(
    flex=st.floats(-40, 170), abd=st.floats(0, 80), elbow=st.floats(0, 150), raise_=st.floats(0, 30)
)
def test_arm_angles_are_recovered(flex: float, abd: float, elbow: float, raise_: float) -> None:
    a = compute_angles(
        synthetic_series(1, upper_arm_flexion=flex, elbow_flexion=elbow, shoulder_raise=raise_)
    )
    assert a.upper_arm_flexion_deg[0, 1] == pytest.approx(flex, abs=1e-5)
    assert a.elbow_flexion_deg[0, 0] == pytest.approx(elbow, abs=1e-5)
    assert a.shoulder_raise_deg[0, 1] == pytest.approx(raise_, abs=1e-6)
    b = compute_angles(synthetic_series(1, upper_arm_abduction=abd))
    assert b.upper_arm_abduction_deg[0, 0] == pytest.approx(abd, abs=1e-5)
    assert b.upper_arm_elevation_deg[0, 0] == pytest.approx(abd, abs=1e-5)


@FAST
@given(
    neck=st.floats(-30, 60),
    lateral=st.floats(-30, 30),
    twist=st.floats(-60, 60),
    knee=st.floats(0, 130),
)
def test_neck_and_knee_angles_are_recovered(
    neck: float, lateral: float, twist: float, knee: float
) -> None:
    a = compute_angles(
        synthetic_series(
            1,
            neck_flexion=neck,
            neck_lateral=lateral,
            neck_twist=twist,
            knee_flexion=(knee, 0.0),
            trunk_flexion=25,
        )
    )
    assert a.neck_flexion_deg[0] == pytest.approx(neck, abs=1e-5)
    assert a.neck_lateral_bend_deg[0] == pytest.approx(lateral, abs=1e-5)
    assert a.neck_twist_deg[0] == pytest.approx(twist, abs=1e-6)
    assert a.knee_flexion_deg[0, 0] == pytest.approx(knee, abs=1e-5)


def test_wrist_bend_is_recovered_and_flagged_low_confidence() -> None:
    a = compute_angles(synthetic_series(2, wrist_bend=25.0, elbow_flexion=60))
    np.testing.assert_allclose(a.wrist_bend_deg, 25.0, atol=1e-6)
    assert a.low_confidence["wrist"].all()


def test_not_tracked_joints_give_nan_not_zero() -> None:
    s = synthetic_series(3, missing=[Joint.ElbowRight, Joint.KneeLeft, Joint.Head])
    a = compute_angles(s)
    assert (
        np.isnan(a.elbow_flexion_deg[:, 1]).all() and np.isfinite(a.elbow_flexion_deg[:, 0]).all()
    )
    assert np.isnan(a.upper_arm_flexion_deg[:, 1]).all()
    assert np.isnan(a.knee_flexion_deg[:, 0]).all()
    assert np.isnan(a.neck_flexion_deg).all()
    f = posture_flags(a)
    assert np.isnan(f.kneeling).all()  # one knee unknown and the other not kneeling: unknown


def test_not_tracked_state_masks_a_finite_position() -> None:
    s = synthetic_series(2)
    states = s.states.copy()
    states[:, Joint.ElbowLeft] = TrackingState.NotTracked
    a = compute_angles(JointSeries(s.timestamp_ns, s.positions, states, s.orientations))
    assert np.isnan(a.elbow_flexion_deg[:, 0]).all()


def test_inferred_joints_mark_low_confidence() -> None:
    s = synthetic_series(2)
    states = s.states.copy()
    states[1, Joint.KneeRight] = TrackingState.Inferred
    a = compute_angles(JointSeries(s.timestamp_ns, s.positions, states, s.orientations))
    assert a.low_confidence["legs"].tolist() == [False, True]
    assert not a.low_confidence["trunk"].any()


def test_nan_at_a_tracked_joint_is_rejected() -> None:
    s = synthetic_series(2)
    pos = s.positions.copy()
    pos[1, Joint.WristLeft] = np.nan
    with pytest.raises(ValidationError, match="WristLeft"):
        compute_angles(JointSeries(s.timestamp_ns, pos, s.states, s.orientations))


def test_core_joint_never_tracked_is_rejected() -> None:
    with pytest.raises(ValidationError, match="SpineBase"):
        compute_angles(synthetic_series(2, missing=[Joint.SpineBase]))


def test_bad_up_vector_is_rejected() -> None:
    with pytest.raises(ValidationError, match="up"):
        compute_angles(synthetic_series(1), up=(0.0, 0.0, 0.0))


def test_missing_joint_axis_is_rejected() -> None:
    with pytest.raises(ValidationError, match="shape"):
        JointSeries.from_positions([0], np.zeros((1, 20, 3)))


def test_leg_flags() -> None:
    kneel = posture_flags(compute_angles(synthetic_series(1, knee_flexion=(90, 0))))
    assert kneel.kneeling[0] == 1.0 and kneel.squatting[0] == 0.0
    squat = posture_flags(compute_angles(synthetic_series(1, hip_flexion=110, knee_flexion=120)))
    assert squat.squatting[0] == 1.0 and squat.kneeling[0] == 0.0 and squat.unilateral[0] == 0.0
    one_leg = posture_flags(
        compute_angles(synthetic_series(1, hip_flexion=(40, 0), knee_flexion=(80, 0)))
    )
    assert one_leg.unilateral[0] == 1.0 and one_leg.support_knee_bent[0] == 0.0


def test_walking_from_pelvis_speed() -> None:
    frames = 90
    x = np.linspace(0, 3.0, frames)  # 3 m in 3 s: 1 m/s
    s = synthetic_series(frames, offset=np.stack([x, np.zeros(frames), np.zeros(frames)], axis=1))
    f = posture_flags(compute_angles(s))
    assert (f.walking[5:-5] == 1.0).all()
    still = posture_flags(compute_angles(synthetic_series(frames)))
    assert (still.walking == 0.0).all()


def test_positions_builder_shapes() -> None:
    pos = synthetic_positions(4, trunk_flexion=np.arange(4) * 10.0)
    assert pos.shape == (4, 25, 3)
    assert np.isclose(pos[:, [Joint.AnkleLeft, Joint.AnkleRight], 1].min(), 0.08)
