"""Estimated clock offsets that the data do not determine are refused, and the chain goes
through the pairs that determine theirs."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.signal import lfilter

from tests.tracking.registration.synthetic import look_at, stream
from tracking.body import N_JOINTS, Joint, JointSeries, TrackingState
from tracking.errors import ErgotrackError
from tracking.recording import Recording, SensorInfo
from tracking.registration import load_extrinsics, save_extrinsics
from tracking.registration.capture import NeckTrack
from tracking.registration.offsets import (
    ClockEdge,
    OffsetUncertainty,
    ScoredOffset,
    grid_minimum,
    loop_refusals,
    offset_uncertainty,
    rival,
)
from tracking.registration.pairing import ClockMode, pair
from tracking.registration.pipeline import RegistrationConfig, register
from tracking.registration.rigid import apply, as_transform, invert

SECOND = 1_000_000_000


def path(seconds: float = 14.0, hz: float = 120.0) -> tuple[np.ndarray, np.ndarray]:
    """An ellipse walked at a varying pace (0-6 s), a straight line at 0.84 m/s (6-8.4 s),
    another such ellipse (8.4-14 s); world frame, ``(t_ns, (T, 3))``. (A circle at a constant
    pace would not do: any time shift of it is a turn about its centre.)"""
    t = np.arange(0.0, seconds, 1 / hz)
    speed = 0.8 * 2 * np.pi / 6
    th1 = 2 * np.pi * t / 6 + 0.3 * np.sin(2 * np.pi * t / 1.5)
    loop1 = np.stack([0.8 * np.sin(th1), np.full_like(t, 1.5), 0.5 * np.cos(th1)], axis=1)
    line = np.stack([speed * (t - 6), np.full_like(t, 1.5), np.full_like(t, 0.5)], axis=1)
    th2 = 2 * np.pi * (t - 8.4) / 5.6 + 0.3 * np.sin(2 * np.pi * (t - 8.4) / 1.4)
    end = speed * 2.4
    loop2 = np.stack([end + 0.8 * np.sin(th2), np.full_like(t, 1.5), 0.5 * np.cos(th2)], axis=1)
    xyz = np.where((t < 6)[:, None], loop1, np.where((t < 8.4)[:, None], line, loop2))
    return (t * 1e9).astype(np.int64), xyz


POSES = {
    "a": look_at([-1.0, 1.5, -3.0], [1.0, 1.0, 0.0]),
    "b": look_at([1.0, 1.8, 3.5], [1.0, 1.0, 0.0]),
    "c": look_at([4.5, 1.5, -1.5], [1.0, 1.0, 0.0]),
}
#: Where each sensor sees the person (s): a and c share only the straight line.
WINDOWS = {"a": (0.0, 8.4), "b": (0.0, 14.0), "c": (6.0, 14.0)}
OFFSETS = {"a": 0, "b": 1_500_000_000, "c": -2_000_000_000}


def short_overlap_rig() -> Recording:
    wt, wn = path()
    streams = {}
    for k, (sid, pose) in enumerate(POSES.items()):
        lo, hi = WINDOWS[sid]
        sel = (wt >= lo * SECOND) & (wt <= hi * SECOND)
        streams[sid] = stream(
            sid, pose, wt[sel], wn[sel], offset_ns=OFFSETS[sid], noise_m=0.005, seed=k,
            phase_ns=k * 7_000_000,
        )  # fmt: skip
    return Recording(sensors=tuple(SensorInfo(s) for s in POSES), streams=streams)


def test_a_short_straight_overlap_is_refused_and_the_chain_goes_through_good_pairs(
    tmp_path: Path,
) -> None:
    reg = register(short_overlap_rig(), RegistrationConfig(clock=ClockMode.estimate))
    refused = {frozenset((r.sensor_a, r.sensor_b)): r.reason for r in reg.refused}
    assert set(refused) == {frozenset("ac")}
    assert "does not determine the clock offset" in refused[frozenset("ac")]
    # The registration result says which pair was refused and why, in the file too.
    doc = reg.extrinsics.method["refused_pairs"]
    assert [(d["sensor_a"], d["sensor_b"]) for d in doc] == [("a", "c")]
    assert doc[0]["reason"] == refused[frozenset("ac")]
    failed = [p for p in reg.extrinsics.pairs if p.get("refused")]
    assert [(p["sensor_a"], p["sensor_b"]) for p in failed] == [("a", "c")]
    # The refusal carries a code the rig page words in the user's language.
    from web.i18n.catalog import speaking
    from web.rig.service_words import PAIR_FAILURES, pair_failure_words

    assert failed[0]["failed_code"] in PAIR_FAILURES, failed[0]
    with speaking("de"):
        german = pair_failure_words(failed[0])
    assert german.startswith("die Überlappung bestimmt den Zeitversatz nicht"), german
    with speaking("en"):
        assert pair_failure_words(failed[0]) == failed[0]["failed"]
    save_extrinsics(tmp_path / "x.json", reg.extrinsics)
    assert load_extrinsics(tmp_path / "x.json").method["refused_pairs"] == doc
    assert reg.chains["c"].path == ("c", "b", "a")
    cam_to_world = reg.extrinsics.cam_to_world()
    for sid in "bc":
        est = invert(cam_to_world["a"]) @ cam_to_world[sid]
        true = invert(POSES["a"]) @ POSES[sid]
        assert np.linalg.norm(est[:3, 3] - true[:3, 3]) < 0.03, sid
    # The kept pairs carry their offset's figures; c's clock is composed through b.
    assert reg.extrinsics.sensors["c"].clock is not None
    assert abs(reg.extrinsics.sensors["c"].clock.offset_ns - OFFSETS["c"]) < 20_000_000


def test_without_the_good_pairs_the_sensor_is_named_or_left_out() -> None:
    rec = short_overlap_rig()
    only_ac = Recording(
        sensors=tuple(s for s in rec.sensors if s.sensor_id != "b"),
        streams={k: v for k, v in rec.streams.items() if k != "b"},
    )
    with pytest.raises(ErgotrackError, match="does not determine the clock offset"):
        register(only_ac, RegistrationConfig(clock=ClockMode.estimate))
    part = register(only_ac, RegistrationConfig(clock=ClockMode.estimate, partial=True))
    assert set(part.extrinsics.sensors) == {"a"}
    assert "does not determine the clock offset" in part.extrinsics.method["unlinked"]["c"]


@dataclass(frozen=True)
class NeckNoise:
    """A neck's errors as the simulator draws them (:mod:`tracking.sim.noise`), at levels up to
    several times its defaults: white per axis (Gaussian or Student t with 3 degrees of
    freedom), a slowly varying part (second-order low-pass, 0.6 s), glitches (2 frames, up to
    60 mm per axis) and, when ``view_bias`` is not 0, a bias along a fixed direction of the
    camera of ``view_bias * (8 + 22 |sin phi|)`` mm, ``phi`` between the walking direction and
    the line of sight (the ``view-bias`` model; it changes as the person turns)."""

    white_mm: float
    heavy: bool
    smooth_mm: float
    glitch_rate: float
    view_bias: float

    def draw(
        self, rng: np.random.Generator, world: np.ndarray, cam_to_world: np.ndarray
    ) -> np.ndarray:
        n = len(world)
        if self.heavy:
            e = rng.standard_t(3, (n, 3)) * self.white_mm / 1000 / np.sqrt(3.0)
        else:
            e = rng.normal(0, self.white_mm / 1000, (n, 3))
        a = np.exp(-1 / (0.6 * 30))
        x = rng.normal(size=(n + 200, 3))
        smooth = lfilter([1 - a], [1, -a], lfilter([1 - a], [1, -a], x, axis=0), axis=0)[200:]
        e += smooth / smooth.std() * self.smooth_mm / 1000
        for i in np.flatnonzero(rng.random(n) < self.glitch_rate):
            e[i : i + 2] += rng.uniform(-0.06, 0.06, 3)
        if self.view_bias:
            walk_dir = np.gradient(world, axis=0)
            sight = world - cam_to_world[:3, 3]
            cos = np.sum(walk_dir * sight, axis=1) / (
                np.linalg.norm(walk_dir, axis=1) * np.linalg.norm(sight, axis=1) + 1e-12
            )
            size = self.view_bias * (8 + 22 * np.sqrt(np.clip(1 - cos**2, 0, 1))) / 1000
            direction = rng.normal(size=3)
            e += size[:, None] * direction / np.linalg.norm(direction)
        return e


def track(
    sid: str, world: Callable[[np.ndarray], np.ndarray], t_ns: np.ndarray,
    cam_to_world: np.ndarray, noise: NeckNoise, rng: np.random.Generator,
) -> NeckTrack:  # fmt: skip
    """A sensor's neck track of the world path at the instants ``t_ns`` (30 Hz)."""
    w = world(t_ns / 1e9)
    pos = np.full((len(t_ns), N_JOINTS, 3), np.nan)
    pos[:, Joint.Neck] = apply(invert(cam_to_world), w) + noise.draw(rng, w, cam_to_world)
    states = np.zeros((len(t_ns), N_JOINTS), np.uint8)
    states[:, Joint.Neck] = TrackingState.Tracked
    orientations = np.full((len(t_ns), N_JOINTS, 4), np.nan)
    return NeckTrack(sid, JointSeries(t_ns.astype(np.int64), pos, states, orientations), None)


