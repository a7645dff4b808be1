"""The offline path: batch combination, smoother, kinematic body, against the live engine."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from tracking.body import BONES, N_JOINTS, TrackingState
from tracking.conventions import NS_PER_S
from tracking.errors import ValidationError
from tracking.fusion import FusionConfig, fuse_frames, fuse_recording
from tracking.fusion.batch import measure
from tracking.fusion.filter import ConstantVelocityKalman, FilterConfig, bone_lengths
from tracking.fusion.kinematic import BONE_NAMES, fit_body
from tracking.fusion.metrics import Scores, observed_at, score, truth_at
from tracking.fusion.offline import fuse_offline, sigma_from_confidence
from tracking.fusion.smoother import SmootherConfig, smooth
from tracking.fusion.synthetic import scene
from tracking.recording import Recording

P = 33_333_333
DT = P / NS_PER_S


def registration(rec: Recording) -> dict[str, np.ndarray]:
    assert rec.truth is not None
    return {s: t.cam_to_world for s, t in rec.truth.sensors.items()}


@pytest.fixture(scope="module")
def one_person() -> Recording:
    return scene(4.0, n_sensors=5, n_persons=1, seed=21)


@pytest.fixture(scope="module")
def three_persons() -> Recording:
    return scene(4.0, n_sensors=6, n_persons=3, seed=22)


def _walk(t_n: int, rng: np.random.Generator) -> np.ndarray:
    """(T, 2, 25, 3) smooth random trajectories."""
    t = np.arange(t_n)[:, None, None, None] * DT
    phase = rng.uniform(0, 2 * np.pi, (1, 2, N_JOINTS, 3))
    return 0.3 * np.sin(1.3 * t + phase) + 0.5 * t * rng.uniform(-1, 1, (1, 2, N_JOINTS, 3))


def test_forward_pass_is_the_live_filter() -> None:
    """Where the smoother has no future to use, it is the live filter: its forward pass,
    without the outlier gate, equals the causal filter run tick by tick (gaps, a restart after
    a long gap and one after a jump included)."""
    rng = np.random.default_rng(3)
    t_n = 120
    z = _walk(t_n, rng) + rng.normal(0, 0.01, (t_n, 2, N_JOINTS, 3))
    conf = rng.uniform(0.2, 1.0, (t_n, 2, N_JOINTS))
    z[10:13, 0, 3] = np.nan  # a short drop-out
    z[40:60, 1, :5] = np.nan  # longer than reset_s: a restart
    z[80:, 0, 7] += 0.5  # a jump beyond reset_m: a restart
    cfg = FilterConfig()
    live = ConstantVelocityKalman(2, cfg)
    out = np.array([live(z[t], conf[t], t * P, np.arange(2)) for t in range(t_n)])  # (T, 2, 25, 3)
    r = cfg.meas_sigma**2 / np.maximum(conf, 0.05)
    fwd = smooth(z, r, DT, SmootherConfig(filter=cfg), gate=np.inf).forward
    assert np.array_equal(np.isnan(out), np.isnan(fwd))
    np.testing.assert_allclose(fwd, out, atol=1e-9, equal_nan=True)


def test_smoother_uses_the_future_bridges_gaps_and_carries_its_uncertainty() -> None:
    rng = np.random.default_rng(5)
    t_n = 150
    truth = _walk(t_n, rng)
    z = truth + rng.normal(0, 0.015, truth.shape)
    z[60:66] = np.nan  # a 0.2 s gap for everyone
    z[100, 0, 4] += 0.25  # one gross outlier
    cfg = SmootherConfig()
    r = np.full(z.shape[:-1], cfg.meas_sigma**2)
    out = smooth(z, r, DT, cfg)
    err_s = np.linalg.norm(out.positions - truth, axis=-1)
    err_f = np.linalg.norm(out.forward - truth, axis=-1)
    err_z = np.linalg.norm(z - truth, axis=-1)
    seen = np.isfinite(err_z)
    assert np.nanmean(err_s[seen]) < 0.7 * np.nanmean(err_z[seen])
    assert np.nanmean(err_s[seen]) < np.nanmean(err_f[seen])
    # The gap is bridged, its uncertainty larger in the middle than at measured instants.
    assert np.isfinite(out.positions[60:66]).all()
    assert np.nanmean(err_s[60:66]) < 0.05
    assert out.sigma[63].min() > out.sigma[30].max()
    # The outlier moves the smoothed joint by far less than its size.
    assert err_s[100, 0, 4] < 0.06
    assert np.all(out.sigma[seen] > 0)


def test_smoother_extends_only_as_far_as_its_uncertainty_allows() -> None:
    rng = np.random.default_rng(6)
    t_n = 90
    truth = _walk(t_n, rng)
    z = truth + rng.normal(0, 0.01, truth.shape)
    z[:30, :, 0] = np.nan  # a joint that enters the view late
    z[60:, :, 0] = np.nan  # and leaves early
    cfg = SmootherConfig()
    out = smooth(z, np.full(z.shape[:-1], cfg.meas_sigma**2), DT, cfg)
    have = np.isfinite(out.positions[:, 0, 0]).all(axis=-1)
    before = np.flatnonzero(have[:30])
    after = np.flatnonzero(have[60:])
    assert 0 < before.size < 30 and 0 < after.size < 30  # some extension, not all the way
    assert np.all(out.sigma[have, 0, 0] <= cfg.max_sigma_m)
    assert np.isnan(out.positions[0, 0, 0]).all() and np.isnan(out.positions[-1, 0, 0]).all()


def test_batch_combination_agrees_with_the_live_engine(one_person: Recording) -> None:
    """Without filtering, the batch path's combined joints are the live engine's (same
    weights, front/rear, combination) wherever the live engine did not fill a joint."""
    c2w = registration(one_person)
    cfg = FusionConfig(filter=None)
    frames = list(fuse_frames(one_person, c2w, config=cfg))
    m = measure(one_person, c2w, config=cfg)
    assert m.person_id.shape[0] == 1
    assert m.t_ns.shape[0] == len(frames)
    assert np.array_equal(m.t_ns, [f.timestamp_ns for f in frames])
    same = total = 0
    # The live engine reports a new person after two ticks (confirmation); offline it is
    # there from its first instant.
    live_seen = np.array([bool(f.persons) for f in frames])
    assert (live_seen & ~m.present[:, 0]).sum() == 0
    assert (~live_seen & m.present[:, 0]).sum() <= 3
    for t, f in enumerate(frames):
        if not f.persons:
            continue
        live = f.persons[0].positions
        batch = m.positions[t, 0]
        both = np.isfinite(batch).all(axis=-1) & np.isfinite(live).all(axis=-1)
        total += int(both.sum())
        same += int((np.linalg.norm(batch - live, axis=-1)[both] < 1e-9).sum())
    assert total > 0.9 * N_JOINTS * sum(bool(f.persons) for f in frames)
    assert same > 0.99 * total


def _run(frames_track: list[dict[int, np.ndarray]], rec: Recording, ts: np.ndarray) -> Scores:
    assert rec.truth is not None
    return score(frames_track, truth_at(rec.truth.persons, ts), observed_at(rec, ts))


def test_offline_beats_the_causal_filter_and_holds_one_body(one_person: Recording) -> None:
    c2w = registration(one_person)
    frames = list(fuse_frames(one_person, c2w))
    ts = np.array([f.timestamp_ns for f in frames])
    causal = _run([{p.person_id: p.positions for p in f.persons} for f in frames], one_person, ts)
    off = fuse_offline(one_person, c2w)
    track = [
        {int(off.person_id[p]): off.positions[t, p] for p in np.flatnonzero(off.present[t])}
        for t in range(off.t_ns.shape[0])
    ]
    ours = _run(track, one_person, off.t_ns)
    assert ours.mpjpe_mm < causal.mpjpe_mm
    assert ours.jitter_mm < causal.jitter_mm
    assert ours.coverage_body >= causal.coverage_body
    assert ours.lr_swaps == 0 and ours.id_switches == 0
    lengths = bone_lengths(off.positions[:, 0])
    sd = np.nanstd(lengths, axis=0)
    assert np.nanmax(sd) < 1e-4  # one set of bone lengths: exact up to rounding
    np.testing.assert_allclose(np.nanmedian(lengths, axis=0), off.bones[0], atol=1e-6)


def test_several_persons_keep_their_ids_offline(three_persons: Recording) -> None:
    c2w = registration(three_persons)
    off = fuse_offline(three_persons, c2w)
    assert off.person_id.shape[0] == 3
    track = [
        {int(off.person_id[p]): off.positions[t, p] for p in np.flatnonzero(off.present[t])}
        for t in range(off.t_ns.shape[0])
    ]
    ours = _run(track, three_persons, off.t_ns)
    assert ours.id_switches == 0 and ours.lr_swaps == 0
    assert ours.mpjpe_mm < 30.0


def test_fused_recording_lists_the_bone_lengths_and_the_uncertainty(one_person: Recording) -> None:
    fused, issues = fuse_recording(one_person, registration(one_person))
    assert not issues
    meta = fused.meta
    assert meta["fusion_path"].startswith("offline")
    (pid,) = meta["bone_lengths_m"]
    bones = meta["bone_lengths_m"][pid]
    assert list(bones) == list(BONE_NAMES)
    assert all(v is None or 0.0 < v < 0.7 for v in bones.values())
    stream = fused.streams["fusion"]
    assert np.all(stream.tracking_id == int(pid))
    assert stream.confidence is not None
    tracked = stream.states == int(TrackingState.Tracked)
    sigma = sigma_from_confidence(stream.confidence[tracked])
    assert np.all((sigma > 0) & (sigma < 0.05))
    causal, _ = fuse_recording(one_person, registration(one_person), causal=True)
    assert "bone_lengths_m" not in causal.meta


def _constrained(y: np.ndarray, w: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """The reference: SLSQP on min sum w |x - y|^2 s.t. every bone at its length."""

    def cost(x: np.ndarray) -> float:
        return float((w * ((x.reshape(N_JOINTS, 3) - y) ** 2).sum(axis=1)).sum())

    cons = [
        {
            "type": "eq",
            "fun": lambda x, b=b: float(
                np.linalg.norm(
                    x.reshape(N_JOINTS, 3)[BONES[b, 1]] - x.reshape(N_JOINTS, 3)[BONES[b, 0]]
                )
                - lengths[b]
            ),
        }
        for b in range(len(BONES))
    ]
    res = minimize(cost, y.ravel(), constraints=cons, method="SLSQP", options={"maxiter": 200})
    assert res.success, res.message
    return np.asarray(res.x.reshape(N_JOINTS, 3))


def test_body_fit_is_exact_in_length_and_near_the_constrained_optimum(
    one_person: Recording,
) -> None:
    """The vectorised projection against scipy's constrained solution of the same problem."""
    assert one_person.truth is not None
    truth = next(iter(one_person.truth.persons.values())).positions[::40][:8]
    lengths = bone_lengths(truth[:1])[0]
    rng = np.random.default_rng(8)
    y = truth + rng.normal(0, 0.02, truth.shape)
    sigma = rng.uniform(0.01, 0.04, truth.shape[:-1])
    x = fit_body(y[:, None], sigma[:, None], lengths[None])[:, 0]
    np.testing.assert_allclose(
        bone_lengths(x), np.broadcast_to(lengths, (x.shape[0], 24)), atol=1e-9
    )
    w = 1.0 / sigma**2
    for k in range(x.shape[0]):
        ref = _constrained(y[k], w[k], lengths)
        ours = (w[k] * ((x[k] - y[k]) ** 2).sum(axis=1)).sum()
        best = (w[k] * ((ref - y[k]) ** 2).sum(axis=1)).sum()
        assert ours <= 1.05 * best + 1e-9


