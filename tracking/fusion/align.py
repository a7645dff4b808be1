"""Bring every sensor's frames to the fusion instant (the paper's 4.2.4).

Frames are kept per sensor in a short buffer on the *reference* clock (capture timestamps
through each sensor's :class:`~tracking.sync.ClockModel`, minus the common acquisition
latency). At a fusion instant ``t`` every sensor's bodies are

* interpolated between the two frames around ``t``: linearly for positions, spherically for
  orientations (:func:`tracking.sync.slerp`); a joint's state and confidence are the worse of
  its two neighbours'; a body counts only when both frames hold its tracking id;
* never interpolated across a gap longer than ``max_gap_ns`` (a dropped frame, a stalled
  sensor): that sensor then contributes nothing at ``t``;
* in the low-latency mode (``extrapolate_ns > 0``) extended past the newest frame, linearly from
  the last two frames, by at most ``extrapolate_ns``.

The delay/latency trade-off: fusing at ``now - delay_ns`` with ``delay_ns`` of one frame
period (plus the transport's spread) means the frame after ``t`` has normally arrived and
every view is interpolated; ``delay_ns = 0`` with ``extrapolate_ns`` of about one period
answers at once but extrapolates (errors grow with acceleration). Offline fusion has every
frame and interpolates throughout.

Late frames are inserted in time order while they still fit the buffer; older ones are
dropped and reported. Duplicated timestamps are dropped. A clock that jumps is recognised
from the frame counter (:func:`repair_clock_jumps`).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from tracking.body import N_JOINTS, TrackingState
from tracking.conventions import KINECT2_PERIOD_NS, MAX_BODIES, NS_PER_MS
from tracking.lastaxis import all_finite
from tracking.sync import DEFAULT_MAX_GAP_NS, slerp

FloatArray = npt.NDArray[np.float64]

#: Tracking states as plain ints (an IntEnum attribute costs a Python call in the hot path).
_NOT_TRACKED: Final = int(TrackingState.NotTracked)

_EMPTY: Final = np.iinfo(np.int64).min // 4
#: ``_FIRST_N[n]`` (MAX_BODIES,): the first ``n`` body slots.
_FIRST_N: Final = np.arange(MAX_BODIES)[None, :] < np.arange(MAX_BODIES + 1)[:, None]


@dataclass(frozen=True)
class AlignConfig:
    """Time alignment settings (all ns).

    ``max_gap_ns``: longest interval interpolated across (default 1.6 frame periods).
    ``extrapolate_ns``: low-latency mode, how far past the newest frame to extrapolate (0: off).
    ``delay_ns``: how far the live fusion instant lags the newest data (see the module text).
    ``latency_ns``: the acquisition latency common to all sensors (exposure to timestamp),
    subtracted from every timestamp (the paper assumes it constant over all sensors).
    ``buffer_frames``: frames kept per sensor. ``jump_tolerance_ns``: timestamp step that
    disagrees with the frame counter by more than this is a clock jump.
    """

    max_gap_ns: int = DEFAULT_MAX_GAP_NS
    extrapolate_ns: int = 0
    delay_ns: int = KINECT2_PERIOD_NS
    latency_ns: int = 0
    buffer_frames: int = 6
    jump_tolerance_ns: int = 20 * NS_PER_MS


@dataclass(frozen=True)
class Aligned:
    """Every sensor's bodies at one instant; body slots ``B`` = 6 per sensor.

    ``valid`` (S, B); ``tracking_id`` (S, B) uint64; ``positions`` (S, B, 25, 3) camera space,
    NaN where NotTracked; ``states`` (S, B, 25); ``orientations`` (S, B, 25, 4) camera space
    (NaN in slots that are not ``valid``);
    ``confidence`` (S, B, 25); ``rear`` (S, B) front/rear decision (already un-mirrored);
    ``age_ns`` (S,) instant minus the newer frame used (> 0 when extrapolated).
    """

    valid: npt.NDArray[np.bool_]
    tracking_id: npt.NDArray[np.uint64]
    positions: FloatArray
    states: npt.NDArray[np.uint8]
    orientations: FloatArray
    confidence: FloatArray
    rear: npt.NDArray[np.bool_]
    age_ns: npt.NDArray[np.int64]


BodyColumns = tuple[FloatArray, npt.NDArray[np.uint8], FloatArray, FloatArray]


def interpolate_bodies(
    a: BodyColumns, b: BodyColumns, u: FloatArray
) -> tuple[FloatArray, npt.NDArray[np.uint8], FloatArray, FloatArray]:
    """Bodies ``(n, 25, ...)`` between two frames at fractions ``u`` (n,): ``a`` and ``b`` are
    ``(positions (n, 25, 3), states (n, 25), orientations (n, 25, 4), confidence (n, 25))``
    of the earlier and later frame. Positions linear, orientations slerp, state and
    confidence the worse of the two; a joint NotTracked in either (or not finite) comes out
    NotTracked, NaN, confidence 0. The live buffer and the batch path share it."""
    p0, p1 = a[0], b[0]
    pos = p0 + u[:, None, None] * (p1 - p0)
    st = np.minimum(a[1], b[1])
    conf = np.minimum(a[3], b[3])
    ori = slerp(a[2], b[2], np.broadcast_to(u[:, None], st.shape))
    missing = (st == _NOT_TRACKED) | ~all_finite(pos)
    st[missing] = _NOT_TRACKED
    pos[missing] = np.nan
    conf[missing] = 0.0
    return pos, st, ori, conf


class FrameBuffer:
    """The last ``buffer_frames`` frames of ``n_sensors`` sensors, sorted by reference time."""

    def __init__(self, n_sensors: int, config: AlignConfig) -> None:
        s, k, b = n_sensors, max(config.buffer_frames, 2), MAX_BODIES
        self.config = config
        self.ts = np.full((s, k), _EMPTY, dtype=np.int64)
        #: The same timestamps as plain lists (searched and shifted once per frame: as numpy
        #: calls on rows of six that is most of a frame's cost).
        self._ts_rows: list[list[int]] = self.ts.tolist()
        self._sensors = np.arange(s)
        # One record per buffered frame holding every column, so that shifting a sensor's
        # frames is one copy, not one per column; the columns are views of its fields.
        self._records = np.zeros(
            (s, k),
            dtype=np.dtype(
                [
                    ("pending", np.bool_),
                    ("valid", np.bool_, (b,)),
                    ("rear", np.bool_, (b,)),
                    ("tid", np.uint64, (b,)),
                    ("pos", np.float64, (b, N_JOINTS, 3)),
                    ("states", np.uint8, (b, N_JOINTS)),
                    ("ori", np.float64, (b, N_JOINTS, 4)),
                    ("conf", np.float64, (b, N_JOINTS)),
                ],
                align=True,
            ),
        )
        self.valid: npt.NDArray[np.bool_] = self._records["valid"]
        self.tid: npt.NDArray[np.uint64] = self._records["tid"]
        self.pos: FloatArray = self._records["pos"]
        self.states: npt.NDArray[np.uint8] = self._records["states"]
        self.ori: FloatArray = self._records["ori"]
        self.conf: FloatArray = self._records["conf"]
        self.rear: npt.NDArray[np.bool_] = self._records["rear"]
        #: Frames stored raw, not yet cleaned and un-mirrored (the engine does that in bulk).
        self.pending: npt.NDArray[np.bool_] = self._records["pending"]
        self.pos[:] = np.nan
        self.ori[:] = np.nan
        #: The records as raw bytes (S, K, itemsize): a shift is one plain memory copy.
        self._bytes = self._records.view(np.uint8).reshape(s, k, -1)

    def newest(self) -> npt.NDArray[np.int64]:
        """``(S,)`` reference time of each sensor's newest frame (a very negative number when
        the sensor has none)."""
        return np.asarray(self.ts[:, -1])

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
        """Store one frame of ``n <= 6`` bodies (camera space) as it came, ``pending`` the
        engine's cleaning and un-mirroring; returns why it was dropped (a duplicate or too
        late for the buffer) or ``None``."""
        row = self._ts_rows[sensor]
        i = bisect.bisect_left(row, t_ns)
        if i < len(row) and row[i] == t_ns:
            return "duplicate timestamp"
        if i == 0:
            return "late: older than every buffered frame"
        # Shift frames [1, i) one slot left and write the new one at i - 1.
        del row[0]
        row.insert(i - 1, t_ns)
        self.ts[sensor] = row
        raw = self._bytes[sensor]
        raw[: i - 1] = raw[1:i]
        k = i - 1
        n = tracking_id.shape[0]
        self.valid[sensor, k] = _FIRST_N[n]
        self.rear[sensor, k] = False
        if n:  # an empty frame has nothing more to store (its slots are never read)
            self.tid[sensor, k, :n] = tracking_id
            self.pos[sensor, k, :n] = positions
            self.states[sensor, k, :n] = states
            self.ori[sensor, k, :n] = orientations
            self.conf[sensor, k, :n] = confidence
        self.pending[sensor, k] = pending
        return None

    def align(self, t_ns: int) -> Aligned:
        """Every sensor's bodies at ``t_ns`` (reference clock), vectorised over sensors,
        bodies and joints (see the module docstring for the rules)."""
        c = self.config
        k_n = self.ts.shape[1]
        # Which frames each sensor's bodies come from: a few integers per sensor, in plain
        # Python (as (S,) arrays it was two dozen numpy calls on arrays of six elements).
        k0s, k1s, us, oks, t1s = [], [], [], [], []
        for row in self._ts_rows:
            i_le = bisect.bisect_right(row, t_ns) - 1  # last frame at or before t (sorted)
            i_c = max(i_le, 0)
            has_le = i_le >= 0 and row[i_c] > _EMPTY
            exact = has_le and row[i_c] == t_ns
            if exact:
                a0 = a1 = i_c
                ok, u = True, 0.0
            else:
                # Interpolation between i_le and i_le + 1, or extrapolation past the newest
                # frame from the last two.
                inside = has_le and i_le + 1 < k_n
                past = has_le and i_le == k_n - 1 and t_ns - row[-1] <= c.extrapolate_ns
                a0, a1 = (k_n - 2, k_n - 1) if past else (i_c, min(i_le + 1, k_n - 1))
                t0, t1 = row[a0], row[a1]
                pair_ok = row[a0] > _EMPTY and t1 - t0 <= c.max_gap_ns
                ok = (inside or past) and pair_ok
                if past and not pair_ok:  # low-latency hold: one fresh frame, no usable pair
                    a0, ok, u = a1, True, 0.0
                else:
                    u = (t_ns - t0) / float(max(t1 - t0, 1))
            k0s.append(a0)
            k1s.append(a1)
            us.append(u)
            oks.append(ok)
            t1s.append(row[a1])
        sidx = self._sensors
        k0 = np.array(k0s)
        k1 = np.array(k1s)
        ok_s = np.array(oks, dtype=bool)
        u_s = np.array(us)
        # Match bodies of frame k0 to those of frame k1 by tracking id.
        tid0, tid1 = self.tid[sidx, k0], self.tid[sidx, k1]
        v0, v1 = self.valid[sidx, k0], self.valid[sidx, k1]
        eq = (tid1[:, :, None] == tid0[:, None, :]) & v1[:, :, None] & v0[:, None, :]
        m = eq.argmax(axis=2)
        valid = eq.any(axis=2) & ok_s[:, None]
        # Interpolate only the bodies found in both frames (most slots of most sensors are
        # empty): frame k0's body m and frame k1's body b of each such (sensor, slot).
        vs, vb = np.nonzero(valid)
        g0 = (vs, k0[vs], m[vs, vb])
        g1 = (vs, k1[vs], vb)
        pos_v, st_v, ori_v, conf_v = interpolate_bodies(
            (self.pos[g0], self.states[g0], self.ori[g0], self.conf[g0]),
            (self.pos[g1], self.states[g1], self.ori[g1], self.conf[g1]),
            u_s[vs],
        )
        shape = (*valid.shape, N_JOINTS)
        pos = np.full((*shape, 3), np.nan)
        pos[vs, vb] = pos_v
        states = np.full(shape, _NOT_TRACKED, dtype=np.uint8)
        states[vs, vb] = st_v
        conf = np.zeros(shape)
        conf[vs, vb] = conf_v
        ori = np.full((*shape, 4), np.nan)
        ori[vs, vb] = ori_v
        valid[vs, vb] = (st_v != _NOT_TRACKED).any(axis=-1)
        return Aligned(
            valid=valid,
            tracking_id=tid1,
            positions=pos,
            states=states,
            orientations=ori,
            confidence=conf,
            rear=self.rear[sidx[:, None], k0[:, None], m] | self.rear[sidx, k1],
            age_ns=t_ns - np.array(t1s, dtype=np.int64),
        )


def clock_jump_ns(
    dt_ns: int,
    dframes: int,
    *,
    period_ns: int = KINECT2_PERIOD_NS,
    tolerance_ns: int = 20 * NS_PER_MS,
) -> int:
    """How far (ns) the clock jumped in one step of ``dt_ns`` over ``dframes`` frames (0: no
    jump). A step disagreeing with the frame counter by more than ``tolerance_ns`` is a jump;
    a step back in time (or none) is one too and is repaired to one frame period; a frame
    counter that runs backwards with time going forwards is a sensor restart, not a jump; a
    step back in time that the counter agrees with is a late (out-of-order) frame, not one."""
    resid = dt_ns - dframes * period_ns
    if dframes < 0 and abs(resid) <= tolerance_ns:
        return 0
    if dt_ns <= 0:
        return dt_ns - (dframes if dframes > 0 else 1) * period_ns
    return resid if dframes > 0 and abs(resid) > tolerance_ns else 0


@dataclass(frozen=True)
class ClockJump:
    """A timestamp step that disagrees with the frame counter: at frame ``index`` of the
    stream, the clock moved ``jump_ns`` more than the frames did."""

    index: int
    jump_ns: int


def repair_clock_jumps(
    timestamp_ns: npt.ArrayLike,
    frame_number: npt.ArrayLike,
    *,
    period_ns: int = KINECT2_PERIOD_NS,
    tolerance_ns: int = 20 * NS_PER_MS,
) -> tuple[npt.NDArray[np.int64], list[ClockJump]]:
    """Undo clock jumps of one stream: ``(T,)`` timestamps and frame numbers in, corrected
    timestamps and the jumps found out. The first frame's clock is taken as right; a step
    whose ``dt - dframes * period`` exceeds ``tolerance_ns`` is a jump and is removed from
    every later timestamp. A frame counter that runs backwards (a sensor restart) is not a
    jump of the clock and is left alone."""
    ts = np.asarray(timestamp_ns, dtype=np.int64)
    fn = np.asarray(frame_number, dtype=np.int64)
    steps = [
        clock_jump_ns(int(a), int(b), period_ns=period_ns, tolerance_ns=tolerance_ns)
        for a, b in zip(np.diff(ts), np.diff(fn), strict=True)
    ]
    correction = np.concatenate([[0], np.cumsum(np.asarray(steps, dtype=np.int64))])
    jumps = [ClockJump(i + 1, j) for i, j in enumerate(steps) if j]
    return ts - correction.astype(np.int64), jumps
