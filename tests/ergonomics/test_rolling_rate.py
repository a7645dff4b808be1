"""The events-per-minute window reuses its window bounds only for the same times."""

from __future__ import annotations

import numpy as np

from ergonomics._arrays import rolling_rate_per_min


def _direct(events: np.ndarray, t_s: np.ndarray, window_s: float = 60.0) -> np.ndarray:
    half = window_s / 2.0
    out = np.empty(len(t_s))
    for i, t in enumerate(t_s):
        inside = (t_s >= t - half) & (t_s <= t + half)
        covered = max(min(t + half, t_s[-1]) - max(t - half, t_s[0]), 1.0)
        out[i] = events[inside].sum() / covered * 60.0
    return out


def test_rates_follow_the_times_and_window_they_are_given() -> None:
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.02, 0.05, 3000))
    events = rng.random(3000) < 0.01
    np.testing.assert_allclose(rolling_rate_per_min(events, t), _direct(events, t))
    # Same shape, other times: a new window.
    slow = t * 2.0
    np.testing.assert_allclose(rolling_rate_per_min(events, slow), _direct(events, slow))
    # The same array changed in place, and the same times with another window.
    slow[1500:] += 100.0
    np.testing.assert_allclose(rolling_rate_per_min(events, slow), _direct(events, slow))
    np.testing.assert_allclose(
        rolling_rate_per_min(events, slow, 20.0), _direct(events, slow, 20.0)
    )
    np.testing.assert_allclose(
        rolling_rate_per_min(events[:10], t[:10]), _direct(events[:10], t[:10])
    )
