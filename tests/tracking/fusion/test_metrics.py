"""The benchmark's measures on tracks whose answers are known."""

from __future__ import annotations

import numpy as np
import pytest

from tracking.body import MIRROR
from tracking.fusion.metrics import id_switches, jitter_mm, match, score
from tracking.fusion.synthetic import TEMPLATE


def truth_walk(n: int = 10) -> np.ndarray:
    return np.stack([TEMPLATE + np.array([0.01 * t, 0.0, 0.0]) for t in range(n)])


def test_a_perfect_track_scores_zero_and_full_coverage() -> None:
    gt = truth_walk()
    sc = score([{1: gt[t]} for t in range(10)], {"a": gt})
    assert sc.mpjpe_mm == pytest.approx(0.0)
    assert sc.coverage == 1.0 and sc.lr_swaps == 0 and sc.id_switches == 0
    assert sc.jitter_mm == pytest.approx(0.0, abs=1e-9)  # constant velocity


def test_offsets_swaps_gaps_and_id_changes_are_counted() -> None:
    gt = truth_walk()
    track = [{1: gt[t] + [0.05, 0, 0]} for t in range(5)]
    track += [{2: gt[t][MIRROR]} for t in range(5, 8)]
    track += [{}, {2: gt[9]}]
    observed = {"a": np.array([True] * 8 + [False, True])}
    sc = score(track, {"a": gt}, observed)
    assert sc.lr_swaps == 3
    assert sc.id_switches == 1
    assert sc.coverage == pytest.approx(6 / 9)  # 5 offset frames + 1 exact; 3 swapped fail
    assert sc.observed == pytest.approx(0.9)


def test_matching_is_optimal_and_gated() -> None:
    a, b = TEMPLATE, TEMPLATE + np.array([1.0, 0, 0])
    m = match([{7: b, 8: a, 9: a + np.array([5.0, 0, 0])}], {"x": a[None], "y": b[None]})
    assert m == [{"x": 8, "y": 7}]
    assert id_switches([{"x": 1}, {"x": 1}, {"x": 2}, {}, {"x": 2}]) == 1
    assert jitter_mm([{1: a}, {1: a + np.array([0.01, 0, 0])}, {1: a}]) == pytest.approx(20.0)


def test_body_coverage_where_seen_leaves_out_instants_a_body_joint_is_in_no_view() -> None:
    """``seen_at``: every body joint in some sensor's body of the person; a knee that no
    sensor has (NotTracked everywhere) makes the instant observed but not seen, and
    ``coverage_body_seen`` counts only the seen instants."""
    import dataclasses

    from tracking.body import Joint, TrackingState
    from tracking.fusion.metrics import observed_at, seen_at, truth_at
    from tracking.fusion.synthetic import scene

    rec = scene(2.0, n_sensors=2, n_persons=1, seed=3)
    assert rec.truth is not None
    knee = int(Joint.KneeLeft)
    streams = {}
    for sid, st in rec.streams.items():
        states = st.states.copy()
        late = st.timestamp_ns[st.body_frame] > st.timestamp_ns[0] + 1_000_000_000
        states[~late, knee] = int(TrackingState.NotTracked)  # the first second: no knee
        streams[sid] = dataclasses.replace(st, states=states)
    rec = dataclasses.replace(rec, streams=streams)
    assert rec.truth is not None
    at = np.array(next(iter(rec.truth.persons.values())).timestamp_ns[5:-5:3])
    (name,) = rec.truth.persons
    observed, seen = observed_at(rec, at)[name], seen_at(rec, at)[name]
    assert observed.all()
    assert not seen[:5].any() and seen[-5:].all()
    truth = truth_at(rec.truth.persons, at)
    # A track right where the knee is seen and 0.2 m off the knee where it is not.
    track = []
    for t in range(at.size):
        p = truth[name][t].copy()
        if not seen[t]:
            p[knee] += 0.2
        track.append({1: p})
    sc = score(track, truth, {name: observed}, seen={name: seen})
    assert sc.coverage_body_seen == 1.0
    assert sc.coverage_body == pytest.approx(seen.mean())
