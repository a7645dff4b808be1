"""Rotation-matrix conversions the exporters need, vectorised over leading axes.

Matrices are active rotations ``R`` with ``p_parent = R @ p_local``: the columns of ``R`` are the
local axes written in the parent frame. Quaternions are ``(x, y, z, w)``
(:mod:`tracking.conventions`).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

FloatArray = npt.NDArray[np.float64]


def euler_xyz_deg(rot: FloatArray, out: FloatArray | None = None) -> FloatArray:
    """DTrack Euler angles ``(eta, theta, phi)`` in degrees of ``(..., 3, 3)`` matrices, written
    into ``out`` (``(..., 3)``) when given.

    Convention (protocols.md 1.4): ``R = Rx(eta) @ Ry(theta) @ Rz(phi)``, so
    ``theta = asin(R[0, 2])``, ``eta = atan2(-R[1, 2], R[2, 2])``,
    ``phi = atan2(-R[0, 1], R[0, 0])``. At the gimbal lock (``|R[0, 2]| = 1``) ``phi = 0`` and
    ``eta = atan2(R[2, 1], R[1, 1])``.
    """
    r = np.asarray(rot, dtype=np.float64)
    if out is None:
        out = np.empty((*r.shape[:-2], 3))
    # np.minimum/np.maximum: what np.clip gives (NaN included), at a fraction of its overhead.
    s = np.minimum(np.maximum(r[..., 0, 2], -1.0), 1.0)
    np.arcsin(s, out=out[..., 1])
    np.arctan2(-r[..., 1, 2], r[..., 2, 2], out=out[..., 0])
    np.arctan2(-r[..., 0, 1], r[..., 0, 0], out=out[..., 2])
    lock = np.abs(s) > 1.0 - 1e-12
    if np.count_nonzero(lock):
        out[lock, 0] = np.arctan2(r[lock][..., 2, 1], r[lock][..., 1, 1])
        out[lock, 2] = 0.0
    out *= 180.0 / np.pi
    return out


def matrix_from_euler_xyz_deg(angles: npt.ArrayLike) -> FloatArray:
    """Inverse of :func:`euler_xyz_deg`: ``Rx(eta) @ Ry(theta) @ Rz(phi)`` (scipy ``"XYZ"``)."""
    return np.asarray(Rotation.from_euler("XYZ", angles, degrees=True).as_matrix())


def quat_from_matrix(rot: FloatArray) -> FloatArray:
    """``(..., 4)`` unit quaternions ``(x, y, z, w)``, ``w >= 0``, of ``(..., 3, 3)`` matrices."""
    r = np.asarray(rot, dtype=np.float64)
    q = Rotation.from_matrix(r.reshape(-1, 3, 3)).as_quat()
    q = np.where(q[:, 3:4] < 0, -q, q)
    return q.reshape((*r.shape[:-2], 4))


def matrix_from_quat(quat: npt.ArrayLike) -> FloatArray:
    """``(..., 3, 3)`` matrices of ``(..., 4)`` quaternions ``(x, y, z, w)`` (normalised first)."""
    q = np.asarray(quat, dtype=np.float64)
    return np.asarray(Rotation.from_quat(q.reshape(-1, 4)).as_matrix()).reshape(
        (*q.shape[:-1], 3, 3)
    )
