from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from tracking.registration.floor import cam_to_floor, estimate_floor, pitch_deg, yaw_deg
from tracking.registration.planes import fit_plane, tilt_between
from tracking.registration.rigid import FitFailed, RigidFit, apply, as_transform, fit, fit_robust

seeds = st.integers(0, 10_000)


def random_transform(rng: np.random.Generator, yaw_only: bool = False) -> np.ndarray:
    if yaw_only:
        r = Rotation.from_euler("y", rng.uniform(-np.pi, np.pi)).as_matrix()
        t = np.r_[rng.uniform(-3, 3), 0.0, rng.uniform(-3, 3)]
    else:
        r = Rotation.random(random_state=rng.integers(1 << 31)).as_matrix()
        t = rng.uniform(-3, 3, 3)
    return as_transform(r, t)


@given(seed=seeds)
@settings(max_examples=40, deadline=None)
def test_rigid_fit_recovers_a_random_transform_exactly(seed: int) -> None:
    rng = np.random.default_rng(seed)
    b_to_a = random_transform(rng)
    src = rng.uniform(-1, 1, (30, 3))
    np.testing.assert_allclose(fit(src, apply(b_to_a, src)), b_to_a, atol=1e-9)


@given(seed=seeds)
@settings(max_examples=40, deadline=None)
def test_yaw_fit_recovers_a_yaw_and_horizontal_shift_exactly(seed: int) -> None:
    rng = np.random.default_rng(seed)
    b_to_a = random_transform(rng, yaw_only=True)
    src = rng.uniform(-1, 1, (30, 3))
    got = fit(src, apply(b_to_a, src), model="yaw")
    np.testing.assert_allclose(got, b_to_a, atol=1e-9)


@given(seed=seeds, model=st.sampled_from(["full", "yaw"]))
@settings(max_examples=25, deadline=None)
def test_robust_fit_ignores_a_third_of_outliers(seed: int, model: str) -> None:
    rng = np.random.default_rng(seed)
    b_to_a = random_transform(rng, yaw_only=model == "yaw")
    src = rng.uniform(-1, 1, (150, 3))
    dst = apply(b_to_a, src) + rng.normal(0, 0.005, (150, 3))
    bad = rng.random(150) < 0.33
    dst[bad] += rng.uniform(-1, 1, (int(bad.sum()), 3))
    res = fit_robust(src, dst, model=model, rng=np.random.default_rng(seed))  # type: ignore[arg-type]
    assert isinstance(res, RigidFit)
    assert np.abs(res.b_to_a - b_to_a).max() < 0.01
    # 5 mm noise per axis leaves a 3D residual of about 5 * sqrt(3) = 8.7 mm RMS on the
    # inliers; a fixed 10 mm bound failed for some seeds (240) by a tenth of a millimetre.
    assert res.inliers[~bad].mean() > 0.9 and res.rms_m < 2 * 0.005 * np.sqrt(3)


def test_robust_fit_fails_with_a_reason() -> None:
    res = fit_robust(np.zeros((3, 3)), np.zeros((3, 3)))
    assert isinstance(res, FitFailed) and not res and "correspondences" in res.reason
    line = np.outer(np.linspace(0, 1, 50), [1.0, 0, 0])
    res = fit_robust(line, line)
    assert isinstance(res, FitFailed) and "span" in res.reason


@given(pitch=st.floats(-40, 10), roll=st.floats(-10, 10), height=st.floats(0.3, 3))
@settings(max_examples=40, deadline=None)
def test_cam_to_floor_levels_the_camera_and_keeps_its_heading(
    pitch: float, roll: float, height: float
) -> None:
    # A camera pitched and rolled: its floor normal in camera space is world up seen from it.
    r = Rotation.from_euler("zx", [roll, -pitch], degrees=True).as_matrix()  # cam_to_world
    normal = r.T @ [0.0, 1.0, 0.0]
    m = cam_to_floor(normal, height)
    np.testing.assert_allclose(m[:3, :3], r, atol=1e-9)
    floor_point_cam = r.T @ [0.4, -height, 1.7]
    assert abs(apply(m, floor_point_cam[None])[0, 1]) < 1e-9
    assert abs(yaw_deg(m[:3, :3])) < 1e-6
    assert abs(pitch_deg(m[:3, :3]) - pitch) < 1e-6


