"""The fusion engine: sensor frames in, one fused skeleton per person and instant out.

::

    engine = FusionEngine(cam_to_world, clocks)        # per sensor: 4x4 pose, ClockModel
    engine.push(frame)                                  # any order; SensorFrame or arrays
    fused = engine.fuse(t_ns)                           # reference clock, ns
    fused.to_sensor_frame()                             # SensorFrame(sensor_id="fusion")
    engine.issues.lines()                               # what was wrong with the input

At ``push`` a frame's timestamp is brought to the reference clock, its bad values are
reported and cleaned, and each body's front/rear decision is taken and a rear view
un-mirrored (:mod:`~tracking.fusion.facing`), before anything else uses it. ``fuse(t)`` then

1. brings every sensor's bodies to ``t`` (:mod:`~tracking.fusion.align`),
2. transforms them into the world frame and associates them with persons
   (:mod:`~tracking.fusion.associate`),
3. weighs every sensor x person x joint (:mod:`~tracking.fusion.weights`,
   :mod:`~tracking.fusion.baselines`) and combines them (:mod:`~tracking.fusion.combine`),
4. filters each person's joints over time and holds bone lengths
   (:mod:`~tracking.fusion.filter`; ``ours`` only).

Every step is vectorised over sensors x bodies x joints; the only Python loops are over the
handful of sensors that have a body no earlier tick explains (assignment) and over new persons.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Final

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from tracking import lastaxis
from tracking.body import MIRROR, N_JOINTS, Body, Joint, SensorFrame, TrackingState
from tracking.conventions import MAX_BODIES, NS_PER_S
from tracking.errors import ValidationError
from tracking.fusion.align import AlignConfig, Aligned, FrameBuffer, clock_jump_ns
from tracking.fusion.associate import AssociationConfig, PersonTracker, body_centres
from tracking.fusion.baselines import METHODS, weigh
from tracking.fusion.combine import (
    combine,
    fill_missing,
    quaternion_left_matrix,
    weighted_mean,
)
from tracking.fusion.facing import (
    FacingConfig,
    feet_direction,
    forward_axis,
    lateral_axis,
    lateral_axis_of_four,
    rear_score,
    user_rotation,
)
from tracking.fusion.filter import (
    BoneModel,
    ConstantVelocityKalman,
    FilterConfig,
    bone_lengths,
)
from tracking.fusion.ingest import BAD_STATE, clean_bodies
from tracking.fusion.issues import IssueLog
from tracking.fusion.weights import (
    JointWeightConfig,
    Views,
    body_lateral_angle,
    neck_distance,
)
from tracking.sync import ClockModel

FloatArray = npt.NDArray[np.float64]

#: Tracking states as plain ints (an IntEnum attribute costs a Python call in the hot path).
_NOT_TRACKED: Final = int(TrackingState.NotTracked)
_INFERRED: Final = int(TrackingState.Inferred)
_TRACKED: Final = int(TrackingState.Tracked)

FUSION_SENSOR_ID = "fusion"
_TORSO = [int(Joint.SpineBase), int(Joint.Neck)]
_LEFT_RIGHT = [
    int(j) for j in (Joint.ShoulderLeft, Joint.ShoulderRight, Joint.HipLeft, Joint.HipRight)
]
#: Ticks between two checks of the facing prior against the feet (it only has to catch a
#: prior that stays wrong for a while).
_PRIOR_CHECK_EVERY = 5
#: Marks a state outside 0..2 between ``push`` and cleaning.
_BAD_STATE = BAD_STATE
#: A frame without bodies, as :meth:`FrameBuffer.insert` takes it.
_NO_BODIES: Final = (
    np.zeros(0, dtype=np.uint64),
    np.zeros((0, N_JOINTS, 3)),
    np.zeros((0, N_JOINTS), dtype=np.uint8),
    np.zeros((0, N_JOINTS, 4)),
    np.zeros((0, N_JOINTS)),
)


def _floats(values: npt.ArrayLike) -> FloatArray:
    """``values`` as a float array: a float array as it is (the buffer takes float32 into its
    float64 columns exactly; a copy per column and frame is most of a frame's cost), anything
    else converted to float64 (raising what numpy raises for what is not numbers)."""
    if isinstance(values, np.ndarray) and values.dtype.kind == "f":
        return values
    return np.asarray(values, dtype=np.float64)


def _as_int(value: object) -> int:
    try:
        return int(value)  # type: ignore[call-overload]
    except (TypeError, ValueError, OverflowError):
        return 0


@dataclass(frozen=True)
class FusionConfig:
    """Everything fusion can be told. ``method`` picks the weighting (see
    :mod:`~tracking.fusion.baselines`); ``filter`` is applied to ``ours`` only (``None``: off);
    ``keep_views`` keeps every sensor's view and weight in the fused frame (benchmarks);
    ``silent_s``: a sensor without frames this long is reported as silent; ``fill_s``: a joint
    no view has is filled from the person's skeleton if it was seen this recently
    (:func:`~tracking.fusion.combine.fill_missing`)."""

    method: str = "ours"
    align: AlignConfig = field(default_factory=AlignConfig)
    facing: FacingConfig = field(default_factory=FacingConfig)
    weights: JointWeightConfig = field(default_factory=JointWeightConfig)
    association: AssociationConfig = field(default_factory=AssociationConfig)
    filter: FilterConfig | None = field(default_factory=FilterConfig)
    keep_views: bool = False
    silent_s: float = 1.0
    fill_s: float = 0.3

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValidationError(
                f"method: unknown fusion method {self.method!r}; known: {', '.join(METHODS)}"
            )


@dataclass(frozen=True, eq=False)
class FusedPerson:
    """One person at one instant, world frame.

    ``positions`` (25, 3) m; ``states`` (25,); ``orientations`` (25, 4) ``(x, y, z, w)``;
    ``confidence`` (25,) in [0, 1]; ``contributors`` (S, 25) which sensors carry weight for
    each joint (sensor order of :attr:`FusedFrame.sensor_ids`); ``views`` (S, 25, 3) and
    ``weights`` (S, 25) every sensor's un-mirrored world-frame view and its weight when the
    engine keeps them, else ``None``.
    """

    person_id: int
    positions: FloatArray
    states: npt.NDArray[np.uint8]
    orientations: FloatArray
    confidence: FloatArray
    contributors: npt.NDArray[np.bool_]
    views: FloatArray | None = None
    weights: FloatArray | None = None

    def contributing_sensors(self, sensor_ids: tuple[str, ...], joint: int) -> tuple[str, ...]:
        return tuple(s for s, c in zip(sensor_ids, self.contributors[:, joint], strict=True) if c)


@dataclass(frozen=True, eq=False)
class FusedFrame:
    """The fused persons at ``timestamp_ns`` (reference clock)."""

    timestamp_ns: int
    frame_number: int
    persons: tuple[FusedPerson, ...]
    sensor_ids: tuple[str, ...]

    def to_sensor_frame(self) -> SensorFrame:
        """The fused frame shaped like a sensor frame: ``sensor_id="fusion"``, one body per
        person with ``tracking_id`` = person id, world-frame positions and orientations."""
        bodies = tuple(
            Body(
                tracking_id=p.person_id,
                positions=p.positions,
                states=p.states,
                orientations=p.orientations,
                confidence=np.clip(np.nan_to_num(p.confidence), 0.0, 1.0),
            )
            for p in self.persons
        )
        return SensorFrame(
            sensor_id=FUSION_SENSOR_ID,
            frame_number=self.frame_number,
            timestamp_ns=self.timestamp_ns,
            bodies=bodies,
        )


def check_pose(sensor_id: str, m: npt.ArrayLike) -> FloatArray:
    a = np.asarray(m, dtype=np.float64)
    if a.shape != (4, 4) or not np.isfinite(a).all():
        raise ValidationError(f"cam_to_world[{sensor_id!r}]: expected a finite 4x4 matrix")
    r = a[:3, :3]
    if not np.allclose(a[3], [0, 0, 0, 1]) or not np.allclose(r @ r.T, np.eye(3), atol=1e-5):
        raise ValidationError(f"cam_to_world[{sensor_id!r}]: not a rigid transform")
    return a


class FusionEngine:
    """Fuses the frames of the sensors of ``cam_to_world`` (sensor id -> 4x4 camera-to-world
    pose). ``clocks`` maps sensor ids to their :class:`~tracking.sync.ClockModel` (missing:
    timestamps already on the reference clock). See the module docstring."""

    def __init__(
        self,
        cam_to_world: Mapping[str, npt.ArrayLike],
        clocks: Mapping[str, ClockModel] | None = None,
        config: FusionConfig | None = None,
    ) -> None:
        if not cam_to_world:
            raise ValidationError("cam_to_world: no sensors to fuse")
        self.config = config or FusionConfig()
        self.sensor_ids: tuple[str, ...] = tuple(cam_to_world)
        self._index = {sid: i for i, sid in enumerate(self.sensor_ids)}
        poses = np.stack([check_pose(sid, cam_to_world[sid]) for sid in self.sensor_ids])
        self._rot = poses[:, :3, :3].copy()
        self._trans = poses[:, :3, 3].copy()
        self._rot_t = np.ascontiguousarray(self._rot.transpose(0, 2, 1))
        self._qrot = Rotation.from_matrix(self._rot).as_quat()
        #: (S, 1, 4, 4) transposed left-product matrices: ``q_cam @ _qmat_t = q_rot * q_cam``.
        self._qmat_t = np.ascontiguousarray(
            quaternion_left_matrix(self._qrot).transpose(0, 2, 1)[:, None]
        )
        clocks = clocks or {}
        self._clocks = [clocks.get(sid, ClockModel()) for sid in self.sensor_ids]
        n = len(self.sensor_ids)
        p = self.config.association.max_persons
        self.buffer = FrameBuffer(n, self.config.align)
        self.tracker = PersonTracker(n, self.config.association)
        fcfg = self.config.filter or FilterConfig()
        self._filter = ConstantVelocityKalman(p, fcfg)
        #: Both bone models in one (slots, then the same slots again), so that a tick teaches
        #: both in one update; ``_bones`` and ``_look`` are views of its halves.
        self._bone_pair = BoneModel(2 * p, fcfg)
        self._bones = BoneModel(p, fcfg)
        #: Bone lengths as an appearance cue (re-acquisition): learnt from every Tracked fused
        #: joint, whatever its confidence (a body re-appearing at an edge has few confident).
        self._look = BoneModel(p, fcfg)
        for model, half in ((self._bones, slice(0, p)), (self._look, slice(p, 2 * p))):
            model.lengths = self._bone_pair.lengths[half]
            model.count = self._bone_pair.count[half]
        self._slot_pid = np.zeros(p, dtype=np.int64)
        self._flip = np.zeros(p, dtype=np.int64)
        self._torsos = np.full((p, 2, 3), np.nan)
        self._memory = np.full((p, N_JOINTS, 3), np.nan)
        self._memory_ns = np.zeros((p, N_JOINTS), dtype=np.int64)
        self.issues = IssueLog()
        #: Per sensor: last frame number and raw timestamp, clock-jump correction (ns); plain
        #: lists, read and written once per frame.
        self._last_fn = [-1] * n
        self._last_raw = [0] * n
        self._correction = [0] * n
        self._silent = np.zeros(n, dtype=bool)
        self._ticks = 0

    # -- input --------------------------------------------------------------------------------

    def push(self, frame: SensorFrame) -> None:
        """Take one sensor frame (any order; see :meth:`push_arrays`)."""
        b = frame.bodies
        self.push_arrays(
            frame.sensor_id,
            frame.frame_number,
            frame.timestamp_ns,
            np.array([x.tracking_id for x in b], dtype=np.uint64),
            np.array([x.positions for x in b]).reshape(-1, N_JOINTS, 3),
            np.array([x.states for x in b], dtype=np.uint8).reshape(-1, N_JOINTS),
            np.array([x.orientations for x in b]).reshape(-1, N_JOINTS, 4),
            np.array([x.confidence for x in b]).reshape(-1, N_JOINTS),
        )

    def push_arrays(
        self,
        sensor_id: str,
        frame_number: int,
        timestamp_ns: int,
        tracking_id: npt.ArrayLike,
        positions: npt.ArrayLike,
        states: npt.ArrayLike,
        orientations: npt.ArrayLike | None = None,
        confidence: npt.ArrayLike | None = None,
    ) -> None:
        """Take one frame of ``n`` bodies as arrays: ``tracking_id`` (n,), ``positions``
        (n, 25, 3) camera space (m), ``states`` (n, 25), ``orientations`` (n, 25, 4) and
        ``confidence`` (n, 25) optional. ``timestamp_ns`` on the sensor's clock. Bad values
        are reported (:attr:`issues`) and cleaned; nothing raises.

        The frame is stored as it came; cleaning and the front/rear decision run for all new
        frames together at the next :meth:`fuse`, before anything uses them."""
        s = self._index.get(sensor_id)
        if s is None:
            self.issues.report(
                "unknown_sensor",
                str(sensor_id),
                int(timestamp_ns),
                f"no registration for sensor {sensor_id!r}; its frames are ignored",
            )
            return
        try:
            tid = np.asarray(tracking_id, dtype=np.uint64).reshape(-1)
            n = tid.shape[0]
            if n == 0:  # most frames of most sensors: nothing but the instant to store
                fn, ts = int(frame_number), int(timestamp_ns)
                t_ref = self._reference_time(s, fn, ts)
                why = self.buffer.insert(s, t_ref, *_NO_BODIES)
                if why is not None:
                    self.issues.report("late_frame", sensor_id, t_ref, f"frame dropped: {why}")
                return
            pos = _floats(positions).reshape(n, N_JOINTS, 3)
            st = np.asarray(states)
            if st.dtype != np.uint8:  # a recording's states are uint8 already: no copy
                st = st.astype(np.int64)
            st = st.reshape(n, N_JOINTS)
            ori = (
                np.full((n, N_JOINTS, 4), np.nan)
                if orientations is None
                else _floats(orientations).reshape(n, N_JOINTS, 4)
            )
            conf = (
                np.full((n, N_JOINTS), np.nan)
                if confidence is None
                else _floats(confidence).reshape(n, N_JOINTS)
            )
            fn, ts = int(frame_number), int(timestamp_ns)
        except (TypeError, ValueError, OverflowError) as exc:
            self.issues.report(
                "bad_values",
                sensor_id,
                _as_int(timestamp_ns),
                f"frame dropped: unreadable ({exc})",
            )
            return
        ids = tid.tolist()
        if n > MAX_BODIES or len(set(ids)) != n:
            keep = [i for i, x in enumerate(ids) if x not in ids[:i]][:MAX_BODIES]
            self.issues.report(
                "too_many_bodies",
                sensor_id,
                ts,
                f"duplicated tracking ids or more than {MAX_BODIES} bodies: extra ones ignored",
            )
            tid, pos, st, ori, conf = tid[keep], pos[keep], st[keep], ori[keep], conf[keep]
        if st.dtype == np.uint8:
            st8 = np.where(st <= 2, st, np.uint8(_BAD_STATE))
        else:
            st8 = np.where((st >= 0) & (st <= 2), st, _BAD_STATE).astype(np.uint8)
        t_ref = self._reference_time(s, fn, ts)
        why = self.buffer.insert(s, t_ref, tid, pos, st8, ori, conf)
        if why is not None:
            self.issues.report("late_frame", sensor_id, t_ref, f"frame dropped: {why}")

    def _reference_time(self, s: int, frame_number: int, timestamp_ns: int) -> int:
        """Reference-clock instant of a frame (clock jumps repaired, latency removed)."""
        c = self.config.align
        jump = 0
        if self._last_fn[s] >= 0:
            jump = clock_jump_ns(
                timestamp_ns - self._last_raw[s],
                frame_number - self._last_fn[s],
                tolerance_ns=c.jump_tolerance_ns,
            )
            if jump:
                self._correction[s] += jump
                self.issues.report(
                    "clock_jump",
                    self.sensor_ids[s],
                    timestamp_ns,
                    f"the clock jumped {jump / 1e6:+.1f} ms against the frame counter; "
                    "later timestamps are corrected by that much",
                )
        if frame_number > self._last_fn[s] or self._last_fn[s] < 0 or jump:
            self._last_fn[s] = frame_number
            self._last_raw[s] = timestamp_ns
        t = timestamp_ns - self._correction[s]
        return self._clocks[s].to_reference_ns(t) - c.latency_ns

    def _prepare_pending(self) -> None:
        """Clean and un-mirror every frame pushed since the last tick, all at once.

        Reports and repairs NaN/inf positions of joints said to be tracked, states out of
        range, bad confidences and bodies with every joint NotTracked; then takes each body's
        front/rear decision (:func:`~tracking.fusion.facing.rear_score`, with the person's
        last fused left-right axis as the prior) and un-mirrors the rear views."""
        buf = self.buffer
        # Only the body slots that hold a body (a frame's unused slots are never read): the
        # arrays below are (m, 25, ...) over the m new bodies, not (frames, 6, 25, ...).
        ps, pk, pb = np.nonzero(buf.valid & buf.pending[..., None])
        buf.pending[:] = False
        if ps.size == 0:
            return
        cl = clean_bodies(
            buf.pos[ps, pk, pb], buf.states[ps, pk, pb], buf.ori[ps, pk, pb], buf.conf[ps, pk, pb]
        )
        pos, st, ori, conf, empty = (
            cl.positions,
            cl.states,
            cl.orientations,
            cl.confidence,
            cl.empty,
        )
        if cl.bad.any() or empty.any():
            self._report_bad(ps, pk, cl.bad, empty, buf.ts[ps, pk])
        valid = ~empty
        world = np.matmul(pos, self._rot_t[ps]) + self._trans[ps, None]
        world = np.where(valid[:, None, None], world, np.nan)
        lateral, velocity = self.tracker.facing_prior(
            ps, buf.tid[ps, pk, pb][:, None], body_centres(world)[:, None], buf.ts[ps, pk]
        )
        labelled = lateral_axis(world)
        score = rear_score(
            world,
            st,
            self._trans[ps],
            lateral[:, 0],
            velocity[:, 0],
            self.config.facing,
            lateral=labelled,
        )
        rear = score < 0
        # Continuity: a view whose labelled left-right axis is undefined (one shoulder and one
        # hip, a side view at the frustum edge) gives no cue at all; it keeps the decision
        # taken for the same body (tracking id) in the sensor's previous frame.
        blind = ~lastaxis.all_finite(labelled) & valid & (pk > 0)
        if blind.any():
            bs, bk = ps[blind], pk[blind] - 1
            same = (buf.tid[bs, bk] == buf.tid[ps[blind], pk[blind], pb[blind]][:, None]) & (
                buf.valid[bs, bk]
            )
            rear[blind] = np.where(
                same.any(axis=-1), (same & buf.rear[bs, bk]).any(axis=-1), rear[blind]
            )
        rear &= valid
        if rear.any():
            pos[rear] = pos[rear][:, MIRROR]
            st[rear] = st[rear][:, MIRROR]
            ori[rear] = ori[rear][:, MIRROR]
            conf[rear] = conf[rear][:, MIRROR]
        buf.pos[ps, pk, pb] = pos
        buf.states[ps, pk, pb] = st
        buf.ori[ps, pk, pb] = ori
        buf.conf[ps, pk, pb] = conf
        buf.rear[ps, pk, pb] = rear
        buf.valid[ps, pk, pb] = valid

    def _report_bad(
        self,
        sensors: npt.NDArray[np.intp],
        slots: npt.NDArray[np.intp],
        bad: npt.NDArray[np.bool_],
        empty: npt.NDArray[np.bool_],
        t_ns: npt.NDArray[np.int64],
    ) -> None:
        """Report once per frame (``sensors``, buffer ``slots``, per body (m,)) that has a body
        with ``bad`` values, then once per frame with an ``empty`` body."""
        key = sensors * self.buffer.ts.shape[1] + slots
        for flags, kind, text in (
            (
                bad,
                "bad_values",
                "joints marked tracked without a finite position, or states out of range: "
                "those joints count as NotTracked",
            ),
            (empty, "empty_body", "a body with every joint NotTracked is ignored"),
        ):
            idx = np.flatnonzero(flags)
            _, first = np.unique(key[idx], return_index=True)
            for i in idx[np.sort(first)]:
                self.issues.report(kind, self.sensor_ids[sensors[i]], int(t_ns[i]), text)

    # -- output -------------------------------------------------------------------------------

    def live_instant(self) -> int | None:
        """The instant a live loop should fuse now: the newest frame of any sensor minus
        ``align.delay_ns`` (``None`` before the first frame)."""
        newest = self.buffer.newest()
        real = newest > np.iinfo(np.int64).min // 4
        if not real.any():
            return None
        return int(newest[real].max()) - self.config.align.delay_ns

    def fuse(self, t_ns: int) -> FusedFrame:
        """The fused persons at ``t_ns`` (reference clock, the instant the pose represents)."""
        cfg = self.config
        t_ns = int(t_ns)
        self._prepare_pending()
        self._check_silent(t_ns)
        al = self.buffer.align(t_ns)
        world = np.matmul(al.positions, self._rot_t[:, None]) + self._trans[:, None, None, :]
        slot = self.tracker.assign(body_centres(world), al.valid, al.tracking_id, t_ns)
        differs = self.tracker.person_id != self._slot_pid
        if differs.any():
            # A slot the tracker renamed (a re-identified person) keeps its filter and bones.
            changed = differs & ~self.tracker.renamed
            self._filter.reset(changed)
            self._bones.reset(changed)
            self._look.reset(changed)
            self._flip[changed] = 0
            self._memory[changed] = np.nan
            self._slot_pid = self.tracker.person_id.copy()
            self.tracker.renamed[:] = False
        act = self.tracker.active.nonzero()[0]  # np.flatnonzero of a 1-D array, one call
        views = self._views(al, world, slot, act)
        w = weigh(cfg.method, views, self._torsos[act] if act.size > 1 else None, cfg.weights)
        fused = combine(views.world, views.orientations, views.states, w)
        seen = np.asarray(views.present.any(axis=0))  # (A,)
        measured = np.asarray(lastaxis.all_finite(fused.positions))
        memory = np.where(measured[..., None], fused.positions, self._memory[act])
        memory_ns = np.where(measured, t_ns, self._memory_ns[act])
        self._memory[act] = memory
        self._memory_ns[act] = memory_ns
        fresh = (t_ns - memory_ns) <= cfg.fill_s * NS_PER_S
        memory = np.where(fresh[..., None], memory, np.nan)
        positions, filled = fill_missing(
            fused.positions, memory, fused.confidence, measured=measured
        )
        states = np.where(filled, _INFERRED, fused.states).astype(np.uint8)
        if cfg.method == "ours" and cfg.filter is not None and seen.any():
            positions = self._smooth(positions, states, fused.confidence, seen, act, t_ns)
        p_n = cfg.association.max_persons
        seen_p = np.zeros(p_n, dtype=bool)
        seen_p[act] = seen
        centre = np.full((p_n, 3), np.nan)
        centre[act] = body_centres(fused.positions)
        lateral = np.full((p_n, 3), np.nan)
        # The facing prior comes from the plain mean of the views' shoulders and hips: the
        # consensus of every view, whatever the method weighs (a method that leans on one
        # view would otherwise lock its errors in).
        lr = views.world[:, :, _LEFT_RIGHT]
        have = np.asarray(lastaxis.all_finite(lr))
        lateral[act] = lateral_axis_of_four(weighted_mean(lr, have.astype(np.float64)))
        self.tracker.update(
            seen_p, centre, lateral, t_ns, self._look.learnt(cfg.association.appearance_frames)
        )
        if self._ticks % _PRIOR_CHECK_EVERY == 0:
            self._check_prior(fused.positions, seen, act)
        self._torsos[:] = np.nan
        self._torsos[act] = np.where(seen[:, None, None], positions[:, _TORSO], np.nan)
        confirmed = self.tracker.confirmed()[act]
        persons = tuple(
            FusedPerson(
                person_id=int(self.tracker.person_id[act[a]]),
                positions=positions[a],
                states=states[a],
                orientations=fused.orientations[a],
                confidence=fused.confidence[a],
                contributors=fused.contributors[:, a],
                views=views.world[:, a] if cfg.keep_views else None,
                weights=w[:, a] if cfg.keep_views else None,
            )
            for a in (seen & confirmed).nonzero()[0]
        )
        if self.tracker.overflow:
            self.issues.report(
                "too_many_persons",
                FUSION_SENSOR_ID,
                t_ns,
                f"more than {p_n} persons at once: extra ones ignored",
            )
            self.tracker.overflow = 0
        frame = FusedFrame(t_ns, self._ticks, persons, self.sensor_ids)
        self._ticks += 1
        return frame

    def _views(
        self,
        al: Aligned,
        world: FloatArray,
        slot: npt.NDArray[np.int64],
        act: npt.NDArray[np.intp],
    ) -> Views:
        """Gather each sensor's body of each active person slot ``act`` (A,) into (S, A, ...)
        arrays."""
        s_n = len(self.sensor_ids)
        view_b = np.full((s_n, self.config.association.max_persons), -1, dtype=np.int64)
        ss, bb = np.nonzero(slot >= 0)
        view_b[ss, slot[ss, bb]] = bb
        view_b = view_b[:, act]
        present = view_b >= 0
        si = np.arange(s_n)[:, None]
        b = np.maximum(view_b, 0)
        pm = present[..., None]
        cam = np.where(pm[..., None], al.positions[si, b], np.nan)
        wpos = np.where(pm[..., None], world[si, b], np.nan)
        states = np.where(pm, al.states[si, b], np.uint8(0))
        ori = np.matmul(al.orientations[si, b], self._qmat_t)  # q_rot * q, (S, A, 25, 4)
        return Views(
            present=present,
            world=wpos,
            cam=cam,
            states=states,
            confidence=np.where(pm, al.confidence[si, b], 0.0),
            orientations=np.where(pm[..., None], ori, np.nan),
            rear=al.rear[si, b] & present,
            d=neck_distance(cam),
            phi=user_rotation(wpos, self._trans[:, None, :]),
            alpha=body_lateral_angle(cam),
            camera=self._trans,
        )

    def _smooth(
        self,
        positions: FloatArray,
        states: npt.NDArray[np.uint8],
        confidence: FloatArray,
        seen: npt.NDArray[np.bool_],
        act: npt.NDArray[np.intp],
        t_ns: int,
    ) -> FloatArray:
        """Kalman filter and bone lengths for the active slots ``act`` that were ``seen``;
        arrays (A, 25, ...)."""
        p, conf, idx = positions[seen], confidence[seen], act[seen]
        tracked = states[seen] == _TRACKED
        length = bone_lengths(p)  # both bone models learn from the same lengths
        self._bone_pair.update(
            None,
            np.concatenate((tracked & (conf > 0.5), tracked)),
            np.concatenate((idx, idx + self._bones.lengths.shape[0])),
            length=np.concatenate((length, length)),
        )
        smooth = self._filter(p, conf, t_ns, idx)
        out = positions.copy()
        out[seen] = self._bones.enforce(smooth, conf, idx)
        return out

    def _check_prior(
        self, positions: FloatArray, seen: npt.NDArray[np.bool_], act: npt.NDArray[np.intp]
    ) -> None:
        """If a person's fused forward direction keeps pointing against its feet, the facing
        prior is the wrong way round (every view was un-mirrored wrongly): turn it round."""
        fwd = forward_axis(positions)
        feet, length = feet_direction(positions)
        dot = lastaxis.dot(fwd, feet)
        against = seen & (np.where(np.isnan(dot), 0.0, dot) < -0.5) & (length > 0.1)
        flips = np.where(against, self._flip[act] + 1, 0)
        turn = flips >= 3
        self._flip[act] = np.where(turn, 0, flips)
        if turn.any():
            self.tracker.lateral[act[turn]] *= -1.0

    def _check_silent(self, t_ns: int) -> None:
        newest = self.buffer.newest()
        ever = np.array(self._last_fn) >= 0
        silent = ever & (t_ns - newest > self.config.silent_s * NS_PER_S)
        newly = silent & ~self._silent
        for s in np.flatnonzero(newly) if newly.any() else ():
            self.issues.report(
                "sensor_silent",
                self.sensor_ids[s],
                t_ns,
                f"no frame for more than {self.config.silent_s:g} s; fusing without it",
            )
        self._silent = silent
