"""Offline association of tracklets into persons."""

from __future__ import annotations

import numpy as np
import pytest

from tracking.fusion.associate import AssociationConfig
from tracking.fusion.tracklets import Tracklets, associate_tracklets

P = 33_333_333


def _two(bones_second: np.ndarray) -> np.ndarray:
    """Owners of a long tracklet (instants 0-99, still at the origin) and a later one of
    another sensor (instants 130-159, 0.3 m away) with the given bone lengths."""
    ref = np.linspace(0.1, 0.5, 24)
    tl = Tracklets(
        sensor=np.array([0, 1]),
        first=np.array([0, 130]),
        last=np.array([99, 159]),
        centre=[np.zeros((100, 3)), np.tile([0.3, 0.0, 0.0], (30, 1))],
        bones=[ref, bones_second],
    )
    return associate_tracklets(tl, 200, P, AssociationConfig())


def test_a_whole_body_of_other_proportions_is_another_person() -> None:
    ref = np.linspace(0.1, 0.5, 24)
    assert _two(0.9 * ref).tolist() == [0, 1]
    assert _two(1.01 * ref).tolist() == [0, 0]


@pytest.mark.parametrize("seen", [6, 9])
def test_a_half_hidden_body_is_not_rejected_on_a_few_bones(seen: int) -> None:
    """A scale read from a few bones (a body half hidden behind the car) is less certain than
    a whole body's: 9 % off on ``seen`` of 24 bones is still the person last seen there."""
    partial = np.full(24, np.nan)
    partial[:seen] = 0.91 * np.linspace(0.1, 0.5, 24)[:seen]
    assert _two(partial).tolist() == [0, 0]
