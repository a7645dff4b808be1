"""Offline fusion of a whole recording as arrays: every instant at once, not tick by tick.

The live engine (:mod:`~tracking.fusion.engine`) fuses one instant at a time, so its cost is
the number of numpy calls per tick. Here each stage works on whole blocks
(instants x sensors x persons x joints) and its cost is arithmetic:

1. every sensor's bodies are cleaned (:func:`~tracking.fusion.ingest.clean_bodies`) and moved
   into the world frame, all frames at once;
2. cut into tracklets (one tracking id over consecutive frames) and the tracklets joined into
   persons (:mod:`~tracking.fusion.tracklets`: offline, on each tracklet's whole life);
3. front/rear: one decision per *run* of a tracklet (cut where its labelled left-right axis
   turns by more than 90 deg between frames: a mirroring SDK exchanges its labels only where
   the person passes a side view), from the run's summed scores
   (:func:`~tracking.fusion.facing.rear_score`, the live cues) with the person's left-right
   axis as the prior, that axis voted by all the person's views around the instant (each
   view's labelled axis signed by its run's mean score without prior, summed over
   :data:`FACING_WINDOW_S`); a view without a left-right axis keeps its tracklet's
   neighbouring decision; a tracklet that never has one (shoulders and hips
   hidden) is a rear view where the person's forward direction, voted nearest in time,
   points away from its camera; rear views un-mirrored;
4. every tracklet interpolated to the fusion instants
   (:func:`~tracking.fusion.align.interpolate_bodies`, the live buffer's rule: both
   neighbouring frames must hold the body, no gap over ``max_gap_ns``);
5. weighed (:func:`~tracking.fusion.baselines.weigh`; occlusion from the same instant's
   torsos combined without it, at the instants with two persons or more) and combined
   (:func:`~tracking.fusion.combine.combine`), in blocks of ``block_ticks`` instants (10 s by
   default): every step is per instant, so the blocks change nothing but the memory, and
   blocks that stay in the processor's cache cost about half the CPU time of one 60 s block
   (its arrays of sensors x instants x persons x joints are fresh pages each time).

The result, :class:`Measurements`, is what the smoother (:mod:`~tracking.fusion.smoother`)
and the kinematic body (:mod:`~tracking.fusion.kinematic`) take.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from tracking import lastaxis
from tracking.body import MIRROR, N_JOINTS, Joint, TrackingState
from tracking.conventions import KINECT2_PERIOD_NS, NS_PER_S
from tracking.fusion.align import interpolate_bodies, repair_clock_jumps
from tracking.fusion.associate import body_centres
from tracking.fusion.baselines import weigh
from tracking.fusion.combine import combine, quaternion_left_matrix
from tracking.fusion.engine import FusionConfig, check_pose
from tracking.fusion.facing import lateral_axis, rear_score, user_rotation
from tracking.fusion.filter import bone_lengths
from tracking.fusion.ingest import clean_bodies
from tracking.fusion.issues import IssueLog
from tracking.fusion.tracklets import Tracklets, associate_tracklets
from tracking.fusion.weights import Views, body_lateral_angle, neck_distance
from tracking.recording import Recording
from tracking.sync import ClockModel

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

_NOT_TRACKED: Final = int(TrackingState.NotTracked)
_TRACKED: Final = int(TrackingState.Tracked)
_TORSO: Final = [int(Joint.SpineBase), int(Joint.Neck)]
#: A body centre moving further between two frames is another body under the same id.
JUMP_M: Final = 0.5
#: Instants of the left-right vote around each body (s, both sides).
FACING_WINDOW_S: Final = 0.25


@dataclass(frozen=True)
class Measurements:
    """The combined views of every person at every instant.

    ``t_ns`` (T,) instants (reference clock); ``person_id`` (P,); ``present`` (T, P) some view
    has the person; ``positions`` (T, P, 25, 3) weighted means (m, NaN where no view has the
    joint); ``weight`` (T, P, 25) the summed view weights (the information of the mean: its
    noise variance goes as ``1 / weight``); ``confidence`` / ``states`` (T, P, 25) and
    ``orientations`` (T, P, 25, 4) as :func:`~tracking.fusion.combine.combine` gives them;
    ``sensor_ids`` (S,); ``views`` (S, T, P, 25, 3) the un-mirrored world-frame views when
    asked for (benchmark oracles), else ``None``.
    """

    t_ns: IntArray
    person_id: IntArray
    present: npt.NDArray[np.bool_]
    positions: FloatArray
    weight: FloatArray
    confidence: FloatArray
    states: npt.NDArray[np.uint8]
    orientations: FloatArray
    sensor_ids: tuple[str, ...]
    views: FloatArray | None = None


@dataclass
class _Rows:
    """All bodies of all sensors, one row each (cleaned, world frame)."""

    sensor: IntArray
    t_ns: IntArray
    frame: IntArray  # frame index within the sensor's time-sorted frames
    tid: npt.NDArray[np.uint64]
    cam: FloatArray
    world: FloatArray
    states: npt.NDArray[np.uint8]
    ori: FloatArray
    conf: FloatArray
    tracklet: IntArray


def _rows(
    recording: Recording,
    sensor_ids: tuple[str, ...],
    rot: FloatArray,
    trans: FloatArray,
    qmat_t: FloatArray,
    clocks: list[ClockModel],
    latency_ns: int,
    issues: IssueLog,
) -> _Rows:
    parts: list[dict[str, npt.NDArray[np.generic]]] = []
    for s, sid in enumerate(sensor_ids):
        st = recording.streams[sid]
        fixed, jumps = repair_clock_jumps(st.timestamp_ns, st.frame_number)
        for j in jumps:
            issues.report(
                "clock_jump",
                sid,
                int(st.timestamp_ns[j.index]),
                f"the clock jumped {j.jump_ns / 1e6:+.1f} ms against the frame counter; "
                "later timestamps are corrected by that much",
            )
        t_frame = clocks[s].to_reference(fixed) - latency_ns
        order = np.argsort(t_frame, kind="stable")
        rank = np.empty_like(order)
        rank[order] = np.arange(order.size)
        if st.n_bodies == 0:
            continue
        conf_in = np.full(st.states.shape, np.nan) if st.confidence is None else st.confidence
        cl = clean_bodies(
            st.positions.astype(np.float64),
            st.states,
            st.orientations.astype(np.float64),
            np.asarray(conf_in, dtype=np.float64),
        )
        for kind, flags, text in (
            (
                "bad_values",
                cl.bad,
                "joints marked tracked without a finite position, or states "
                "out of range: those joints count as NotTracked",
            ),
            ("empty_body", cl.empty, "a body with every joint NotTracked is ignored"),
        ):
            for f in np.unique(st.body_frame[flags]).tolist():
                issues.report(kind, sid, int(st.timestamp_ns[f]), text)
        keep = ~cl.empty
        frame = rank[st.body_frame[keep]]
        cam = cl.positions[keep]
        parts.append(
            {
                "sensor": np.full(frame.shape[0], s, dtype=np.int64),
                "t_ns": t_frame[st.body_frame[keep]],
                "frame": frame,
                "tid": st.tracking_id[keep],
                "cam": cam,
                "world": np.matmul(cam, rot[s].T) + trans[s],
                "states": cl.states[keep],
                "ori": np.matmul(cl.orientations[keep], qmat_t[s]),
                "conf": cl.confidence[keep],
            }
        )
    if not parts:
        z = np.zeros(0, dtype=np.int64)
        return _Rows(
            z, z, z, np.zeros(0, np.uint64), np.zeros((0, N_JOINTS, 3)),
            np.zeros((0, N_JOINTS, 3)), np.zeros((0, N_JOINTS), np.uint8),
            np.zeros((0, N_JOINTS, 4)), np.zeros((0, N_JOINTS)), z,
        )  # fmt: skip
    cols = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    # Rows sorted by (sensor, tracking id, time): a tracklet is a run of consecutive frames.
    order = np.lexsort((cols["frame"], cols["tid"], cols["sensor"]))
    cols = {k: v[order] for k, v in cols.items()}
    twice = np.zeros(order.size, dtype=bool)
    twice[1:] = (
        (cols["sensor"][1:] == cols["sensor"][:-1])
        & (cols["tid"][1:] == cols["tid"][:-1])
        & (cols["frame"][1:] == cols["frame"][:-1])
    )
    if twice.any():
        for s, t in sorted(
            {
                (int(a), int(b))
                for a, b in zip(cols["sensor"][twice], cols["t_ns"][twice], strict=True)
            }
        ):
            issues.report(
                "too_many_bodies", sensor_ids[s], t,
                "duplicated tracking ids in one frame: extra ones ignored",
            )  # fmt: skip
        cols = {k: v[~twice] for k, v in cols.items()}
        order = order[~twice]
    centre = body_centres(np.asarray(cols["world"], dtype=np.float64))
    new = np.ones(order.size, dtype=bool)
    new[1:] = (
        (cols["sensor"][1:] != cols["sensor"][:-1])
        | (cols["tid"][1:] != cols["tid"][:-1])
        | (cols["frame"][1:] != cols["frame"][:-1] + 1)
        | ~(lastaxis.norm(centre[1:] - centre[:-1]) < JUMP_M)
    )
    return _Rows(tracklet=np.cumsum(new) - 1, **cols)  # type: ignore[arg-type]


def _samples(
    rows: _Rows, t0: int, period_ns: int, n_ticks: int, max_gap_ns: int
) -> tuple[IntArray, IntArray, IntArray, FloatArray]:
    """Every (tracklet, instant) the tracklet covers: ``(tick, row0, row1, u)``, the body at
    the instant being between rows ``row0`` and ``row1`` at fraction ``u`` (``row0 == row1``
    when the instant is a frame's own)."""
    if rows.tracklet.size == 0:
        z = np.zeros(0, dtype=np.int64)
        return z, z, z, np.zeros(0)
    k_n = int(rows.tracklet[-1]) + 1
    start = np.searchsorted(rows.tracklet, np.arange(k_n))
    end = np.append(start[1:], rows.tracklet.size) - 1
    rel = rows.t_ns - t0
    first = np.clip(-(-rel[start] // period_ns), 0, n_ticks)
    last = np.clip(rel[end] // period_ns, -1, n_ticks - 1)
    n = np.maximum(last - first + 1, 0)
    k = np.repeat(np.arange(k_n), n)
    offs = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    tick = np.repeat(first, n) + offs
    span = int(rel.max()) + 2
    key_rows = rows.tracklet * span + rel + 1
    key_ticks = k * span + tick * period_ns + 1
    i = np.searchsorted(key_rows, key_ticks, side="right") - 1
    t_i = rel[i]
    exact = t_i == tick * period_ns
    j = np.minimum(i + 1, rows.tracklet.size - 1)
    pair = (
        (rows.tracklet[j] == k)
        & (rows.frame[j] == rows.frame[i] + 1)
        & (rel[j] - t_i <= max_gap_ns)
    )
    ok = exact | pair
    j = np.where(exact, i, j)
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(exact, 0.0, (tick * period_ns - t_i) / np.maximum(rel[j] - t_i, 1))
    return tick[ok], i[ok], j[ok], u[ok]


def _tracklets(rows: _Rows, tick: IntArray, r0: IntArray, r1: IntArray, u: FloatArray) -> Tracklets:
    k_all = rows.tracklet[r0]
    c0, c1 = body_centres(rows.world[r0]), body_centres(rows.world[r1])
    centre = c0 + u[:, None] * (c1 - c0)
    k_n = int(rows.tracklet[-1]) + 1 if rows.tracklet.size else 0
    sensor = np.zeros(k_n, dtype=np.int64)
    sensor[rows.tracklet] = rows.sensor
    first = np.full(k_n, 0, dtype=np.int64)
    last = np.full(k_n, -1, dtype=np.int64)
    bounds = np.searchsorted(k_all, np.arange(k_n + 1))  # samples are sorted by tracklet
    cen: list[FloatArray] = []
    for k in range(k_n):
        lo, hi = bounds[k], bounds[k + 1]
        if hi <= lo:
            cen.append(np.zeros((0, 3)))
            continue
        a, b = int(tick[lo]), int(tick[hi - 1])
        out = np.full((b - a + 1, 3), np.nan)
        out[tick[lo:hi] - a] = centre[lo:hi]
        first[k], last[k] = a, b
        cen.append(out)
    # Each tracklet's bone lengths: the median over its frames with both joints Tracked.
    length = bone_lengths(np.where((rows.states == _TRACKED)[..., None], rows.world, np.nan))
    row_bounds = np.searchsorted(rows.tracklet, np.arange(k_n + 1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN bones
        looks = [
            np.nanmedian(length[row_bounds[k] : row_bounds[k + 1]], axis=0) for k in range(k_n)
        ]
    return Tracklets(sensor, first, last, cen, looks)


def _fill_along(
    values: npt.NDArray[np.bool_], known: npt.NDArray[np.bool_], group: IntArray
) -> npt.NDArray[np.bool_]:
    """``values`` where ``known``, else the nearest earlier known value of the same
    ``group`` (rows sorted by group and time), else the nearest later one, else False."""
    n = values.shape[0]
    idx = np.arange(n)
    prev = np.maximum.accumulate(np.where(known, idx, -1))
    nxt = np.minimum.accumulate(np.where(known, idx, n)[::-1])[::-1]
    prev_ok = (prev >= 0) & (group[np.maximum(prev, 0)] == group)
    next_ok = (nxt < n) & (group[np.minimum(nxt, n - 1)] == group)
    fill = np.where(
        prev_ok,
        values[np.maximum(prev, 0)],
        np.where(next_ok, values[np.minimum(nxt, n - 1)], False),
    )
    return np.asarray(np.where(known, values, fill))


def _facing(
    rows: _Rows,
    owner_of_row: IntArray,
    camera: FloatArray,
    t0: int,
    period_ns: int,
    n_ticks: int,
    n_persons: int,
    config: FusionConfig,
) -> npt.NDArray[np.bool_]:
    """``(n,)`` the rear decision of every row (module docstring, step 3)."""
    fc = config.facing
    lat = lateral_axis(rows.world)
    cams = camera[rows.sensor]
    tick = np.clip(np.rint((rows.t_ns - t0) / period_ns).astype(np.int64), 0, n_ticks - 1)
    mine = owner_of_row >= 0
    # The person's velocity from its views' centres (one sample per instant and person).
    centre = body_centres(rows.world)
    cen_sum = np.zeros((n_persons, n_ticks, 3))
    cen_n = np.zeros((n_persons, n_ticks))
    good = mine & lastaxis.all_finite(centre)
    np.add.at(cen_sum, (owner_of_row[good], tick[good]), centre[good])
    np.add.at(cen_n, (owner_of_row[good], tick[good]), 1.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        track = cen_sum / cen_n[..., None]
    lag = max(round(0.1 * NS_PER_S / period_ns), 1)
    vel = np.full_like(track, np.nan)
    vel[:, lag:-lag] = (track[:, 2 * lag :] - track[:, : -2 * lag]) / (
        2 * lag * period_ns / NS_PER_S
    )
    row_vel = np.where(mine[:, None], vel[np.maximum(owner_of_row, 0), tick], np.nan)
    own = rear_score(rows.world, rows.states, cams, None, row_vel, fc, lateral=lat)
    known = lastaxis.all_finite(lat)
    # One decision per run of a tracklet whose labelled axis turns smoothly: a mirroring SDK
    # flips its labels only where the person passes a side view, and then the labelled axis
    # jumps; a decision that flipped without such a jump would turn the person by 180 deg
    # within a frame. Each row's evidence is its run's mean.
    run = _label_runs(lat, known, rows.tracklet)
    n_runs = int(run[-1]) + 1 if run.size else 0
    count = np.maximum(np.bincount(run, weights=known, minlength=n_runs), 1.0)
    run_own = (np.bincount(run, weights=np.where(known, own, 0.0), minlength=n_runs) / count)[run]
    # The person's left-right axis: every view votes its labelled axis, signed by its run's
    # front/rear evidence, summed over the window around the instant.
    vote = np.where(known[:, None], lat * run_own[:, None], 0.0)
    votes = np.zeros((n_persons, n_ticks + 1, 3))
    np.add.at(votes, (owner_of_row[mine], tick[mine] + 1), vote[mine])
    cum = np.cumsum(votes, axis=1)
    w = max(round(FACING_WINDOW_S * NS_PER_S / period_ns), 1)
    hi = np.minimum(np.arange(n_ticks) + w + 1, n_ticks)
    lo = np.maximum(np.arange(n_ticks) - w, 0)
    axis = cum[:, hi] - cum[:, lo]
    axis[..., 1] = 0.0
    n = np.linalg.norm(axis, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        axis = np.where(n > 1e-9, axis / n, np.nan)
    prior = np.where(mine[:, None], axis[np.maximum(owner_of_row, 0), tick], np.nan)
    score = rear_score(rows.world, rows.states, cams, prior, row_vel, fc, lateral=lat)
    total = np.bincount(run, weights=np.where(known, score, 0.0), minlength=n_runs)
    rear = total[run] < 0
    rear = _fill_along(rear, _any_along(known, run), rows.tracklet)
    # A tracklet that never shows a left-right axis (shoulders and hips not tracked: a body
    # half hidden behind the car) has no labels of its own to judge. Its camera sees the
    # person's back when the person's forward direction, the axis voted nearest in time by
    # any of the person's views, points away from it.
    blind = ~_any_along(known, rows.tracklet) & mine
    if blind.any():
        near = _nearest_in_time(axis)[owner_of_row[blind], tick[blind]]
        with np.errstate(invalid="ignore"):
            where = np.nanmean(rows.world[blind], axis=1)
        to_cam = cams[blind] - where
        facing = _left_to_forward_xz(near)
        along = facing[:, 0] * to_cam[:, 0] + facing[:, 2] * to_cam[:, 2]
        rear[blind] = np.where(np.isfinite(along), along < 0, rear[blind])
    return rear


def _label_runs(lat: FloatArray, known: npt.NDArray[np.bool_], tracklet: IntArray) -> IntArray:
    """``(n,)`` run ids of rows sorted by tracklet and time: a new run at every tracklet's
    start and wherever the labelled left-right axis ``lat`` (n, 3) turns by more than 90 deg
    from the tracklet's previous row that has one (rows without an axis stay in the run)."""
    n = tracklet.shape[0]
    if n == 0:
        return np.zeros(0, dtype=np.int64)
    idx = np.arange(n)
    prev = np.maximum.accumulate(np.where(known, idx, -1))
    # The previous row with an axis, strictly before each row, within the same tracklet.
    before = np.r_[-1, prev[:-1]]
    same = (before >= 0) & (tracklet[np.maximum(before, 0)] == tracklet)
    b = np.maximum(before, 0)
    with np.errstate(invalid="ignore"):
        flip = (lat[:, 0] * lat[b, 0] + lat[:, 2] * lat[b, 2]) < 0
    turn = known & same & flip
    start = np.r_[True, tracklet[1:] != tracklet[:-1]]
    return np.asarray(np.cumsum(start | turn) - 1)


def _any_along(flags: npt.NDArray[np.bool_], group: IntArray) -> npt.NDArray[np.bool_]:
    """``(n,)`` whether any row of the same ``group`` (rows sorted by group) is flagged."""
    if flags.size == 0:
        return flags
    starts = np.flatnonzero(np.r_[True, group[1:] != group[:-1]])
    per = np.logical_or.reduceat(flags, starts)
    return np.asarray(np.repeat(per, np.diff(np.r_[starts, flags.size])))


def _nearest_in_time(axis: FloatArray) -> FloatArray:
    """``(P, T, 3)`` each instant's value of ``axis`` (P, T, 3), or where it is NaN the value
    at the nearest instant that has one (the earlier on a tie; NaN if none)."""
    p_n, t_n = axis.shape[:2]
    if t_n == 0:
        return axis
    known = lastaxis.all_finite(axis)
    idx = np.arange(t_n)
    prev = np.maximum.accumulate(np.where(known, idx, -1), axis=1)
    nxt = np.minimum.accumulate(np.where(known, idx, t_n)[:, ::-1], axis=1)[:, ::-1]
    d_prev = np.where(prev >= 0, idx - prev, t_n + 1)
    d_next = np.where(nxt < t_n, nxt - idx, t_n + 1)
    pick = np.where(d_prev <= d_next, prev, nxt)
    ok = np.minimum(d_prev, d_next) <= t_n
    out = axis[np.arange(p_n)[:, None], np.clip(pick, 0, t_n - 1)]
    return np.asarray(np.where(ok[..., None], out, np.nan))


def _left_to_forward_xz(lat: FloatArray) -> FloatArray:
    """``left x up`` of horizontal ``(..., 3)`` axes (``+y`` up): ``(-z, 0, x)``."""
    return np.stack([-lat[..., 2], np.zeros(lat.shape[:-1]), lat[..., 0]], axis=-1)


def measure(
    recording: Recording,
    cam_to_world: Mapping[str, npt.ArrayLike],
    clocks: Mapping[str, ClockModel] | None = None,
    config: FusionConfig | None = None,
    *,
    period_ns: int = KINECT2_PERIOD_NS,
    issues: IssueLog | None = None,
    keep_views: bool = False,
    block_ticks: int = 300,
) -> Measurements:
    """The combined views of ``recording`` every ``period_ns`` over its time span (reference
    clock; the instants of :func:`~tracking.fusion.offline.fuse_frames`). Sensors without a
    pose are left out (the caller reports them). See the module docstring."""
    cfg = config or FusionConfig()
    log = issues if issues is not None else IssueLog()
    sensor_ids = tuple(s for s in cam_to_world if s in recording.streams)
    poses = np.stack([check_pose(s, cam_to_world[s]) for s in sensor_ids])
    rot, trans = poses[:, :3, :3], poses[:, :3, 3]
    qmat_t = quaternion_left_matrix(Rotation.from_matrix(rot).as_quat()).transpose(0, 2, 1)
    clk = [(clocks or {}).get(s, ClockModel()) for s in sensor_ids]
    latency = cfg.align.latency_ns
    t_frames = [
        c.to_reference(repair_clock_jumps(recording.streams[s].timestamp_ns,
                                          recording.streams[s].frame_number)[0]) - latency
        for s, c in zip(sensor_ids, clk, strict=True)
    ]  # fmt: skip
    t_all = np.concatenate(t_frames) if t_frames else np.zeros(0, dtype=np.int64)
    s_n = len(sensor_ids)
    if t_all.size == 0:
        return _empty(sensor_ids)
    t0 = int(t_all.min())
    n_ticks = int((int(t_all.max()) - t0) // period_ns) + 1
    t_ns = t0 + np.arange(n_ticks, dtype=np.int64) * period_ns
    rows = _rows(recording, sensor_ids, rot, trans, qmat_t, clk, latency, log)
    tick, r0, r1, u = _samples(rows, t0, period_ns, n_ticks, cfg.align.max_gap_ns)
    if tick.size == 0:
        return _empty(sensor_ids, t_ns)
    tl = _tracklets(rows, tick, r0, r1, u)
    owner = associate_tracklets(tl, n_ticks, period_ns, cfg.association)
    p_n = int(owner.max()) + 1 if owner.size else 0
    owner_of_row = owner[rows.tracklet]
    rear = _facing(rows, owner_of_row, trans, t0, period_ns, n_ticks, p_n, cfg)
    if rear.any():
        for name in ("cam", "world", "states", "ori", "conf"):
            col = getattr(rows, name)
            col[rear] = col[rear][:, MIRROR]
    person = owner_of_row[r0]
    use = person >= 0
    tick, r0, r1, u, person = tick[use], r0[use], r1[use], u[use], person[use]
    sensor = rows.sensor[r0]
    out_pos = np.full((n_ticks, p_n, N_JOINTS, 3), np.nan)
    out_w = np.zeros((n_ticks, p_n, N_JOINTS))
    out_c = np.zeros((n_ticks, p_n, N_JOINTS))
    out_s = np.zeros((n_ticks, p_n, N_JOINTS), dtype=np.uint8)
    out_o = np.full((n_ticks, p_n, N_JOINTS, 4), np.nan)
    present = np.zeros((n_ticks, p_n), dtype=bool)
    views_out = np.full((s_n, n_ticks, p_n, N_JOINTS, 3), np.nan) if keep_views else None
    order = np.argsort(tick, kind="stable")
    tick, r0, r1, person, sensor = (x[order] for x in (tick, r0, r1, person, sensor))
    u = u[order]
    bounds = np.searchsorted(tick, np.arange(0, n_ticks + block_ticks, block_ticks))
    for b in range(bounds.size - 1):
        lo, hi = bounds[b], bounds[b + 1]
        if hi <= lo:
            continue
        a = b * block_ticks
        t_n = min(block_ticks, n_ticks - a)
        sl = slice(lo, hi)
        pos_c, st_c, ori_c, conf_c = interpolate_bodies(
            (rows.cam[r0[sl]], rows.states[r0[sl]], rows.ori[r0[sl]], rows.conf[r0[sl]]),
            (rows.cam[r1[sl]], rows.states[r1[sl]], rows.ori[r1[sl]], rows.conf[r1[sl]]),
            u[sl],
        )
        w0, w1 = rows.world[r0[sl]], rows.world[r1[sl]]
        pos_w = w0 + u[sl][:, None, None] * (w1 - w0)
        pos_w[~lastaxis.all_finite(pos_c)] = np.nan
        idx = (sensor[sl], tick[sl] - a, person[sl])
        shape = (s_n, t_n, p_n, N_JOINTS)
        cam = np.full((*shape, 3), np.nan)
        world = np.full((*shape, 3), np.nan)
        states = np.zeros(shape, dtype=np.uint8)
        conf = np.zeros(shape)
        ori = np.full((*shape, 4), np.nan)
        rear_v = np.zeros(shape[:3], dtype=bool)
        have = np.zeros(shape[:3], dtype=bool)
        cam[idx], world[idx], states[idx], conf[idx], ori[idx] = pos_c, pos_w, st_c, conf_c, ori_c
        rear_v[idx] = rear[r0[sl]] | rear[r1[sl]]
        have[idx] = (st_c != _NOT_TRACKED).any(axis=-1)
        views = Views(
            present=have,
            world=world,
            cam=cam,
            states=states,
            confidence=conf,
            orientations=ori,
            rear=rear_v & have,
            d=neck_distance(cam),
            phi=user_rotation(world, trans[:, None, None, :]),
            alpha=body_lateral_angle(cam),
            camera=trans,
        )
        crowd = have.sum(axis=2).max(axis=0) > 1  # (t_n,) instants with two persons or more
        if cfg.method == "ours" and crowd.any():
            # Occlusion needs the other persons' torsos: here the same instant's, from the
            # weights without occlusion; computed only where two persons are seen at once.
            w = weigh(cfg.method, views, None, cfg.weights)
            sub = _at(views, crowd)
            torsos = combine(sub.world, sub.orientations, sub.states, w[:, crowd]).positions
            w_sub = weigh(cfg.method, sub, torsos[..., _TORSO, :], cfg.weights)
            w[:, crowd] = w_sub
        else:
            w = weigh(cfg.method, views, None, cfg.weights)
        fused = combine(world, ori, states, w)
        blk = slice(a, a + t_n)
        out_pos[blk] = fused.positions
        out_w[blk] = np.where(fused.contributors, w, 0.0).sum(axis=0)
        out_c[blk] = fused.confidence
        out_s[blk] = fused.states
        out_o[blk] = fused.orientations
        present[blk] = have.any(axis=0)
        if views_out is not None:
            views_out[:, blk] = world
    return Measurements(
        t_ns=t_ns,
        person_id=np.arange(1, p_n + 1, dtype=np.int64),
        present=present,
        positions=out_pos,
        weight=out_w,
        confidence=out_c,
        states=out_s,
        orientations=out_o,
        sensor_ids=sensor_ids,
        views=views_out,
    )


def _at(views: Views, instants: npt.NDArray[np.bool_]) -> Views:
    """The ``views`` (S, T, P, ...) at the marked ``instants`` (T,)."""
    return Views(
        present=views.present[:, instants],
        world=views.world[:, instants],
        cam=views.cam[:, instants],
        states=views.states[:, instants],
        confidence=views.confidence[:, instants],
        orientations=views.orientations[:, instants],
        rear=views.rear[:, instants],
        d=views.d[:, instants],
        phi=views.phi[:, instants],
        alpha=views.alpha[:, instants],
        camera=views.camera,
    )


def _empty(sensor_ids: tuple[str, ...], t_ns: IntArray | None = None) -> Measurements:
    t = np.zeros(0, dtype=np.int64) if t_ns is None else t_ns
    n = t.shape[0]
    return Measurements(
        t_ns=t,
        person_id=np.zeros(0, dtype=np.int64),
        present=np.zeros((n, 0), dtype=bool),
        positions=np.zeros((n, 0, N_JOINTS, 3)),
        weight=np.zeros((n, 0, N_JOINTS)),
        confidence=np.zeros((n, 0, N_JOINTS)),
        states=np.zeros((n, 0, N_JOINTS), dtype=np.uint8),
        orientations=np.zeros((n, 0, N_JOINTS, 4)),
        sensor_ids=sensor_ids,
    )