noises = st.builds(
    NeckNoise,
    white_mm=st.floats(0.5, 15.0),
    heavy=st.booleans(),
    smooth_mm=st.floats(0.0, 3.0),
    glitch_rate=st.sampled_from([0.0, 0.004, 0.01]),
    view_bias=st.one_of(st.just(0.0), st.floats(0.0, 1.5)),
)


# Every walking pace and the simulator's kinds of error at up to several times its levels, the
# views sampled at different instants (b interpolated at a's, as the pipeline pairs them).
@settings(max_examples=100, deadline=None)
@given(
    speed=st.floats(0.3, 1.5),
    heading=st.floats(-np.pi, np.pi),
    noise=noises,
    phase_ns=st.one_of(st.just(0), st.integers(0, 33_333_332)),
    seed=st.integers(0, 2**32 - 1),
)
def test_the_offset_of_a_straight_walk_or_a_circle_is_not_determined_and_of_an_eight_is(
    speed: float, heading: float, noise: NeckNoise, phase_ns: int, seed: int
) -> None:
    rng = np.random.default_rng(seed)
    b_to_a = as_transform(np.eye(3), np.array([0.3, 0.0, 2.0]))
    t_a = np.arange(0, 3 * SECOND, 33_333_333)
    t_b = np.arange(-100_000_000 + phase_ns, 3 * SECOND + 100_000_000, 33_333_333)
    d = np.array([np.sin(heading), 0.0, np.cos(heading)])

    def straight(t: np.ndarray) -> np.ndarray:
        return np.array([0.0, 1.5, 0.0]) + speed * t[:, None] * d

    def circle(t: np.ndarray) -> np.ndarray:
        th = speed * t / 0.8 + heading
        return np.stack([0.8 * np.sin(th), np.full_like(t, 1.5), 0.8 * np.cos(th)], axis=1)

    def eight(t: np.ndarray) -> np.ndarray:
        u = 2 * np.pi * t / 3.0 + heading  # the whole eight in the 3 s, its size by the pace
        size = 0.6 * speed
        return np.stack([size * np.sin(u), np.full_like(t, 1.5), size * np.sin(2 * u)], axis=1)

    def uncertainty(world: Callable[[np.ndarray], np.ndarray]) -> OffsetUncertainty:
        a = track("a", world, t_a, np.eye(4), noise, rng)
        b = track("b", world, t_b, b_to_a, noise, rng)
        u = offset_uncertainty(pair(a, b), b_to_a)
        assert u is not None
        return u

    # Along a straight line at constant pace a time shift is a translation, along a circle a
    # turn about its centre: whatever the noise lends the offset, it is not determined (the
    # pair is refused). Noise alone lends it nothing; biases that change as the person turns,
    # when the two views' happen to point the same way, bend both views' paths alike and lend
    # it a little, never enough.
    for world in (straight, circle):
        u = uncertainty(world)
        assert not u.determined(60e6), (world.__name__, u)
        if not noise.view_bias:
            assert not np.isfinite(u.sd_ns), (world.__name__, u)
    # A figure of eight, whose curvature changes sign, informs it beyond its noise; it
    # determines it within the use limit unless the views' biases change as the person turns
    # (a small eight at a slow pace under such biases may be warned or refused).
    u = uncertainty(eight)
    assert np.isfinite(u.sd_ns), u
    if not noise.view_bias:
        assert u.determined(60e6) and u.usable, u


