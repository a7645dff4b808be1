"""Temporal filtering of fused joints and bone lengths held consistent per person.

Each joint coordinate is filtered by a constant-velocity Kalman filter (state: position and
velocity; white-noise acceleration of spectral density ``accel_sigma^2``; Bar-Shalom, Li,
Kirubarajan, "Estimation with applications to tracking and navigation", 2001, sec. 6.2.2).
Unlike a low-pass or a one-euro filter it does not lag behind a joint moving at constant
speed. The trade-off is set by two numbers:

* ``accel_sigma`` (m/s^2): a low value trusts the constant-velocity model, removing more
  jitter, and lags (and overshoots) when a joint accelerates (a hand starting a reach); a
  high value follows every measurement and passes its jitter on.
* ``meas_sigma`` (m): the noise of a fused joint of confidence 1; a joint of confidence ``c``
  is trusted like one with noise ``meas_sigma / sqrt(c)``.

With the defaults (4 m/s^2, 12 mm) at 30 Hz a steady joint gets a position gain of about
0.46: white measurement noise of 10 mm comes out with a quarter less frame-to-frame jitter
(second difference), a joint that starts moving at 1 m/s lags by at most 4.5 mm and is
followed within about 100 ms (measured; ``tests/tracking/fusion/test_filter.py``).
``accel_sigma = inf`` switches filtering off. An innovation beyond ``reset_m``
(a re-acquired person, a jump) restarts the joint from the measurement.

Bone lengths: each person's bone lengths are learnt from confidently tracked fused frames (a
running mean with a capped memory) and enforced with a few Jacobi passes of position-based
constraint projection: each bone's length error is shared by its two joints, the less
confident joint moving more.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from tracking import lastaxis
from tracking.body import BONES, N_JOINTS
from tracking.conventions import NS_PER_S

FloatArray = npt.NDArray[np.float64]

_PARENT_OF_BONE = BONES[:, 0]
_CHILD_OF_BONE = BONES[:, 1]
_BONE_COUNT = np.bincount(BONES.ravel(), minlength=N_JOINTS).astype(np.float64)
#: ``(25, 24)`` incidence: joint j is the parent (resp. child) end of bone b.
_AT_PARENT = np.eye(N_JOINTS)[_PARENT_OF_BONE].T / _BONE_COUNT[:, None]
_AT_CHILD = np.eye(N_JOINTS)[_CHILD_OF_BONE].T / _BONE_COUNT[:, None]


@dataclass(frozen=True)
class FilterConfig:
    """Kalman parameters (see the module docstring) and bone-length settings.

    ``reset_s``: a joint unseen for longer restarts from its next measurement.
    ``bone_memory``: frames of memory of the running bone-length mean.
    ``bone_min_frames``: frames before the lengths are enforced.
    ``bone_stiffness``: share of the length error removed per pass (0 disables).
    ``bone_passes``: Jacobi passes per frame.
    """

    accel_sigma: float = 4.0
    meas_sigma: float = 0.012
    reset_m: float = 0.3
    reset_s: float = 0.5
    bone_memory: float = 300.0
    bone_min_frames: float = 15.0
    bone_stiffness: float = 0.8
    bone_passes: int = 2


class ConstantVelocityKalman:
    """Kalman filters of ``n`` tracks x 25 joints x 3 coordinates (one covariance per joint,
    shared by its coordinates). ``x`` position (m), ``v`` velocity (m/s), ``pxx``, ``pxv``,
    ``pvv`` the covariance, ``t_ns`` the last update per joint; ``x`` NaN when unseen."""

    def __init__(self, n: int, config: FilterConfig) -> None:
        self.config = config
        #: The whole state of a joint in one row, ``x`` (3), ``v`` (3), ``pxx``, ``pxv``,
        #: ``pvv``: a tick reads and writes its tracks with one gather and one scatter (six
        #: arrays were eighteen numpy calls on a handful of joints). The attributes are views.
        self._state = np.zeros((n, N_JOINTS, 9))
        self.x = self._state[..., 0:3]
        self.v = self._state[..., 3:6]
        self.pxx = self._state[..., 6]
        self.pxv = self._state[..., 7]
        self.pvv = self._state[..., 8]
        self.x[:] = np.nan
        self.t_ns = np.zeros((n, N_JOINTS), dtype=np.int64)

    def reset(self, tracks: npt.NDArray[np.bool_]) -> None:
        """Forget the state of the tracks marked in ``(n,)``."""
        self.x[tracks] = np.nan

    def __call__(
        self, z: FloatArray, confidence: FloatArray, t_ns: int, tracks: npt.NDArray[np.intp]
    ) -> FloatArray:
        """Filter measurements ``z`` (k, 25, 3) with ``confidence`` (k, 25) of the tracks
        ``tracks`` (k,) at ``t_ns``; NaN joints come out NaN and keep their state."""
        c = self.config
        if not np.isfinite(c.accel_sigma):
            return z
        state = self._state[tracks]
        last_ns = self.t_ns[tracks]
        dt = (t_ns - last_ns) / NS_PER_S
        seen = np.asarray(lastaxis.all_finite(z))
        r = c.meas_sigma**2 / np.maximum(confidence, 0.05)
        x_new, v_new, pxx_new, pxv_new, pvv_new, _ = kalman_step(
            state[..., 0:3],
            state[..., 3:6],
            state[..., 6],
            state[..., 7],
            state[..., 8],
            z,
            r,
            dt,
            c,
        )
        upd = seen[..., None]
        new = np.concatenate(
            (x_new, v_new, pxx_new[..., None], pxv_new[..., None], pvv_new[..., None]), axis=-1
        )
        self._state[tracks] = np.where(upd, new, state)
        self.t_ns[tracks] = np.where(seen, t_ns, last_ns)
        return np.asarray(np.where(upd, x_new, np.nan))


def kalman_step(
    x: FloatArray,
    v: FloatArray,
    pxx: FloatArray,
    pxv: FloatArray,
    pvv: FloatArray,
    z: FloatArray,
    r: FloatArray,
    dt: FloatArray,
    config: FilterConfig,
    gate: float = np.inf,
    unseen: FloatArray | None = None,
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """One predict-and-update of constant-velocity filters: state ``x``, ``v`` (..., 3),
    covariance ``pxx``, ``pxv``, ``pvv`` (...), measurement ``z`` (..., 3) of variance ``r``
    (...) after ``dt`` (...) s. Returns the updated state and covariance and which joints
    restarted (``fresh``); where the joint is
    fresh (no state, unseen for ``reset_s``, an innovation beyond ``reset_m``) it restarts at
    the measurement at rest. ``gate`` (sigmas): an innovation beyond it counts with its
    variance inflated by ``(d / gate)^2`` (Huber's weighting of an outlier; the live filter
    leaves it off; with it, a jump must also exceed ``gate`` times the prediction's spread to
    restart the joint). ``unseen`` (...): time since the last update for the reset test when the
    caller predicts in several steps (default ``dt``). Shared by the live filter and the
    offline smoother's forward pass; NaN measurements give NaN here (the caller keeps the old
    state)."""
    q = config.accel_sigma**2
    # Predict: x = x + v dt; P = F P F' + Q.
    xp = x + v * dt[..., None]
    dt2 = dt**2
    pxx_p = pxx + 2 * dt * pxv + dt2 * pvv + q * dt**3 / 3
    pxv_p = pxv + dt * pvv + q * dt2 / 2
    pvv_p = pvv + q * dt
    innov = z - xp
    dist = lastaxis.norm(innov)
    gone = dt if unseen is None else unseen
    jump: FloatArray | float = config.reset_m
    if np.isfinite(gate):
        # Offline: a prediction through a gap is uncertain; a jump is beyond its spread too.
        jump = config.reset_m + gate * np.sqrt(3.0 * np.maximum(pxx_p, 0.0))
    fresh = ~lastaxis.all_finite(xp) | (gone > config.reset_s) | (gone <= 0) | (dist > jump)
    if np.isfinite(gate):
        with np.errstate(invalid="ignore"):
            d2 = dist**2 / (3.0 * (pxx_p + r))
            r = np.where(d2 > gate**2, r * d2 / gate**2, r)
    # Update: S = Pxx + R; K = P H' / S.
    s = pxx_p + r
    kx, kv = pxx_p / s, pxv_p / s
    x_new = xp + kx[..., None] * innov
    v_new = v + kv[..., None] * innov
    pvv_new = pvv_p - kv * pxv_p
    pxv_new = (1 - kx) * pxv_p
    pxx_new = (1 - kx) * pxx_p
    # A fresh joint starts at the measurement, at rest, with the measurement's variance.
    x_new = np.where(fresh[..., None], z, x_new)
    v_new = np.where(fresh[..., None], 0.0, v_new)
    pxx_new = np.where(fresh, r, pxx_new)
    pxv_new = np.where(fresh, 0.0, pxv_new)
    pvv_new = np.where(fresh, 1.0, pvv_new)
    return x_new, v_new, pxx_new, pxv_new, pvv_new, np.asarray(fresh)


def bone_lengths(p: FloatArray) -> FloatArray:
    """``(k, 24)`` bone lengths (m) of skeletons ``(k, 25, 3)`` (NaN where a joint is)."""
    return lastaxis.norm(p[:, _CHILD_OF_BONE] - p[:, _PARENT_OF_BONE])


class BoneModel:
    """Learnt bone lengths of ``n`` tracks: ``lengths`` ``(n, 24)`` m, ``count`` frames."""

    def __init__(self, n: int, config: FilterConfig) -> None:
        self.config = config
        self.lengths = np.zeros((n, len(BONES)))
        self.count = np.zeros((n, len(BONES)))

    def reset(self, tracks: npt.NDArray[np.bool_]) -> None:
        self.lengths[tracks] = 0.0
        self.count[tracks] = 0.0

    def learnt(self, min_frames: float | None = None) -> FloatArray:
        """``(n, 24)`` the learnt lengths (m) of bones seen in ``min_frames`` frames (default
        ``bone_min_frames``), NaN for the others (the appearance cue of re-acquisition,
        :mod:`~tracking.fusion.associate`)."""
        n = self.config.bone_min_frames if min_frames is None else min_frames
        return np.where(self.count >= n, self.lengths, np.nan)

    def update(
        self,
        p: FloatArray | None,
        good: npt.NDArray[np.bool_],
        tracks: npt.NDArray[np.intp],
        *,
        length: FloatArray | None = None,
    ) -> None:
        """Learn from positions ``(k, 25, 3)`` where ``good`` ``(k, 25)`` marks confident joints;
        ``length``: :func:`bone_lengths` of ``p`` if the caller has it (then ``p`` may be
        ``None``)."""
        if length is None:
            if p is None:
                raise ValueError("BoneModel.update: neither positions nor bone lengths given")
            length = bone_lengths(p)
        use = good[:, _CHILD_OF_BONE] & good[:, _PARENT_OF_BONE] & np.isfinite(length)
        n = self.count[tracks]
        new_n = np.where(use, np.minimum(n + 1, self.config.bone_memory), n)
        old = self.lengths[tracks]
        # Where ``use`` holds, new_n >= 1; elsewhere the mean is not kept (no 0 / 0 to silence).
        mean = old + (np.where(use, length, 0.0) - old) / np.maximum(new_n, 1.0)
        self.lengths[tracks] = np.where(use, mean, old)
        self.count[tracks] = new_n

    def enforce(
        self, p: FloatArray, confidence: FloatArray, tracks: npt.NDArray[np.intp]
    ) -> FloatArray:
        """Positions ``(k, 25, 3)`` moved towards the learnt bone lengths; joints with low
        ``confidence`` ``(k, 25)`` move more. NaN joints and unlearnt bones are left alone."""
        c = self.config
        if c.bone_stiffness <= 0 or c.bone_passes <= 0:
            return p
        target = self.lengths[tracks]
        active = self.count[tracks] >= c.bone_min_frames
        mobility = 1.0 - 0.9 * np.minimum(
            np.maximum(np.where(np.isnan(confidence), 0.0, confidence), 0.0), 1.0
        )  # (k, 25)
        m_a = mobility[:, _PARENT_OF_BONE]
        m_b = mobility[:, _CHILD_OF_BONE]
        share_a = m_a / (m_a + m_b)
        out = p.copy()
        for _ in range(c.bone_passes):
            d = out[:, _CHILD_OF_BONE] - out[:, _PARENT_OF_BONE]  # (k, 24, 3)
            length = lastaxis.norm(d)
            ok = active & np.isfinite(length) & (length > 1e-6)
            # The divisor is a length > 1e-6 or 1: nothing to silence.
            corr = np.where(
                ok[..., None],
                (c.bone_stiffness * (length - target) / np.where(ok, length, 1.0))[..., None] * d,
                0.0,
            )
            delta = _AT_PARENT @ (share_a[..., None] * corr) - _AT_CHILD @ (
                (1 - share_a)[..., None] * corr
            )
            out = out + delta
        return out
