"""Re-acquisition of lost persons: position, and bone lengths as the appearance cue."""

from __future__ import annotations

import numpy as np
import pytest

from tracking.conventions import NS_PER_S
from tracking.fusion.associate import (
    AssociationConfig,
    LostPerson,
    PersonTracker,
    appearance_scale,
)

P = 33_333_333


def _reappear(bones: np.ndarray | None, *, hold_over: bool = False) -> tuple[PersonTracker, int]:
    """Two persons lost 3 s ago, 1 m apart, the second one 8 % smaller; a body re-appears
    next to where the smaller one was lost. Returns the tracker after the decision and the
    body's slot."""
    rng = np.random.default_rng(5)
    ref = 0.15 + 0.3 * rng.random(24)
    t0 = 10 * NS_PER_S
    tr = PersonTracker(1, AssociationConfig())
    tr.lost = [
        LostPerson(7, np.array([0.0, 1.0, 0.0]), t0, ref.copy()),
        LostPerson(8, np.array([1.0, 1.0, 0.0]), t0, 0.92 * ref),
    ]
    tr.next_id = 9
    t = t0 + 3 * NS_PER_S
    centres = np.full((1, 6, 3), np.nan)
    centres[0, 0] = [0.9, 1.0, 0.1]
    valid = np.zeros((1, 6), dtype=bool)
    valid[0, 0] = True
    tid = np.zeros((1, 6), dtype=np.uint64)
    tid[0, 0] = 42
    slot = tr.assign(centres, valid, tid, t)
    p = int(slot[0, 0])
    assert tr.settling[p] and not tr.confirmed()[p]  # not reported before it is settled
    learnt = np.full((6, 24), np.nan)
    if bones is not None:
        learnt[p] = bones
    seen = np.zeros(6, dtype=bool)
    seen[p] = True
    centre = np.full((6, 3), np.nan)
    centre[p] = centres[0, 0]
    t_next = t + (int(1.1 * NS_PER_S) if hold_over else P)
    tr.update(seen, centre, np.full((6, 3), np.nan), t_next, None if bones is None else learnt)
    return tr, p


def test_the_bones_tell_who_re_appears_where_the_position_cannot() -> None:
    rng = np.random.default_rng(6)
    ref = 0.15 + 0.3 * np.random.default_rng(5).random(24)
    measured = ref * (1.0 + rng.normal(0.0, 0.01, 24))  # the taller person, a few mm off
    measured[:10] = np.nan  # half the body out of view
    tr, p = _reappear(measured)
    assert tr.person_id[p] == 7  # the nearer lost person (8) is 8 % smaller
    assert tr.renamed[p] and not tr.settling[p]
    assert [lp.person_id for lp in tr.lost] == [8]


def test_without_bones_the_nearest_lost_person_takes_its_id_back() -> None:
    tr, p = _reappear(None, hold_over=True)
    assert tr.person_id[p] == 8 and not tr.settling[p]


def test_appearance_scale_is_the_least_squares_ratio() -> None:
    ref = np.linspace(0.05, 0.45, 24)
    assert np.isclose(appearance_scale(0.9 * ref, ref, 6), 0.9)
    few = np.full(24, np.nan)
    few[:5] = ref[:5]
    assert np.isnan(appearance_scale(few, ref, 6))


def _crossing(second_view_of_b: bool) -> list[tuple[int, int]]:
    """Two persons walking past each other along x, 4 cm apart at the closest (the simulated
    workshop's workers pass that close, workshop-6 seed 1 at 16.3 s). Sensor 0 sees A (id
    1) throughout, sensor 1 sees B (id 2); with ``second_view_of_b`` sensor 0 also picks up B
    (id 3) when they are 0.4 m apart. Returns per tick the person ids of A's and B's bodies."""
    rng = np.random.default_rng(11)
    tr = PersonTracker(2, AssociationConfig())
    out = []
    for k in range(60):
        t = k * P
        x = -0.9 + 0.03 * k  # A at x, B at -x: they meet at k = 30
        a = np.array([x, 1.0, 0.02]) + rng.normal(0, 0.005, 3)
        b = np.array([-x, 1.0, -0.02]) + rng.normal(0, 0.005, 3)
        centres = np.full((2, 6, 3), np.nan)
        valid = np.zeros((2, 6), dtype=bool)
        tid = np.zeros((2, 6), dtype=np.uint64)
        centres[0, 0], valid[0, 0], tid[0, 0] = a, True, 1
        centres[1, 0], valid[1, 0], tid[1, 0] = b, True, 2
        if second_view_of_b and abs(2 * x) < 0.4:
            centres[0, 1], valid[0, 1], tid[0, 1] = b, True, 3
        slot = tr.assign(centres, valid, tid, t)
        seen = np.zeros(6, dtype=bool)
        centre = np.full((6, 3), np.nan)
        for s, bb in ((0, 0), (1, 0), (0, 1)):
            if slot[s, bb] >= 0:
                seen[slot[s, bb]] = True
                centre[slot[s, bb]] = centres[s, bb]
        tr.update(seen, centre, np.full((6, 3), np.nan), t)
        out.append((int(tr.person_id[slot[0, 0]]), int(tr.person_id[slot[1, 0]])))
        assert tr.active[slot[0, 0]] and tr.active[slot[1, 0]]
    return out