def test_a_rival_optimum_that_fits_as_well_is_named() -> None:
    best = ScoredOffset(0, 0.020, 0.002, 90)
    same_optimum = ScoredOffset(50_000_000, 0.020, 0.002, 90)
    worse = ScoredOffset(3 * 1_000_000_000, 0.040, 0.030, 90)
    assert rival(best, [best, same_optimum, worse], 120e6) is None
    close = ScoredOffset(-2 * 1_000_000_000, 0.022, 0.002, 80)
    why = rival(best, [best, worse, close], 120e6)
    assert why is not None and "-2.00 s" in why


def test_loops_refuse_the_pair_that_no_closed_loop_confirms() -> None:
    offsets = {"a": 0, "b": 400_000_000, "c": -1_300_000_000, "d": 2_000_000_000}

    def edge(u: str, v: str, error_ns: int = 0) -> ClockEdge:
        return ClockEdge(u, v, offsets[v] - offsets[u] + error_ns, 3e6)

    good = [edge("a", "b"), edge("b", "c"), edge("a", "c", 4_000_000), edge("b", "d"),
            edge("c", "d")]  # fmt: skip
    assert loop_refusals(good) == {}
    bad = edge("a", "d", 6 * 1_000_000_000)
    refused = loop_refusals([*good, bad])
    assert set(refused) == {frozenset("ad")}
    assert "a-b-d" in refused[frozenset("ad")]
    # A loop that does not close and no other loop: none of its pairs is confirmed.
    lone = [edge("a", "b"), edge("b", "c"), edge("a", "c", 900_000_000)]
    assert set(loop_refusals(lone)) == {frozenset("ab"), frozenset("bc"), frozenset("ac")}


@settings(max_examples=50, deadline=None)
@given(
    vertex=st.floats(-40.0, 40.0),
    curvature=st.floats(0.01, 100.0),
    floor=st.floats(0.0, 10.0),
)
def test_grid_minimum_finds_a_parabolas_vertex_between_grid_points(
    vertex: float, curvature: float, floor: float
) -> None:
    grid = np.arange(-60.0, 60.0 + 1e-9, 5.0)
    costs = curvature * (grid - vertex) ** 2 + floor
    best = grid_minimum(grid, costs)
    assert best is not None and abs(best - vertex) < 1e-6 * (1 + abs(vertex))
    assert grid_minimum(grid, np.full_like(grid, np.inf)) is None
