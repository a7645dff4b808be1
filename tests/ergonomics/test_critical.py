"""Critical intervals: holding-time checks, frequency intervals, key frames; task summaries."""

from __future__ import annotations

import numpy as np
import pytest

from ergonomics import critical
from ergonomics._arrays import rolling_rate_per_min, run_duration_s
from ergonomics.provenance import Provenance
from ergonomics.summary import worst_sustained
from ergonomics.tasks import suggest_tasks

T_S = np.arange(600) / 30.0  # 20 s at 30 Hz


def test_sustained_only_beyond_the_holding_time() -> None:
    mask = (T_S >= 2.0) & (T_S < 7.0)  # 5 s
    value = np.where(mask, 30.0 + np.arange(600) % 7, 0.0)
    assert critical.sustained("m", "x", mask, T_S, value, 5.0) == []
    [hit] = critical.sustained("m", "x", mask, T_S, value, 4.9)
    assert hit.start_s == pytest.approx(2.0) and hit.end_s == pytest.approx(7.0)
    assert hit.duration_s == pytest.approx(5.0) and hit.limit == 4.9
    assert value[hit.key_frame] == value[mask].max() and hit.kind == "sustained"


def test_a_runs_limit_is_its_strictest_frame() -> None:
    mask = (T_S >= 1.0) & (T_S < 4.0)
    limit = np.where(T_S < 3.0, 10.0, 2.5)
    [hit] = critical.sustained("m", "x", mask, T_S, np.ones(600), limit)
    assert hit.limit == 2.5


def test_frequent_movement_intervals() -> None:
    events = np.zeros(1800, dtype=bool)
    t = np.arange(1800) / 30.0
    events[::300] = True  # every 10 s: 6/min
    rate = rolling_rate_per_min(events, t)
    assert rate[900] == pytest.approx(6.0, abs=0.2)
    hits = critical.frequent("m", "x", rate, t, 2.0)
    assert hits and hits[0].kind == "frequent" and hits[0].limit_unit == "per min"


def test_a_frequent_interval_goes_on_across_a_tracking_gap() -> None:
    t = np.arange(300) / 30.0
    rate = np.full(300, 4.0)
    rate[100:106] = np.nan  # the angle not measured for 0.2 s
    (one,) = critical.frequent("en1005_4", "upper arm", rate, t, 2.0)
    assert one.start_s == 0.0 and one.end_s == pytest.approx(10.0)
    # A gap at the edge of a run, or between a run and frames below the limit, ends it.
    rate[106:] = 1.0
    (cut,) = critical.frequent("en1005_4", "upper arm", rate, t, 2.0)
    assert cut.end_s == pytest.approx(100 / 30.0)
    rate[:] = np.nan
    assert critical.frequent("en1005_4", "upper arm", rate, t, 2.0) == []


def test_run_duration() -> None:
    mask = np.array([0, 1, 1, 1, 0, 1], dtype=bool)
    t = np.arange(6) * 0.5
    assert run_duration_s(mask, t).tolist() == [0.0, 1.5, 1.5, 1.5, 0.0, 0.5]


def test_worst_sustained_picks_highest_level_held_long_enough() -> None:
    level = np.array([1.0] * 100 + [4.0] * 10 + [3.0] * 200 + [1.0] * 290)
    dt = np.full(600, 1 / 30)
    worst = worst_sustained(level, level, T_S, dt, min_s=4.0)
    assert worst is not None and worst.level == 3.0  # 4 lasted only 1/3 s
    assert worst.start_s == pytest.approx(100 / 30)


def test_task_suggestions_split_at_walking() -> None:
    walking = np.where((T_S >= 8.0) & (T_S < 10.0), 1.0, 0.0)
    tasks = suggest_tasks(walking, T_S)
    assert [(round(t.start_s, 2), round(t.end_s, 2)) for t in tasks] == [(0.0, 8.0), (10.0, 20.0)]
    assert all(t.provenance == Provenance.DERIVED for t in tasks)