def test_bad_values_offline_are_reported_and_cleaned(one_person: Recording) -> None:
    """The offline path cleans and reports what the live engine does: a tracked joint
    without a finite position, a body with every joint NotTracked, an unknown sensor."""
    import dataclasses

    st = one_person.streams["k0"]
    pos = st.positions.copy()
    states = st.states.copy()
    pos[10, 3] = np.nan  # Tracked, no position
    states[20] = 0  # every joint NotTracked
    bad = dataclasses.replace(st, positions=pos, states=states)
    rec = dataclasses.replace(one_person, streams={**one_person.streams, "k0": bad})
    c2w = registration(one_person)
    c2w["ghost"] = np.eye(4)
    fused, issues = fuse_recording(rec, {k: v for k, v in c2w.items() if k != "k4"})
    for kind in ("bad_values", "empty_body", "unknown_sensor"):
        assert issues.count(kind) >= 1, kind
    stream = fused.streams["fusion"]
    assert stream.n_bodies > 100 and np.isfinite(stream.positions[stream.states > 0]).all()
    with pytest.raises(ValidationError, match="not a rigid transform"):
        fuse_recording(one_person, {"k0": np.diag([2.0, 1, 1, 1])})


def test_a_view_without_shoulders_and_hips_is_judged_by_the_persons_heading() -> None:
    """A tracklet whose bodies never show a left-right axis (shoulders and hips not tracked)
    takes its front/rear decision from where the person faces, as the person's other views
    have voted it nearest in time: the camera behind the person sees the back."""
    from tracking.body import MIRROR
    from tracking.fusion.batch import _facing, _Rows
    from tracking.fusion.facing import forward_axis
    from tracking.fusion.synthetic import TEMPLATE

    body = TEMPLATE - TEMPLATE.mean(axis=0) + np.array([0.0, 1.0, 0.0])
    fwd = forward_axis(body)
    cams = np.stack([3.0 * fwd, -3.0 * fwd])  # 0 in front of the person, 1 behind it
    cams[:, 1] = 1.5
    n = 20
    tracked = np.full(N_JOINTS, int(TrackingState.Tracked), dtype=np.uint8)
    hidden = tracked.copy()
    from tracking.body import Joint

    for j in (Joint.ShoulderLeft, Joint.ShoulderRight, Joint.HipLeft, Joint.HipRight):
        hidden[int(j)] = int(TrackingState.NotTracked)
    back = body[MIRROR].copy()  # the SDK labels a rear view as if it were a front one
    back[hidden == int(TrackingState.NotTracked)] = np.nan
    # Sensor 0 sees the front for the first half; sensor 1 the hidden back for the second.
    world = np.concatenate([np.repeat(body[None], n // 2, 0), np.repeat(back[None], n // 2, 0)])
    states = np.concatenate(
        [np.repeat(tracked[None], n // 2, 0), np.repeat(hidden[None], n // 2, 0)]
    )
    half = np.arange(n // 2)
    rows = _Rows(
        sensor=np.r_[np.zeros(n // 2), np.ones(n // 2)].astype(np.int64),
        t_ns=np.r_[half, half + n // 2].astype(np.int64) * P,
        frame=np.r_[half, half + n // 2].astype(np.int64),
        tid=np.r_[np.full(n // 2, 7), np.full(n // 2, 9)].astype(np.uint64),
        cam=world.copy(),
        world=world,
        states=states,
        ori=np.full((n, N_JOINTS, 4), np.nan),
        conf=np.ones((n, N_JOINTS)),
        tracklet=np.r_[np.zeros(n // 2), np.ones(n // 2)].astype(np.int64),
    )
    rear = _facing(rows, np.zeros(n, dtype=np.int64), cams, 0, P, n, 1, FusionConfig())
    assert not rear[: n // 2].any(), "the front view was taken for a rear one"
    assert rear[n // 2 :].all(), "the camera behind the person was not taken for a rear view"


def test_a_front_rear_decision_changes_only_where_the_labels_jump() -> None:
    """One camera behind a worker, who walks away (the motion says rear), then stands still
    (only the SDK's front-facing labels speak, weakly for front): a mirroring SDK keeps its
    labels until the person passes a side view, so that whole run is one rear view. The
    worker then turns round to face the camera; the SDK's labels jump at the side view, and
    from there on it is a front view."""
    from scipy.spatial.transform import Rotation

    from tracking.body import MIRROR, Joint
    from tracking.fusion.batch import _facing, _Rows
    from tracking.fusion.facing import forward_axis
    from tracking.fusion.synthetic import TEMPLATE

    body = TEMPLATE - TEMPLATE.mean(axis=0)
    fwd = forward_axis(body)
    cams = (-3.0 * fwd + np.array([0.0, 1.5, 0.0]))[None]
    walk, stand, turn, face = 15, 12, 16, 10
    n = walk + stand + turn + face
    angle = np.r_[np.zeros(walk + stand), np.linspace(0, np.pi, turn), np.full(face, np.pi)]
    true = np.einsum("tij,kj->tki", Rotation.from_euler("y", angle[:, None]).as_matrix(), body)
    true += np.array([0.0, 1.0, 0.0]) + np.minimum(np.arange(n), walk)[:, None, None] * DT * fwd
    labelled = np.where((angle < np.pi / 2)[:, None, None], true[:, MIRROR], true)  # the SDK
    tracked = np.full(N_JOINTS, int(TrackingState.Tracked), dtype=np.uint8)
    for j in (Joint.FootLeft, Joint.FootRight):  # no feet cue
        tracked[int(j)] = int(TrackingState.NotTracked)
    labelled[:, tracked == 0] = np.nan
    frames = np.arange(n, dtype=np.int64)
    rows = _Rows(
        sensor=np.zeros(n, dtype=np.int64),
        t_ns=frames * P,
        frame=frames,
        tid=np.full(n, 7, dtype=np.uint64),
        cam=labelled.copy(),
        world=labelled,
        states=np.repeat(tracked[None], n, 0),
        ori=np.full((n, N_JOINTS, 4), np.nan),
        conf=np.ones((n, N_JOINTS)),
        tracklet=np.zeros(n, dtype=np.int64),
    )
    rear = _facing(rows, np.zeros(n, dtype=np.int64), cams, 0, P, n, 1, FusionConfig())
    assert rear[:walk].all(), "walking away from the camera was not taken for a rear view"
    assert rear[walk : walk + stand].all(), "standing still turned the person round"
    np.testing.assert_array_equal(rear[walk + stand :], angle[walk + stand :] < np.pi / 2)


def test_measurement_blocks_change_nothing(three_persons: Recording) -> None:
    """Every step of the batch combination is per instant: blocks of any length (here
    shorter than a second, with persons occluding each other) give the same arrays."""
    c2w = registration(three_persons)
    whole = measure(three_persons, c2w, block_ticks=10_000)
    short = measure(three_persons, c2w, block_ticks=7)
    assert whole.person_id.shape[0] == 3
    for name in ("present", "positions", "weight", "confidence", "states", "orientations"):
        np.testing.assert_array_equal(getattr(short, name), getattr(whole, name), err_msg=name)


@pytest.mark.parametrize(("t_n", "p_n"), [(0, 2), (1, 2), (3, 0)])
def test_smoother_takes_empty_and_single_instant_input(t_n: int, p_n: int) -> None:
    rng = np.random.default_rng(t_n)
    z = rng.normal(0.0, 0.3, (t_n, p_n, N_JOINTS, 3))
    out = smooth(z, np.full(z.shape[:-1], 1e-4), DT)
    assert out.positions.shape == z.shape and out.sigma.shape == z.shape[:-1]
    # A single measurement starts the joint there, with the measurement's spread.
    np.testing.assert_array_equal(out.positions, z)
    np.testing.assert_allclose(out.sigma, 0.01)