def test_floor_estimate_is_the_median_and_ignores_missing_frames() -> None:
    planes = np.tile([0.0, np.cos(0.2), np.sin(0.2), 1.4], (20, 1))
    planes[:5] = np.nan
    planes[5] = [0, 1, 0, 9.0]  # one wild frame
    floor = estimate_floor(planes)
    assert floor is not None and floor.n_frames == 15
    assert abs(floor.height_m - 1.4) < 1e-12 and abs(floor.pitch_deg - np.degrees(0.2)) < 1e-9
    assert estimate_floor(np.full((30, 4), np.nan)) is None


@given(seed=seeds)
@settings(max_examples=25, deadline=None)
def test_floor_constrained_fit_keeps_the_floors_pitch_and_roll(seed: int) -> None:
    """Levelled by their floors, two cameras differ by a yaw and a shift only: the fitted
    b_to_a maps b's up onto a's up exactly, whatever the (noisy) points say."""
    rng = np.random.default_rng(seed)
    ra = Rotation.from_euler("zx", rng.uniform(-10, 10, 2), degrees=True).as_matrix()
    rb = Rotation.from_euler("yzx", rng.uniform([-180, -10, -10], [180, 10, 10]), degrees=True)
    a_cam, b_cam = (
        as_transform(ra, np.r_[0, 1.5, 0]),
        as_transform(rb.as_matrix(), np.r_[2, 1.4, 1]),
    )
    world = rng.uniform([-1, 1.4, -1], [1, 1.6, 1], (80, 3))
    pa = apply(np.linalg.inv(a_cam), world) + rng.normal(0, 0.01, (80, 3))
    pb = apply(np.linalg.inv(b_cam), world) + rng.normal(0, 0.01, (80, 3))
    up_a, up_b = ra.T @ [0, 1, 0], rb.as_matrix().T @ [0, 1, 0]
    ta, tb = cam_to_floor(up_a, 1.5), cam_to_floor(up_b, 1.4)
    y = fit(apply(tb, pb), apply(ta, pa), model="yaw")
    b_to_a = np.linalg.inv(ta) @ y @ tb
    np.testing.assert_allclose(b_to_a[:3, :3] @ up_b, up_a, atol=1e-9)
    assert abs((b_to_a @ [0, 0, 0, 1])[:3] @ up_a + 1.5 - 1.4) < 1e-9  # heights from floors


def test_regression_plane_recovers_a_tilted_walk_and_rejects_lines() -> None:
    rng = np.random.default_rng(3)
    r = Rotation.from_euler("x", 3, degrees=True).as_matrix()
    flat = np.c_[rng.uniform(-1, 1, 200), rng.normal(0, 0.01, 200), rng.uniform(-1, 1, 200)]
    plane = fit_plane(flat @ r.T)
    assert not isinstance(plane, FitFailed)
    assert np.degrees(np.arccos(plane.normal @ r[:, 1])) < 0.5
    line = np.c_[np.linspace(-1, 1, 200), np.zeros(200), np.zeros(200)]
    res = fit_plane(line)
    assert isinstance(res, FitFailed) and "line" in res.reason
    np.testing.assert_allclose(tilt_between([0, 1, 0], r[:, 1]) @ [0, 1, 0], r[:, 1], atol=1e-12)


