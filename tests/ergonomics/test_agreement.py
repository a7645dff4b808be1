"""Agreement measures of the benchmark: Cohen's kappa against a hand-computed example."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from ergonomics.agreement import (
    clean_series,
    cohen_kappa,
    compare,
    part_agreement,
    source_levels,
    source_scores,
)
from ergonomics.angles import Thresholds, compute_angles
from ergonomics.bench import error_split
from ergonomics.synthetic import synthetic_series
from tracking.body import TrackingState


def test_kappa_hand_computed_example() -> None:
    # 50 items: both "yes" 20, A yes / B no 5, A no / B yes 10, both "no" 15.
    # p_o = 35/50 = 0.7; A yes 25/50, B yes 30/50: p_e = 0.5*0.6 + 0.5*0.4 = 0.5;
    # kappa = (0.7 - 0.5) / (1 - 0.5) = 0.4.
    a = np.array([1] * 20 + [1] * 5 + [0] * 10 + [0] * 15)
    b = np.array([1] * 20 + [0] * 5 + [1] * 10 + [0] * 15)
    assert cohen_kappa(a, b) == pytest.approx(0.4)


def test_kappa_edge_cases() -> None:
    assert cohen_kappa([2, 2, 2], [2, 2, 2]) == 1.0  # one category, full agreement
    assert cohen_kappa([1, 2, 3], [1, 2, 3]) == pytest.approx(1.0)
    assert math.isnan(cohen_kappa([], []))
    with pytest.raises(ValueError):
        cohen_kappa([1, 2], [1])


def test_frames_without_a_level_count_as_disagreement_and_lower_coverage() -> None:
    truth = np.array([1.0, 2.0, 2.0, 3.0])
    level = np.array([1.0, 2.0, np.nan, 3.0])
    a = compare(truth, level, truth, level)
    assert a.agreement == pytest.approx(0.75) and a.coverage == pytest.approx(0.75)
    assert a.agreement_covered == 1.0 and a.kappa_covered == pytest.approx(1.0)
    # "no level" is its own category: p_o 0.75, p_e = (1*1 + 2*1 + 1*1) / 16 = 0.25
    assert a.kappa == pytest.approx((0.75 - 0.25) / 0.75)
    assert a.score_agreement == pytest.approx(0.75) and a.frames == 4


def test_clean_series_makes_states_agree_with_positions() -> None:
    pos = np.zeros((2, 25, 3))
    pos[1, 3] = np.nan
    s = clean_series(np.array([0, 33_000_000]), pos)
    assert s.states[1, 3] == TrackingState.NotTracked and s.states[0, 3] == TrackingState.Tracked


def test_part_agreement_counts_only_frames_where_both_have_the_part() -> None:
    truth = np.array([1.0, 2.0, 3.0, np.nan])
    source = np.array([1.0, 3.0, np.nan, 2.0])
    assert part_agreement(truth, source) == pytest.approx(0.5)
    assert math.isnan(part_agreement(np.array([np.nan]), np.array([1.0])))


def test_source_scores_smooth_the_same_way_for_every_source() -> None:
    flex = np.full(60, 10.0)
    flex[30] = 70.0  # a one-frame spike
    series = synthetic_series(60, trunk_flexion=flex)
    smoothed = source_scores(series)["rula"].parts["trunk"]
    raw = source_scores(series, thresholds=Thresholds(posture_window_s=0.0))["rula"]
    assert (smoothed == 2.0).all() and raw.parts["trunk"][30] == 4.0
    levels = source_levels(series)
    np.testing.assert_array_equal(levels["rula"][0], source_scores(series)["rula"].level)


def test_error_split_adds_up_to_the_source_and_keeps_its_gaps() -> None:
    t = 200
    truth = compute_angles(synthetic_series(t, trunk_flexion=20.0))
    flex = 20.0 + 8.0 + 3.0 * np.sin(np.arange(t))  # an 8 deg offset plus jitter
    pos = synthetic_series(t, trunk_flexion=flex)
    source = compute_angles(pos)
    parts = error_split(truth, source)
    slow, fast = parts["truth+slow"], parts["truth+fast"]
    np.testing.assert_allclose(
        slow.trunk_flexion_deg + fast.trunk_flexion_deg - truth.trunk_flexion_deg,
        source.trunk_flexion_deg,
        atol=1e-9,
    )
    assert np.median(slow.trunk_flexion_deg) == pytest.approx(28.0, abs=1.0)  # the offset
    assert abs(np.median(fast.trunk_flexion_deg) - 20.0) < 1.0  # jitter around the truth
    gappy = dataclasses.replace(source, trunk_flexion_deg=np.where(np.arange(t) < 10, np.nan, flex))
    split = error_split(truth, gappy)
    assert np.isnan(split["truth+slow"].trunk_flexion_deg[:10]).all()
    assert np.isnan(split["truth+fast"].trunk_flexion_deg[:10]).all()