@pytest.mark.parametrize("second_view_of_b", [True, False])
def test_two_persons_passing_close_are_not_merged(second_view_of_b: bool) -> None:
    # workshop-6 seed 1, 16.3 s: the two persons' centres came within merge_m while Kinect 1
    # saw both; the merge dropped one and its bodies went to the other (4 id switches).
    ids = _crossing(second_view_of_b)
    assert len(set(ids)) == 1 and ids[0][0] != ids[0][1]


def test_one_person_seen_twice_is_merged() -> None:
    # Two sensors' bodies of one person that started as two persons (first seen far apart).
    tr = PersonTracker(2, AssociationConfig())
    rng = np.random.default_rng(12)
    for k in range(60):
        x = np.array([0.5, 1.0, 0.0]) + rng.normal(0, 0.01, 3)
        y = x + ([0.8, 0, 0] if k == 0 else rng.normal(0, 0.02, 3))
        centres = np.full((2, 6, 3), np.nan)
        centres[0, 0], centres[1, 0] = x, y
        valid = np.zeros((2, 6), dtype=bool)
        valid[:, 0] = True
        tid = np.ones((2, 6), dtype=np.uint64)
        slot = tr.assign(centres, valid, tid, k * P)
        seen = np.zeros(6, dtype=bool)
        centre = np.full((6, 3), np.nan)
        seen[slot[:, 0]] = True
        centre[slot[:, 0]] = centres[:, 0]
        tr.update(seen, centre, np.full((6, 3), np.nan), k * P)
        if k == 0:
            assert tr.active.sum() == 2
    assert tr.active.sum() == 1 and tr.person_id[tr.active][0] == 1


def test_a_body_far_from_where_other_sensors_place_the_person_is_someone_else() -> None:
    # workshop-6 seed 3, 16.1 s: Kinect 6 picked up the second worker 0.44 m from the first,
    # whom Kinects 1 and 2 placed within a centimetre; inside the 0.5 m gate it joined him.
    tr = PersonTracker(3, AssociationConfig())
    rng = np.random.default_rng(13)
    for k in range(10):
        a = np.array([-0.72, 1.0, -1.72]) + rng.normal(0, 0.005, 3)
        centres = np.full((3, 6, 3), np.nan)
        valid = np.zeros((3, 6), dtype=bool)
        tid = np.zeros((3, 6), dtype=np.uint64)
        centres[0, 0], centres[1, 0] = a, a + rng.normal(0, 0.01, 3)
        valid[:2, 0] = True
        tid[:2, 0] = [1, 2]
        if k >= 5:
            centres[2, 0], valid[2, 0], tid[2, 0] = [-1.09, 1.0, -1.47], True, 3
        slot = tr.assign(centres, valid, tid, k * P)
        seen = np.zeros(6, dtype=bool)
        centre = np.full((6, 3), np.nan)
        for s in np.flatnonzero(valid[:, 0]):
            seen[slot[s, 0]] = True
            centre[slot[s, 0]] = centres[s, 0]
        tr.update(seen, centre, np.full((6, 3), np.nan), k * P)
    assert slot[0, 0] == slot[1, 0] != slot[2, 0] >= 0


def test_a_person_just_lost_with_matching_bones_beats_one_lost_long_ago() -> None:
    # workshop-6 seed 3, 51 s: a worker re-appeared 3 m from where it was lost 1.4 s before
    # (bones matching) and took the id of the other worker, lost 37 s before (bones unknown).
    ref = 0.15 + 0.3 * np.random.default_rng(5).random(24)
    t = 60 * NS_PER_S
    tr = PersonTracker(1, AssociationConfig())
    tr.lost = [
        LostPerson(4, np.array([-2.61, 1.0, -0.54]), t - 37 * NS_PER_S, np.full(24, np.nan)),
        LostPerson(2, np.array([2.17, 1.0, -0.29]), t - int(1.4 * NS_PER_S), ref.copy()),
    ]
    # Learnt over a second at the frustum edge: 1 % long (0.3 sigma).
    measured = 1.01 * ref * (1.0 + np.random.default_rng(6).normal(0.0, 0.01, 24))
    assert tr._reacquire(np.array([-0.51, 1.0, 1.12]), t, measured) == 2


def test_a_new_body_takes_the_facing_prior_of_the_person_predicted_nearest() -> None:
    # workshop-6 seed 2, 16.4 s: worker 2, unseen for 0.2 s, re-appears in Kinect 1 next to
    # worker 1 (0.27 m from worker 1's last centre, 0.37 m from its own); they face different
    # ways, and worker 1's prior un-mirrored the view wrongly for four frames.
    t = 20 * NS_PER_S
    tr = PersonTracker(2, AssociationConfig())
    tr.active[:2] = True
    tr.centre[:2] = [[-0.73, 1.0, -1.64], [-0.70, 1.0, -1.47]]
    tr.velocity[:2] = [[-0.05, 0.0, 0.62], [1.41, 0.0, 0.11]]
    tr.last_ns[:2] = [t - 6 * P, t - P]
    tr.lateral[:2] = [[0.63, 0.0, -0.77], [0.07, 0.0, -1.0]]
    body = np.array([[[-0.94, 1.0, -1.34]]])
    tid = np.array([[99]], dtype=np.uint64)
    lateral, _ = tr.facing_prior(np.array([0]), tid, body, np.array([t]))
    assert np.allclose(lateral[0, 0], tr.lateral[0])
    without, _ = tr.facing_prior(np.array([0]), tid, body)
    assert np.allclose(without[0, 0], tr.lateral[1])  # the last centres alone: the wrong one
