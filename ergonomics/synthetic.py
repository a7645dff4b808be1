"""Synthetic skeletons with known joint angles, for tests, examples and the benchmark.

:func:`synthetic_positions` builds ``(T, 25, 3)`` Kinect v2 joint positions in the world frame
(+y up, floor at y = 0) by forward kinematics from a neutral standing posture. The posture
parameters are the angles :func:`ergonomics.angles.compute_angles` measures, constructed so that
each one is recovered exactly when it is varied alone (trunk flexion and lateral bending, neck
flexion and lateral bending and twist, upper-arm flexion or abduction, shoulder raise, elbow
flexion, wrist bend, knee flexion); the trunk twist, about the trunk line, is recovered exactly
at any flexion and lateral bending too.

Parameters broadcast over frames. A per-side parameter is a scalar (both sides), a ``(2,)``
pair ``(left, right)`` or a ``(T, 2)`` array. The person faces −z at ``yaw = 0``.
Segment lengths are for a 1.75 m stature and scale with ``stature_m``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from ergonomics._arrays import FloatArray
from tracking.body import N_JOINTS, Joint, JointSeries, TrackingState
from tracking.conventions import KINECT2_PERIOD_NS

# Segment lengths (m) at 1.75 m stature.
_PELVIS_TO_HIP = 0.03
_HIP_HALF = 0.09
_THIGH = 0.42
_SHANK = 0.42
_FOOT = 0.12
_SPINE_MID = 0.27
_SPINE_SHOULDER = 0.50
_NECK = 0.07
_HEAD = 0.12
_SHOULDER_HALF = 0.18
_UPPER_ARM = 0.29
_FOREARM = 0.26
_HAND = 0.07
_HAND_TIP = 0.08
_THUMB = 0.05
_ANKLE_CLEARANCE = 0.08
_KNEE_CLEARANCE = 0.05
_REFERENCE_STATURE = 1.75


def _per_frame(value: npt.ArrayLike, t: int) -> FloatArray:
    return np.broadcast_to(np.radians(np.asarray(value, dtype=np.float64)), (t,)).copy()


def _per_side(value: npt.ArrayLike, t: int) -> FloatArray:
    arr = np.radians(np.asarray(value, dtype=np.float64))
    if arr.ndim == 1 and arr.shape[0] == 2:
        arr = arr[None, :]
    return np.broadcast_to(
        arr.reshape(arr.shape + (1,) * (2 - arr.ndim)) if arr.ndim < 2 else arr, (t, 2)
    ).copy()


def _unit(v: FloatArray) -> FloatArray:
    return np.asarray(v / np.linalg.norm(v, axis=-1, keepdims=True))


def _perpendicular(a: FloatArray, prefer: FloatArray, fallback: FloatArray) -> FloatArray:
    """Unit vector ⟂ ``a`` towards ``prefer`` (or ``fallback`` where ``prefer`` ∥ ``a``)."""
    p = prefer - np.einsum("...i,...i->...", prefer, a)[..., None] * a
    q = fallback - np.einsum("...i,...i->...", fallback, a)[..., None] * a
    small = np.linalg.norm(p, axis=-1, keepdims=True) < 1e-6
    return _unit(np.where(small, q, p))


def synthetic_positions(
    frames: int = 1,
    *,
    trunk_flexion: npt.ArrayLike = 0.0,
    trunk_lateral: npt.ArrayLike = 0.0,
    trunk_twist: npt.ArrayLike = 0.0,
    neck_flexion: npt.ArrayLike = 0.0,
    neck_lateral: npt.ArrayLike = 0.0,
    upper_arm_flexion: npt.ArrayLike = 0.0,
    upper_arm_abduction: npt.ArrayLike = 0.0,
    shoulder_raise: npt.ArrayLike = 0.0,
    elbow_flexion: npt.ArrayLike = 0.0,
    wrist_bend: npt.ArrayLike = 0.0,
    hip_flexion: npt.ArrayLike = 0.0,
    knee_flexion: npt.ArrayLike = 0.0,
    yaw: npt.ArrayLike = 0.0,
    offset: npt.ArrayLike = (0.0, 0.0, 0.0),
    stature_m: float = _REFERENCE_STATURE,
) -> FloatArray:
    """``(frames, 25, 3)`` positions in metres for the given angles in degrees.

    ``hip_flexion`` swings the thigh forward, ``knee_flexion`` the shank back from the thigh;
    the whole body is then lifted so the lowest ankle (or a knee on the floor) rests on y = 0.
    ``offset`` ``(3,)`` or ``(T, 3)`` moves the body horizontally (its y is ignored).
    """
    t = int(frames)
    s = float(stature_m) / _REFERENCE_STATURE
    up = np.broadcast_to(np.array([0.0, 1.0, 0.0]), (t, 3))
    gam = _per_frame(yaw, t)
    right = np.stack([np.cos(gam), np.zeros(t), -np.sin(gam)], axis=-1)
    fwd = np.cross(up, right)
    pos = np.zeros((t, N_JOINTS, 3))

    # Trunk axis: flexion forward in the sagittal plane, lateral bending out of it (trunk.py).
    th, ph = _per_frame(trunk_flexion, t), _per_frame(trunk_lateral, t)
    axis = (np.cos(ph) * np.cos(th))[:, None] * up + (np.cos(ph) * np.sin(th))[:, None] * fwd
    axis = axis + np.sin(ph)[:, None] * right
    r0 = _perpendicular(axis, right, fwd)
    psi = _per_frame(trunk_twist, t)[:, None]
    t_right = np.cos(psi) * r0 + np.sin(psi) * np.cross(axis, r0)
    t_fwd = np.cross(axis, t_right)

    base = np.zeros((t, 3))
    pos[:, Joint.SpineBase] = base
    pos[:, Joint.HipLeft] = base - _HIP_HALF * s * right - _PELVIS_TO_HIP * s * up
    pos[:, Joint.HipRight] = base + _HIP_HALF * s * right - _PELVIS_TO_HIP * s * up
    pos[:, Joint.SpineMid] = base + _SPINE_MID * s * axis
    ss = base + _SPINE_SHOULDER * s * axis
    pos[:, Joint.SpineShoulder] = ss
    neck = ss + _NECK * s * axis
    pos[:, Joint.Neck] = neck
    nf, nl = _per_frame(neck_flexion, t), _per_frame(neck_lateral, t)
    n_dir = (np.cos(nl) * np.sin(nf))[:, None] * t_fwd + (np.cos(nl) * np.cos(nf))[:, None] * axis
    n_dir = n_dir + np.sin(nl)[:, None] * t_right
    pos[:, Joint.Head] = neck + _HEAD * s * n_dir

    arm = {
        0: (
            Joint.ShoulderLeft,
            Joint.ElbowLeft,
            Joint.WristLeft,
            Joint.HandLeft,
            Joint.HandTipLeft,
            Joint.ThumbLeft,
        ),
        1: (
            Joint.ShoulderRight,
            Joint.ElbowRight,
            Joint.WristRight,
            Joint.HandRight,
            Joint.HandTipRight,
            Joint.ThumbRight,
        ),
    }
    flex, abd = _per_side(upper_arm_flexion, t), _per_side(upper_arm_abduction, t)
    rho, elb, wb = (
        _per_side(shoulder_raise, t),
        _per_side(elbow_flexion, t),
        _per_side(wrist_bend, t),
    )
    for side, (j_sh, j_el, j_wr, j_ha, j_tip, j_th) in arm.items():
        lateral = t_right if side == 1 else -t_right

        def c(x: FloatArray, side: int = side) -> FloatArray:
            return x[:, side][:, None]  # one side's column of a (T, 2) parameter

        sh = ss + _SHOULDER_HALF * s * (np.cos(c(rho)) * lateral + np.sin(c(rho)) * axis)
        a = np.cos(c(abd)) * (-np.cos(c(flex)) * axis + np.sin(c(flex)) * t_fwd)
        a = _unit(a + np.sin(c(abd)) * lateral)
        p = _perpendicular(a, t_fwd, axis)
        b = np.cos(c(elb)) * a + np.sin(c(elb)) * p
        q = -np.sin(c(elb)) * a + np.cos(c(elb)) * p
        h = np.cos(c(wb)) * b + np.sin(c(wb)) * q
        el = sh + _UPPER_ARM * s * a
        wr = el + _FOREARM * s * b
        pos[:, j_sh], pos[:, j_el], pos[:, j_wr] = sh, el, wr
        pos[:, j_ha] = wr + _HAND * s * h
        pos[:, j_tip] = wr + (_HAND + _HAND_TIP) * s * h
        pos[:, j_th] = wr + _THUMB * s * _unit(h + np.cross(a, p) * (1 if side else -1))

    hip_f, knee_f = _per_side(hip_flexion, t), _per_side(knee_flexion, t)
    legs = {
        0: (Joint.HipLeft, Joint.KneeLeft, Joint.AnkleLeft, Joint.FootLeft),
        1: (Joint.HipRight, Joint.KneeRight, Joint.AnkleRight, Joint.FootRight),
    }
    for side, (j_hip, j_knee, j_ankle, j_foot) in legs.items():
        hf, kf = hip_f[:, side][:, None], knee_f[:, side][:, None]
        thigh = -np.cos(hf) * up + np.sin(hf) * fwd
        shank = -np.cos(hf - kf) * up + np.sin(hf - kf) * fwd
        knee = pos[:, j_hip] + _THIGH * s * thigh
        ankle = knee + _SHANK * s * shank
        pos[:, j_knee], pos[:, j_ankle] = knee, ankle
        pos[:, j_foot] = ankle + _FOOT * s * fwd - 0.05 * s * up

    # Stand on the floor: the lowest ankle, or a knee resting on the floor.
    lowest = np.minimum(
        pos[:, [Joint.AnkleLeft, Joint.AnkleRight], 1].min(axis=1) - _ANKLE_CLEARANCE * s,
        pos[:, [Joint.KneeLeft, Joint.KneeRight], 1].min(axis=1) - _KNEE_CLEARANCE * s,
    )
    shift = np.broadcast_to(np.asarray(offset, dtype=np.float64), (t, 3)).copy()
    shift[:, 1] = -lowest
    return np.asarray(pos + shift[:, None, :])


def neck_orientations(frames: int, neck_twist: npt.ArrayLike = 0.0) -> FloatArray:
    """``(frames, 25, 4)`` orientations: identity at SpineShoulder, a twist about the bone axis
    (``y``) at Neck, ``NaN`` elsewhere (as the SDK gives none for leaf joints)."""
    t = int(frames)
    half = _per_frame(neck_twist, t) / 2.0
    ori = np.full((t, N_JOINTS, 4), np.nan)
    ori[:, Joint.SpineShoulder] = (0.0, 0.0, 0.0, 1.0)
    ori[:, Joint.Neck] = np.stack([np.zeros(t), np.sin(half), np.zeros(t), np.cos(half)], axis=-1)
    return ori


def synthetic_series(
    frames: int = 1,
    *,
    period_ns: int = KINECT2_PERIOD_NS,
    missing: Sequence[Joint] = (),
    neck_twist: npt.ArrayLike = 0.0,
    **angles: npt.ArrayLike,
) -> JointSeries:
    """A :class:`JointSeries` of :func:`synthetic_positions` at 30 Hz (all joints Tracked).

    ``missing`` joints are NotTracked with ``NaN`` positions in every frame.
    """
    pos = synthetic_positions(frames, **angles)  # type: ignore[arg-type]
    states = np.full((frames, N_JOINTS), TrackingState.Tracked, dtype=np.uint8)
    for j in missing:
        pos[:, j] = np.nan
        states[:, j] = TrackingState.NotTracked
    return JointSeries(
        timestamp_ns=np.arange(frames, dtype=np.int64) * int(period_ns),
        positions=pos,
        states=states,
        orientations=neck_orientations(frames, neck_twist),
    )
