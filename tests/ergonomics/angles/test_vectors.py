"""The joint-pair views the angle code reads instead of gathering joints by a list."""

from __future__ import annotations

import numpy as np
import pytest

from ergonomics.angles._vectors import left_right
from tracking.body import Joint


def test_left_right_views_equal_the_gathered_joints() -> None:
    rng = np.random.default_rng(5)
    pos = rng.normal(size=(50, 25, 3))
    pos[rng.random((50, 25)) < 0.2] = np.nan
    height = pos[..., 1]
    for name in ("Shoulder", "Elbow", "Wrist", "Hand", "Hip", "Knee", "Ankle", "Foot"):
        left, right = Joint[name + "Left"], Joint[name + "Right"]
        view = left_right(pos, left, right)
        np.testing.assert_array_equal(view, pos[:, [left, right]], strict=True)
        np.testing.assert_array_equal(
            left_right(height, left, right), height[:, [left, right]], strict=True
        )
        assert np.shares_memory(view, pos)
        # What the callers do with them: elementwise arithmetic and two-term means.
        np.testing.assert_array_equal(view.mean(axis=1), pos[:, [left, right]].mean(axis=1))
    with pytest.raises(ValueError, match="must come after"):
        left_right(pos, Joint.ShoulderRight, Joint.ShoulderLeft)
