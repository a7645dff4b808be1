"""The vertical from the skeleton: synthetic standing / squatting people with a known up, and
the two real Azure Kinect views of one person, which must agree on it."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ergonomics.angles.vertical import check_up_against_skeleton, estimate_up
from tests.conftest import shared_data
from tracking.body import N_JOINTS, Joint


def _person(n: int = 300, seed: int = 0, squat_share: float = 0.5) -> np.ndarray:
    """``(n, 25, 3)`` a person (+y up, feet on y = 0) standing, and squatting in part of the
    frames (knees forward, hips down), with 1 cm joint noise."""
    rng = np.random.default_rng(seed)
    base = np.zeros((N_JOINTS, 3))
    for j, (x, y, z) in {
        Joint.SpineBase: (0, 0.95, 0), Joint.SpineMid: (0, 1.2, 0), Joint.Neck: (0, 1.5, 0),
        Joint.Head: (0, 1.65, 0), Joint.SpineShoulder: (0, 1.42, 0),
        Joint.HipLeft: (0.1, 0.92, 0), Joint.HipRight: (-0.1, 0.92, 0),
        Joint.KneeLeft: (0.1, 0.5, 0), Joint.KneeRight: (-0.1, 0.5, 0),
        Joint.AnkleLeft: (0.1, 0.08, 0), Joint.AnkleRight: (-0.1, 0.08, 0),
        Joint.FootLeft: (0.1, 0.03, 0.1), Joint.FootRight: (-0.1, 0.03, 0.1),
    }.items():  # fmt: skip
        base[j] = (x, y, z)
    pos = np.repeat(base[None], n, axis=0)
    squat = rng.random(n) < squat_share
    upper = [j for j in range(N_JOINTS) if base[j, 1] > 0.9]
    pos[np.ix_(squat, upper)] -= np.array([0, 0.35, 0])
    for side in ("Left", "Right"):
        pos[squat, Joint[f"Hip{side}"]] -= np.array([0, 0.35, -0.1])
        pos[squat, Joint[f"Knee{side}"]] += np.array([0, -0.1, 0.35])
    return pos + rng.normal(0, 0.01, pos.shape)


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    return float(
        np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1)))
    )


@pytest.mark.parametrize("tilt_deg", [0.0, 12.0, 35.0])
def test_up_of_a_tilted_camera_is_found_from_the_standing_frames(tilt_deg: float) -> None:
    r = Rotation.from_euler("x", tilt_deg, degrees=True)
    pos = r.apply(_person().reshape(-1, 3)).reshape(-1, N_JOINTS, 3)
    est = estimate_up(pos)
    assert not isinstance(est, str)
    true_up = r.apply([0.0, 1.0, 0.0])
    assert _angle(est.up, true_up) < 1.0 and est.ci95_deg < 1.0
    assert 100 < est.standing_frames < 200  # the squatting frames are left out
    # The floor at the feet: their heights above it are a few centimetres at most.
    feet = pos[:, [Joint.FootLeft, Joint.FootRight]].reshape(-1, 3) @ est.up + est.floor_offset_m
    assert -0.005 < np.median(feet) < 0.04
    check = check_up_against_skeleton(pos, np.array([0.0, 1.0, 0.0]), "camera +y")
    assert (len(check.warnings) > 0) == (tilt_deg > 5.0)
    if check.warnings:
        assert "deg off the skeleton's standing vertical" in check.warnings[0]


def test_an_upside_down_skeleton_is_flagged() -> None:
    pos = _person() * np.array([1.0, -1.0, 1.0])
    check = check_up_against_skeleton(pos, np.array([0.0, 1.0, 0.0]), "world +y")
    assert check.upside_down and "stands on its head" in check.warnings[0]


def test_no_standing_frame_gives_a_reason_not_a_guess() -> None:
    pos = _person(n=10)
    assert "frames" in str(estimate_up(pos))
    check = check_up_against_skeleton(pos, np.array([0.0, 1.0, 0.0]), "world +y")
    assert check.skeleton is None and check.reason and not check.warnings


def test_two_real_views_agree_on_the_vertical() -> None:
    """Master and sub of a real Azure pair each estimate up in their own camera space; mapped
    by the all-joint rigid fit between them (scoring only) the two agree within 2 deg, and
    each camera's own +y is several degrees off it (the cameras are tilted)."""
    from tracking.registration.bench_real import oracle
    from tracking.sources.azure_csv import read_azure_csv

    root = shared_data("azure-kinect-two-view") / "1E2DB6" / "azure"
    rec = read_azure_csv(
        [root / "01_master" / "positions_3d.csv", root / "01_sub" / "positions_3d.csv"]
    )
    ups = {}
    for sid, s in rec.streams.items():
        pos = np.where((s.states == 0)[..., None], np.nan, s.positions.astype(np.float64))
        est = estimate_up(pos)
        assert not isinstance(est, str)
        ups[sid] = est.up
    rot = oracle(rec).sub_to_master[:3, :3]
    assert _angle(ups["master"], rot @ ups["sub"]) < 2.0
    assert _angle(ups["master"], np.array([0.0, 1.0, 0.0])) > 3.0


def test_a_camera_up_the_skeleton_cannot_check_is_warned_about() -> None:
    check = check_up_against_skeleton(
        _person(n=10), np.array([0.0, 1.0, 0.0]), "camera +y", from_floor=False
    )
    assert check.skeleton is None and len(check.warnings) == 1
    assert "rests on no floor and the skeleton cannot check it" in check.warnings[0]
