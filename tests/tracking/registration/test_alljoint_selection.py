"""All-joint fit, held-out model selection and the block-bootstrap uncertainty, on synthetic
pairs with a known pose."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from tracking.body import MIRROR, N_JOINTS, Joint
from tracking.registration.alljoint import fit_all_joints, joint_correspondences
from tracking.registration.pairing import Pairs
from tracking.registration.rigid import apply, as_transform, invert
from tracking.registration.selection import held_out_score, select, time_blocks
from tracking.registration.uncertainty import block_bootstrap, correlation_time_s

PERIOD = 33_333_333


def _body(rng: np.random.Generator) -> np.ndarray:
    """25 joints spread like a standing person (m, +y up), left joints at +x."""
    base = rng.normal(0.0, 0.25, (N_JOINTS, 3)) * np.array([1.0, 2.5, 0.5])
    for j in Joint:
        if j.name.endswith("Left"):
            base[j, 0] = abs(base[j, 0]) + 0.1
        if j.name.endswith("Right"):
            base[j, 0] = -abs(base[j, 0]) - 0.1
    return base


def _pairs(
    b_to_a: np.ndarray,
    *,
    n: int = 600,
    noise_m: float = 0.01,
    seed: int = 0,
    mirrored_share: float = 0.0,
    outlier_share: float = 0.0,
) -> tuple[Pairs, np.ndarray]:
    """A person squatting on one spot (the neck path a vertical line), seen by a and b."""
    rng = np.random.default_rng(seed)
    body = _body(rng)
    t = np.arange(n) * PERIOD
    squat = 0.25 * np.sin(2 * np.pi * t / 3e9)
    pa = body[None] + np.array([0.0, 1.0, 2.5]) + squat[:, None, None] * np.array([0, 1, 0])
    pa = pa + rng.normal(0, noise_m, pa.shape)
    a_to_b = invert(b_to_a)
    pb = apply(a_to_b, pa.reshape(-1, 3)).reshape(pa.shape) + rng.normal(0, noise_m, pa.shape)
    mirrored = rng.random(n) < mirrored_share
    pb[mirrored] = pb[mirrored][:, MIRROR]
    bad = rng.random((n, N_JOINTS)) < outlier_share
    pb[bad] += rng.normal(0, 0.5, (int(bad.sum()), 3))
    states = np.full((n, N_JOINTS), 2, dtype=np.uint8)
    return Pairs(t.astype(np.int64), pa, pb, states, states.copy()), mirrored


def _angle(r: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))))


TRUE = as_transform(Rotation.from_euler("y", 46, degrees=True).as_matrix(), [1.6, 0.0, 0.9])


def test_all_joint_fit_recovers_a_squat_pose_with_mirrored_samples_and_outliers() -> None:
    pairs, mirrored = _pairs(TRUE, mirrored_share=0.3, outlier_share=0.05)
    start = TRUE @ as_transform(Rotation.from_euler("y", 8, degrees=True).as_matrix(), [0.1] * 3)
    res = fit_all_joints(pairs, np.eye(4), np.eye(4), start, model="full")
    assert not isinstance(res, type(None))
    fit, corr = res  # type: ignore[misc]
    assert _angle(fit.b_to_a[:3, :3].T @ TRUE[:3, :3]) < 0.2
    assert np.linalg.norm(fit.b_to_a[:3, 3] - TRUE[:3, 3]) < 0.01
    np.testing.assert_array_equal(corr.mirrored, mirrored)


@settings(max_examples=15, deadline=None)
@given(
    st.floats(-180, 180), st.floats(-20, 20), st.floats(-20, 20),
    st.lists(st.floats(-3, 3), min_size=3, max_size=3),
)  # fmt: skip
def test_all_joint_fit_is_exact_without_noise(
    yaw: float, pitch: float, roll: float, t: list[float]
) -> None:
    pose = as_transform(Rotation.from_euler("yxz", [yaw, pitch, roll], degrees=True).as_matrix(), t)
    pairs, _ = _pairs(pose, n=90, noise_m=0.0)
    res = fit_all_joints(pairs, np.eye(4), np.eye(4), pose, model="full")
    fit, _corr = res  # type: ignore[misc]
    np.testing.assert_allclose(fit.b_to_a, pose, atol=1e-6)


def test_joints_not_tracked_in_both_views_are_left_out() -> None:
    pairs, _ = _pairs(TRUE, n=30)
    states_b = pairs.states_b.copy()  # type: ignore[union-attr]
    states_b[:, Joint.HandLeft] = 1  # Inferred in b: a guess, not a correspondence
    p = Pairs(pairs.t_ns, pairs.a, pairs.b, pairs.states_a, states_b)
    corr = joint_correspondences(p, np.eye(4), np.eye(4), TRUE)
    assert len(corr) == 30 * (N_JOINTS - 1) and Joint.HandLeft not in set(corr.joint.tolist())


def test_time_blocks_are_contiguous_and_even() -> None:
    labels = time_blocks(10, 4)
    assert labels.tolist() == [0, 0, 0, 1, 1, 2, 2, 2, 3, 3]
    assert time_blocks(0, 4).size == 0


def test_selection_keeps_the_plain_fit_unless_a_step_beats_it_on_held_out_blocks() -> None:
    pairs, _ = _pairs(TRUE, noise_m=0.01)
    off = TRUE @ as_transform(Rotation.from_euler("y", 3, degrees=True).as_matrix(), [0.05] * 3)

    def plain(sw: np.ndarray) -> np.ndarray:
        return fit_all_joints(pairs, np.eye(4), np.eye(4), TRUE, model="full", sample_weight=sw)[
            0
        ].b_to_a  # type: ignore[index]

    sel = select(
        pairs, {"plain": plain, "worse": lambda _sw: off, "fails": lambda _sw: None}, plain="plain"
    )
    assert sel.chosen == "plain" and sel.scores_mm["fails"] == float("inf")
    assert sel.scores_mm["worse"] > sel.scores_mm["plain"]
    better = select(pairs, {"plain": lambda _sw: off, "step": plain}, plain="plain")
    assert better.chosen == "step"
    # The score is what a user sees: the median joint distance on the held-out samples.
    held = np.zeros(len(pairs), bool)
    held[:100] = True
    assert held_out_score(pairs, TRUE, held) < 0.02 < held_out_score(pairs, off, held)


def test_block_bootstrap_covers_the_true_pose() -> None:
    """Over independent synthetic squats, the true pose lies inside the reported 95 % bounds
    (rotation and camera origin) at least 90 % of the time, and the bounds are not vacuous."""
    inside, widths = [], []
    for seed in range(20):
        pairs, _ = _pairs(TRUE, n=450, noise_m=0.03, seed=seed)
        est = fit_all_joints(pairs, np.eye(4), np.eye(4), TRUE, model="full")[0].b_to_a  # type: ignore[index]

        def fitter(sw: np.ndarray, est: np.ndarray = est, pairs: Pairs = pairs) -> np.ndarray:
            return fit_all_joints(
                pairs, np.eye(4), np.eye(4), est, model="full", sample_weight=sw, rounds=1
            )[0].b_to_a  # type: ignore[index]

        unc = block_bootstrap(
            pairs.t_ns, est, fitter, np.median(pairs.b[:, Joint.Neck], axis=0), seed=seed
        )
        assert unc is not None
        rot = _angle(est[:3, :3].T @ TRUE[:3, :3])
        org = np.linalg.norm(est[:3, 3] - TRUE[:3, 3]) * 1000
        inside.append(rot <= unc.rotation_ci95_deg and org <= unc.translation_ci95_mm)
        widths.append(unc.rotation_ci95_deg)
    assert np.mean(inside) >= 0.9, inside
    assert np.median(widths) < 0.5


def test_correlation_time_of_white_and_smooth_residuals() -> None:
    rng = np.random.default_rng(0)
    t = (np.arange(3000) * PERIOD).astype(np.int64)
    white = rng.normal(size=(3000, 3))
    assert correlation_time_s(t, white) < 0.1
    smooth = np.stack([np.convolve(w, np.ones(30) / 30, mode="same") for w in white.T], axis=1)
    assert 0.5 < correlation_time_s(t, smooth) < 1.5


def test_model_spread_is_the_largest_disagreement_and_adds_to_the_bound() -> None:
    from tracking.registration.uncertainty import combined_bound, model_spread

    person_b = np.array([0.0, 1.0, 2.5])
    shifted = TRUE.copy()
    shifted[:3, 3] += [0.0, 0.0, 0.012]
    turned = as_transform(Rotation.from_euler("y", 46.5, degrees=True).as_matrix(), TRUE[:3, 3])
    spread = model_spread(TRUE, {"shifted": shifted, "turned": turned}, person_b)
    assert spread.models == ("shifted", "turned")
    assert np.isclose(spread.rotation_deg, 0.5) and np.isclose(spread.translation_mm, 12.0)
    # At the person: 12 mm from the shift, or 0.5 deg about +y at 2.5 m from that axis.
    assert np.isclose(spread.at_person_mm, np.radians(0.5) * 2.5 * 1000, rtol=0.01)
    assert model_spread(TRUE, {}, person_b).rotation_deg == 0.0
    assert combined_bound(1.0, 0.5) == 1.5  # a bias adds linearly, not in quadrature


def test_rivals_are_the_candidates_within_one_standard_error_of_the_chosen() -> None:
    from tracking.registration.selection import Selection

    sel = Selection(
        "best",
        fold_mm={
            "best": [20.0, 22.0, 21.0, 23.0],
            "noisy": [19.0, 25.0, 20.0, 24.5],  # worse by 0.6 on average, SE 0.9: a rival
            "worse": [22.0, 24.0, 23.0, 25.0],  # worse by 2 in every block: rejected
            "failed": [float("inf")] * 4,
        },
    )
    assert sel.indistinguishable() == ["noisy"]


def test_least_squares_twin_is_exact_without_noise_and_respects_sample_weights() -> None:
    from tracking.registration.alljoint import least_squares_twin

    pairs, _ = _pairs(TRUE, noise_m=0.0, mirrored_share=0.3)
    twin = least_squares_twin(pairs, np.eye(4), np.eye(4), TRUE, model="full")
    assert isinstance(twin, np.ndarray)
    assert np.allclose(twin, TRUE, atol=1e-9)  # the mirrored samples relabelled by the pose
    none = least_squares_twin(
        pairs, np.eye(4), np.eye(4), TRUE, model="full", sample_weight=np.zeros(len(pairs))
    )
    assert not isinstance(none, np.ndarray) and "at least 30" in none.reason


def test_a_systematic_joint_offset_is_beyond_the_bootstrap_and_inside_the_twin_bound() -> None:
    """b's body model snaps the hands and feet 100 mm off in its own frame in every other half
    second (a limb placed differently when seen from one side). The robust fit down-weights
    those joints, a least-squares fit does not: the two poses differ by the same amount in
    every resample, which the block bootstrap cannot see, so its bound alone misses the
    least-squares pose; with the twin in the model spread the bound holds it."""
    from tracking.registration.alljoint import least_squares_twin
    from tracking.registration.uncertainty import model_spread

    pairs, _ = _pairs(TRUE, n=900, noise_m=0.01, seed=3)
    ends = [Joint.HandLeft, Joint.HandRight, Joint.FootLeft, Joint.FootRight, Joint.HandTipLeft,
            Joint.HandTipRight, Joint.ThumbLeft, Joint.ThumbRight, Joint.AnkleLeft]  # fmt: skip
    b = pairs.b.copy()
    snapped = (np.arange(len(pairs)) // 15) % 2 == 0
    b[np.ix_(snapped, ends)] += np.array([0.1, -0.033, 0.05])
    biased = Pairs(pairs.t_ns, pairs.a, b, pairs.states_a, pairs.states_b)
    eye = np.eye(4)
    est = fit_all_joints(biased, eye, eye, TRUE, model="full")[0].b_to_a  # type: ignore[index]

    def fitter(sw: np.ndarray) -> np.ndarray:
        return fit_all_joints(biased, eye, eye, est, model="full", sample_weight=sw)[0].b_to_a  # type: ignore[index]

    twin = least_squares_twin(biased, eye, eye, est, model="full")
    assert isinstance(twin, np.ndarray)
    person_b = np.median(biased.b[:, Joint.Neck], axis=0)
    gap_deg = _angle(est[:3, :3].T @ twin[:3, :3])
    gap_mm = float(np.linalg.norm(est[:3, 3] - twin[:3, 3])) * 1000
    alone = block_bootstrap(biased.t_ns, est, fitter, person_b, seed=0)
    spread = model_spread(est, {"least_squares": twin}, person_b)
    both = block_bootstrap(biased.t_ns, est, fitter, person_b, seed=0, model=spread)
    assert alone is not None and both is not None
    assert gap_mm > alone.translation_ci95_mm and gap_deg > alone.rotation_ci95_deg
    assert gap_mm <= both.translation_ci95_mm and gap_deg <= both.rotation_ci95_deg
    assert both.models == ("least_squares",)
    assert gap_mm > 10.0 * alone.translation_ci95_mm  # systematic: far beyond the resampling
