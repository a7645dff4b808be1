"""The live tick's shortcuts give the numbers of the plain computations they replace.

The tick keeps its frames in one record per frame, its filter state in one row per joint and
takes fewer numpy calls on small arrays; each shortcut is checked here against the plain way
of doing the same (a buffer that shifts every column, a filter that keeps every quantity in
its own array, the component-by-component sums), piece by piece and over whole recordings.
The weights and every other formula are the engine's own on both sides, so these checks hold
whatever those formulas are.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import numpy.typing as npt
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import tracking.lastaxis as lastaxis_module
import tracking.sync.interpolate as interpolate_module
from tracking.conventions import KINECT2_PERIOD_NS, MAX_BODIES, NS_PER_S
from tracking.fusion.align import AlignConfig, FrameBuffer
from tracking.fusion.associate import body_centres
from tracking.fusion.engine import FusedFrame, FusionConfig, FusionEngine
from tracking.fusion.filter import ConstantVelocityKalman, FilterConfig, kalman_step
from tracking.fusion.offline import fuse_frames
from tracking.fusion.synthetic import scene
from tracking.recording import Recording
from tracking.sync import slerp

P = KINECT2_PERIOD_NS
FloatArray = npt.NDArray[np.float64]


class PlainBuffer(FrameBuffer):
    """The buffer with one array per column, each shifted on its own at every frame."""

    def __init__(self, n_sensors: int, config: AlignConfig) -> None:
        super().__init__(n_sensors, config)
        for name in ("valid", "tid", "pos", "states", "ori", "conf", "rear", "pending"):
            setattr(self, name, getattr(self, name).copy())

    def insert(
        self,
        sensor: int,
        t_ns: int,
        tracking_id: npt.NDArray[np.uint64],
        positions: FloatArray,
        states: npt.NDArray[np.uint8],
        orientations: FloatArray,
        confidence: FloatArray,
        *,
        pending: bool = True,
    ) -> str | None:
        row = self.ts[sensor]
        i = int(np.searchsorted(row, t_ns, side="left"))
        if i < row.shape[0] and row[i] == t_ns:
            return "duplicate timestamp"
        if i == 0:
            return "late: older than every buffered frame"
        row[: i - 1] = row[1:i]
        row[i - 1] = t_ns
        self._ts_rows[sensor] = row.tolist()
        for col in (
            self.pending,
            self.valid,
            self.tid,
            self.pos,
            self.states,
            self.ori,
            self.conf,
            self.rear,
        ):
            col[sensor, : i - 1] = col[sensor, 1:i]
        n = tracking_id.shape[0]
        self.valid[sensor, i - 1] = False
        self.rear[sensor, i - 1] = False
        if n:
            self.valid[sensor, i - 1, :n] = True
            self.tid[sensor, i - 1, :n] = tracking_id
            self.pos[sensor, i - 1, :n] = positions
            self.states[sensor, i - 1, :n] = states
            self.ori[sensor, i - 1, :n] = orientations
            self.conf[sensor, i - 1, :n] = confidence
        self.pending[sensor, i - 1] = pending
        return None


class PlainKalman(ConstantVelocityKalman):
    """The filter with position, velocity and each covariance term in arrays of their own."""

    def __init__(self, n: int, config: FilterConfig) -> None:
        super().__init__(n, config)
        for name in ("x", "v", "pxx", "pxv", "pvv"):
            setattr(self, name, getattr(self, name).copy())

    def __call__(
        self, z: FloatArray, confidence: FloatArray, t_ns: int, tracks: npt.NDArray[np.intp]
    ) -> FloatArray:
        c = self.config
        x, v = self.x[tracks], self.v[tracks]
        dt = (t_ns - self.t_ns[tracks]) / NS_PER_S
        seen = np.isfinite(z).all(axis=-1)
        r = c.meas_sigma**2 / np.maximum(confidence, 0.05)
        x_new, v_new, pxx, pxv, pvv, _ = kalman_step(
            x, v, self.pxx[tracks], self.pxv[tracks], self.pvv[tracks], z, r, dt, c
        )
        self.x[tracks] = np.where(seen[..., None], x_new, x)
        self.v[tracks] = np.where(seen[..., None], v_new, v)
        self.pxx[tracks] = np.where(seen, pxx, self.pxx[tracks])
        self.pxv[tracks] = np.where(seen, pxv, self.pxv[tracks])
        self.pvv[tracks] = np.where(seen, pvv, self.pvv[tracks])
        self.t_ns[tracks] = np.where(seen, t_ns, self.t_ns[tracks])
        return np.asarray(np.where(seen[..., None], x_new, np.nan))


def _bodies(rng: np.random.Generator, n: int) -> tuple[FloatArray, ...]:
    pos = rng.normal(size=(n, 25, 3))
    pos[rng.random((n, 25)) < 0.1] = np.nan
    ori = rng.normal(size=(n, 25, 4))
    return pos, rng.integers(0, 3, (n, 25)).astype(np.uint8), ori, rng.random((n, 25))


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 8))
def test_the_buffer_holds_what_a_column_by_column_buffer_holds(seed: int, frames: int) -> None:
    """Frames in any order (late ones, duplicates, empty ones) end up in the same slots."""
    rng = np.random.default_rng(seed)
    config = AlignConfig(buffer_frames=frames)
    buffers = (FrameBuffer(3, config), PlainBuffer(3, config))
    for _ in range(40):
        sensor = int(rng.integers(0, 3))
        t = int(rng.integers(0, 30)) * P
        n = int(rng.integers(0, MAX_BODIES + 1))
        tid = rng.choice(50, n, replace=False).astype(np.uint64)
        pos, states, ori, conf = _bodies(rng, n)
        pending = bool(rng.random() < 0.5)
        why = [b.insert(sensor, t, tid, pos, states, ori, conf, pending=pending) for b in buffers]
        assert why[0] == why[1]
        rear = rng.random((config.buffer_frames, MAX_BODIES)) < 0.5
        for b in buffers:  # the engine's front/rear decisions, on the valid bodies
            b.rear[sensor] |= rear & b.valid[sensor]
    new, plain = buffers
    assert np.array_equal(new.ts, plain.ts)
    assert new._ts_rows == plain.ts.tolist()
    assert np.array_equal(new.valid, plain.valid)
    assert np.array_equal(new.pending, plain.pending)
    assert np.array_equal(new.rear, plain.rear)
    v = plain.valid  # slots of an empty frame are never read: compare the valid ones
    for name in ("tid", "pos", "states", "ori", "conf"):
        assert np.array_equal(getattr(new, name)[v], getattr(plain, name)[v], equal_nan=True)
    for t in range(0, 30 * P, P // 3):
        a, b = new.align(t), plain.align(t)
        for f in dataclasses.fields(a):
            assert np.array_equal(getattr(a, f.name), getattr(b, f.name), equal_nan=True)


def test_the_filter_state_in_one_row_filters_as_separate_arrays_do() -> None:
    rng = np.random.default_rng(3)
    cfg = FilterConfig()
    new, plain = ConstantVelocityKalman(4, cfg), PlainKalman(4, cfg)
    truth = np.cumsum(rng.normal(0, 0.01, (200, 4, 25, 3)), axis=0)
    for k in range(200):
        tracks = np.flatnonzero(rng.random(4) < 0.8)
        z = truth[k, tracks] + rng.normal(0, 0.01, (tracks.size, 25, 3))
        z[rng.random((tracks.size, 25)) < 0.1] = np.nan
        if k == 120:
            z += 0.5  # a jump: the joints restart
        conf = rng.random((tracks.size, 25))
        t = k * P + int(rng.integers(-P // 4, P // 4))
        assert np.array_equal(new(z, conf, t, tracks), plain(z, conf, t, tracks), equal_nan=True)
        if k == 150:
            gone = np.array([True, False, False, True])
            new.reset(gone)
            plain.reset(gone)
    for name in ("x", "v", "pxx", "pxv", "pvv", "t_ns"):
        assert np.array_equal(getattr(new, name), getattr(plain, name), equal_nan=True)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_slerp_of_a_few_quaternions_is_that_of_many(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, 4))
    b = rng.normal(size=(n, 4))
    a /= np.linalg.norm(a, axis=-1, keepdims=True)
    b /= np.linalg.norm(b, axis=-1, keepdims=True)
    b[0] = a[0]  # identical ends: the near-zero-angle branch
    a[-1] = np.nan
    u = rng.uniform(-0.2, 1.2, n)
    few = slerp(a, b, u)
    wide = slerp(np.tile(a, (64, 1)), np.tile(b, (64, 1)), np.tile(u, 64))  # the long path
    assert np.array_equal(few, wide[:n], equal_nan=True)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 30), st.sampled_from([2, 3, 4]))
def test_dot_of_a_few_vectors_is_the_componentwise_sum(seed: int, n: int, d: int) -> None:
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(n, d)), rng.normal(size=(n, d))
    a[0, 0] = np.nan
    plain, square = a[..., 0] * b[..., 0], a[..., 0] * a[..., 0]
    for i in range(1, d):
        plain = plain + a[..., i] * b[..., i]
        square = square + a[..., i] * a[..., i]
    assert np.array_equal(lastaxis_module.dot(a, b), plain, equal_nan=True)
    assert np.array_equal(lastaxis_module.norm(a), np.sqrt(square), equal_nan=True)


@settings(max_examples=40, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 40))
def test_centres_of_a_few_bodies_are_those_of_many(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    bodies = rng.normal(size=(n, 25, 3))
    bodies[rng.random((n, 25)) < 0.3] = np.nan  # some spine joints missing, some bodies all
    few = body_centres(bodies)
    many = body_centres(np.tile(bodies, (100, 1, 1)))  # the written-out path
    assert np.array_equal(few, many[:n], equal_nan=True)


def _fuse(rec: Recording, plain: bool) -> tuple[list[FusedFrame], list[str]]:
    assert rec.truth is not None
    c2w = {s: t.cam_to_world for s, t in rec.truth.sensors.items()}
    engine = FusionEngine(c2w, config=FusionConfig(keep_views=True))
    if plain:
        engine.buffer = PlainBuffer(len(c2w), engine.config.align)
        engine._filter = PlainKalman(engine._filter.x.shape[0], engine._filter.config)
    return list(fuse_frames(rec, c2w, engine=engine)), engine.issues.lines()


@pytest.fixture(scope="module")
def workshop() -> Recording:
    from tracking.sim.scenario import load
    from tracking.sim.simulate import simulate

    return simulate(load("workshop-6", error_model="view-bias"), seconds=3.0, seed=3)


@pytest.mark.parametrize("source", ["workshop", "ring"])
def test_the_tick_fuses_the_skeletons_of_the_plain_computations(
    source: str, workshop: Recording, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Whole recordings (six Kinects and two workers of the simulator; a ring of eight
    sensors around four persons) through the live engine: every fused joint, state, weight
    and view as with the plain buffer, filter and sums (here: identical; the bar is 1e-9 m)."""
    rec = workshop if source == "workshop" else scene(2.0, n_sensors=8, n_persons=4, seed=31)
    fast, fast_issues = _fuse(rec, plain=False)
    monkeypatch.setattr(lastaxis_module, "_FEW", -1)
    monkeypatch.setattr(interpolate_module, "_FEW", -1)
    plain, plain_issues = _fuse(rec, plain=True)
    assert fast_issues == plain_issues
    assert len(fast) == len(plain)
    assert sum(len(f.persons) for f in fast) > len(fast) // 2  # persons were fused
    for a, b in zip(fast, plain, strict=True):
        assert (a.timestamp_ns, a.frame_number) == (b.timestamp_ns, b.frame_number)
        assert [p.person_id for p in a.persons] == [p.person_id for p in b.persons]
        for p, q in zip(a.persons, b.persons, strict=True):
            assert np.array_equal(p.states, q.states)
            assert np.array_equal(p.contributors, q.contributors)
            for name in ("positions", "orientations", "confidence", "views", "weights"):
                x, y = getattr(p, name), getattr(q, name)
                assert np.array_equal(np.isnan(x), np.isnan(y))
                assert (np.abs(x - y)[~np.isnan(x)] <= 1e-9).all()
