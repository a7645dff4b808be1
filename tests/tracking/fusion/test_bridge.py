"""Bridging hidden joints along the kinematic body (``tracking.fusion.bridge``)."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from tracking.body import Joint
from tracking.fusion.bridge import BridgeConfig, bridge
from tracking.fusion.filter import bone_lengths
from tracking.fusion.synthetic import TEMPLATE

DT = 1 / 30
HIDDEN = [
    int(j)
    for j in (
        Joint.SpineBase, Joint.HipLeft, Joint.HipRight, Joint.KneeLeft,  # the pelvis, a leg
        Joint.WristLeft, Joint.HandLeft, Joint.HandTipLeft, Joint.ThumbLeft,  # a forearm
    )
]  # fmt: skip


def _turning_body(t_n: int) -> np.ndarray:
    """(T, 1, 25, 3): a rigid body walking and turning a quarter round about the vertical."""
    angle = np.linspace(0.0, np.pi / 2, t_n)
    body = TEMPLATE - TEMPLATE.mean(axis=0)
    x = np.einsum("tij,kj->tki", Rotation.from_euler("y", angle[:, None]).as_matrix(), body)
    x += np.array([0.0, 1.0, 0.0]) + np.linspace(0, 1, t_n)[:, None, None] * [0.8, 0.0, 0.3]
    return np.asarray(x[:, None])


def test_a_rigid_turning_body_is_bridged_exactly_and_only_where_hidden() -> None:
    t_n = 60
    truth = _turning_body(t_n)
    seen = truth.copy()
    gap = slice(20, 50)  # 1 s
    seen[gap, 0, HIDDEN] = np.nan
    bones = bone_lengths(truth[0])  # (1, 24)
    cfg = BridgeConfig(max_gap_s=1.5)
    out = bridge(seen, np.ones((t_n, 1), dtype=bool), bones, DT, cfg)
    np.testing.assert_allclose(out.positions, truth, atol=1e-9)
    expect = np.zeros(truth.shape[:-1], dtype=bool)
    expect[gap, 0, HIDDEN] = True
    np.testing.assert_array_equal(out.bridged, expect)
    assert np.isfinite(out.sigma[expect]).all() and np.isnan(out.sigma[~expect]).all()
    # Further from the gap's ends and further out along the chain: less certain.
    hand = int(Joint.HandLeft)
    assert out.sigma[35, 0, hand] > out.sigma[21, 0, hand] > out.sigma[21, 0, int(Joint.WristLeft)]


def test_a_long_gap_is_bridged_only_near_its_ends_and_absent_instants_never() -> None:
    t_n = 60
    truth = _turning_body(t_n)
    seen = truth.copy()
    seen[10:50, 0, HIDDEN] = np.nan
    present = np.ones((t_n, 1), dtype=bool)
    present[45:, 0] = False
    cfg = BridgeConfig(max_gap_s=0.5, max_hold_s=0.2)
    out = bridge(seen, present, bone_lengths(truth[0]), DT, cfg)
    near = [t for t in range(10, 50) if min(t - 9, 50 - t) * DT <= 0.2 + 1e-9 and t < 45]
    got = np.flatnonzero(out.bridged[:, 0, int(Joint.WristLeft)])
    np.testing.assert_array_equal(got, near)
    assert not out.bridged[45:].any(), "an instant the person is absent was bridged"


def test_persons_are_bridged_independently_and_estimated_joints_never_move() -> None:
    """Two persons bridged together give what each gives alone (the spreading works on all
    persons' rows at once and must not mix them); estimated joints keep their positions."""
    t_n = 60
    one = _turning_body(t_n)
    two = one[::-1] + np.array([2.0, 0.0, -1.0])  # walking back, turning the other way
    truth = np.concatenate([one, two], axis=1)  # (T, 2, 25, 3)
    seen = truth.copy()
    seen[15:30, 0, HIDDEN] = np.nan  # person 0: pelvis, leg and forearm for 0.5 s
    knee, ankle = int(Joint.KneeRight), int(Joint.AnkleRight)
    seen[:25, 1, [knee, ankle]] = np.nan  # person 1: a shin, hidden from the first instant
    seen[40:52, 1, int(Joint.ElbowLeft)] = np.nan  # an elbow between its shoulder and wrist
    present = np.ones((t_n, 2), dtype=bool)
    present[44:48, 1] = False
    bones = np.concatenate([bone_lengths(one[0]), bone_lengths(two[0]) * 1.1])
    cfg = BridgeConfig(max_gap_s=1.0, max_hold_s=0.3)
    both = bridge(seen, present, bones, DT, cfg)
    for p in (0, 1):
        alone = bridge(seen[:, [p]], present[:, [p]], bones[[p]], DT, cfg)
        np.testing.assert_array_equal(both.positions[:, [p]], alone.positions)
        np.testing.assert_array_equal(both.bridged[:, [p]], alone.bridged)
        np.testing.assert_array_equal(both.sigma[:, [p]], alone.sigma)
    estimated = np.isfinite(seen).all(axis=-1)
    np.testing.assert_array_equal(both.positions[estimated], seen[estimated])
    assert not (both.bridged & estimated).any()
    assert not both.bridged[~present].any(), "an instant the person is absent was bridged"
    assert both.bridged[40:44, 1, int(Joint.ElbowLeft)].all()
    assert both.bridged[48:52, 1, int(Joint.ElbowLeft)].all()
    # A joint with both neighbours estimated is put from its parent, at the person's own
    # bone length (person 1's bones are 10 % longer than its true ones).
    elbow, shoulder = int(Joint.ElbowLeft), int(Joint.ShoulderLeft)
    b_upper = 4  # ShoulderLeft -> ElbowLeft
    upper = both.positions[40:44, 1, elbow] - both.positions[40:44, 1, shoulder]
    got = np.linalg.norm(upper, axis=-1)
    np.testing.assert_allclose(got, bones[1, b_upper], rtol=1e-12)
    # Held from one side only up to max_hold_s: the shin hidden from the first instant is
    # bridged 0.3 s back from where it reappears, and not before.
    got_t = np.flatnonzero(both.bridged[:, 1, ankle])
    np.testing.assert_array_equal(got_t, [t for t in range(25) if 25 - t <= 0.3 / DT])
    assert got_t.size >= 8