def test_view_bias_shared_by_both_cameras_is_recovered_with_the_pose() -> None:
    """Seeded: a pose and a view-dependent bias (|sin phi| along the line of sight and up,
    sin phi lateral, the same coefficients for both cameras) are fitted back from a
    figure-of-eight walk; the plain fit is off by the bias."""
    from tracking.registration.viewbias import (
        Correspondences,
        bias_basis,
        fit_view_bias,
        user_rotation,
    )

    rng = np.random.default_rng(3)
    t = np.arange(0, 10, 1 / 30)
    u = 2 * np.pi * t / 10
    world = np.stack([0.8 * np.sin(u), 1.5 + 0.0 * u, 0.4 * np.sin(2 * u)], axis=1)
    cam_a = np.array([0.0, 1.5, -2.6])
    cam_b = np.array([0.0, 1.5, 2.6])  # facing each other: the worst case for a ray bias
    k = np.array([[0.02, -0.015, 0.01]])
    t_ns = (t * 1e9).astype(np.int64)
    phi_a, known_a = user_rotation(t_ns, world, cam_a)
    phi_b, known_b = user_rotation(t_ns, world, cam_b)
    seen_a = world + bias_basis(world, cam_a, phi_a) @ k[0]
    seen_b_world = world + bias_basis(world, cam_b, phi_b) @ k[0]
    yaw = np.radians(180.0)
    rot = np.array([[np.cos(yaw), 0, np.sin(yaw)], [0, 1, 0], [-np.sin(yaw), 0, np.cos(yaw)]])
    b_to_a = np.eye(4)
    b_to_a[:3, :3] = rot
    b_to_a[:3, 3] = cam_b - rot @ cam_b  # frame b: the same world turned about camera b
    src = (seen_b_world - b_to_a[:3, 3]) @ rot + rng.normal(0, 0.002, world.shape)
    dst = seen_a + rng.normal(0, 0.002, world.shape)
    start = fit_robust(src, dst, model="yaw", fit_height=True)
    assert isinstance(start, RigidFit)
    plain_err = np.linalg.norm(start.b_to_a[:3, 3] - b_to_a[:3, 3]) * 1000
    n = len(t)
    corr = Correspondences(src, dst, np.arange(n), np.zeros(n, np.int64), ("Neck",), n)
    cam_b_in_b = (cam_b - b_to_a[:3, 3]) @ rot
    phi_bb, _ = user_rotation(t_ns, src, cam_b_in_b)
    res = fit_view_bias(
        corr, start, np.ones(n), known_a & known_b, bias_basis(dst, cam_a, phi_a),
        bias_basis(src, cam_b_in_b, phi_bb), model="yaw", fit_height=True,
    )  # fmt: skip
    assert not isinstance(res, FitFailed), res
    err = np.linalg.norm(res.fit.b_to_a[:3, 3] - b_to_a[:3, 3]) * 1000
    assert plain_err > 10.0  # the bias moves the plain fit by more than a centimetre
    assert err < 2.0
    np.testing.assert_allclose(res.k_m[0], k[0], atol=0.003)
    assert (res.k_sd_m > 0).all() and res.n_used > n // 2


def test_view_bias_fit_refuses_a_walk_without_walking_directions() -> None:
    from tracking.registration.viewbias import Correspondences, fit_view_bias

    rng = np.random.default_rng(0)
    p = rng.normal(0, 0.3, (90, 3))
    start = fit_robust(p, p, model="yaw")
    assert isinstance(start, RigidFit)
    corr = Correspondences(p, p, np.arange(90), np.zeros(90, np.int64), ("Neck",), 90)
    basis = np.zeros((90, 3, 3))
    res = fit_view_bias(
        corr, start, np.ones(90), np.zeros(90, bool), basis, basis, model="yaw", fit_height=False
    )
    assert isinstance(res, FitFailed) and "walking" in res.reason


@given(seed=seeds, k=st.integers(1, 5), n=st.integers(9, 200))
@settings(max_examples=40, deadline=None)
def test_batched_distances_are_every_hypothesis_applied_to_every_point(
    seed: int, k: int, n: int
) -> None:
    from tracking.registration.rigid import _distances

    rng = np.random.default_rng(seed)
    transforms = np.stack([random_transform(rng) for _ in range(k)])
    src, dst = rng.uniform(-2, 2, (n, 3)), rng.uniform(-2, 2, (n, 3))
    expected = np.stack([np.linalg.norm(apply(t, src) - dst, axis=1) for t in transforms])
    np.testing.assert_allclose(_distances(transforms, src, dst), expected, atol=1e-12)
    from tracking.registration.rigid import _squared_distances

    np.testing.assert_allclose(_squared_distances(transforms, src, dst), expected**2, atol=1e-12)


@given(seed=seeds, k=st.integers(1, 4), n=st.integers(1, 300))
@settings(max_examples=60, deadline=None)
def test_ransac_minimal_samples_are_those_of_sorting_the_random_keys(
    seed: int, k: int, n: int
) -> None:
    """The robust fit's minimal samples are the points with the smallest random keys in key
    order, as a full sort of the keys gives: a seeded fit stays the same however the
    sampling is computed."""
    from tracking.registration.rigid import minimal_samples

    got = minimal_samples(np.random.default_rng(seed), 30, n, k)
    keys = np.random.default_rng(seed).random((30, n))
    np.testing.assert_array_equal(got, np.argsort(keys, axis=1)[:, :k])
