"""Robust bone lengths: the median over frames with both joints Tracked, frames counted, IQR."""

from __future__ import annotations

import warnings

import numpy as np

from tracking.body import BONES, N_JOINTS, PARENT, Joint, JointSeries, TrackingState
from tracking.body.segments import BONE_NAMES, measure_bone_lengths


def skeleton_series(n: int, lengths: np.ndarray, seed: int = 0) -> JointSeries:
    """``n`` frames of a skeleton with bone ``k`` of length ``lengths[k]`` in random
    directions (each joint placed from its parent), 2 mm of noise per joint."""
    rng = np.random.default_rng(seed)
    pos = np.zeros((n, N_JOINTS, 3))
    child_bone = {int(c): k for k, (_, c) in enumerate(BONES)}
    order = [0]
    while len(order) < N_JOINTS:
        order += [j for j in range(N_JOINTS) if j not in order and PARENT[j] in order]
    for j in order[1:]:
        d = rng.normal(size=(n, 3))
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        pos[:, j] = pos[:, PARENT[j]] + d * lengths[child_bone[j]]
    pos += rng.normal(scale=0.002, size=pos.shape)
    return JointSeries.from_positions(np.arange(n) * 33_333_333, pos)


def test_median_frames_and_spread_per_bone() -> None:
    true = np.linspace(0.05, 0.45, len(BONES))
    s = skeleton_series(200, true)
    states = s.states.copy()
    states[:50, Joint.ElbowLeft] = TrackingState.Inferred  # 2 bones lose 50 frames
    pos = s.positions.copy()
    pos[50:60, Joint.WristLeft] += 0.5  # ten wild frames: the median does not move
    states[:, Joint.ThumbRight] = TrackingState.NotTracked  # never seen
    series = JointSeries(s.timestamp_ns, pos, states, s.orientations)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no all-NaN warning for the unseen bone
        m = measure_bone_lengths(series)
    k = {name: i for i, name in enumerate(BONE_NAMES)}
    thumb = k["HandRight-ThumbRight"]
    assert m.frames[thumb] == 0 and np.isnan(m.length_m[thumb]) and np.isnan(m.spread_m[thumb])
    assert m.frames[k["ShoulderLeft-ElbowLeft"]] == 150 == m.frames[k["ElbowLeft-WristLeft"]]
    assert m.frames[k["SpineBase-SpineMid"]] == 200 and m.n_frames == 200
    seen = np.arange(len(BONES)) != thumb
    np.testing.assert_allclose(m.length_m[seen], true[seen], atol=0.004)
    assert np.all(m.spread_m[seen] < 0.006)  # 2 mm noise per joint
    assert m.to_dict()["HandRight-ThumbRight"] == {"length_m": None, "frames": 0, "spread_m": None}
    assert len(BONE_NAMES) == 24 and BONE_NAMES[0] == "SpineBase-SpineMid"
