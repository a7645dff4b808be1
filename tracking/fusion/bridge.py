"""Bridging hidden joints along the kinematic body: a joint no view places, from its neighbour.

Where the smoother has no estimate of a joint (no view has carried it for longer than its
uncertainty allows: an ankle behind the car, the far arm in a side view) but has one of a
neighbour in the skeleton (its parent or a child), the joint is put at its bone's length
from that neighbour, in the direction the bone had when both its joints were last and next
estimated, interpolated between the two in the person's own frame (heading about the
vertical, so that a person who turns meanwhile turns the bone along). Bridging spreads
outwards from what is estimated, so a hidden forearm follows a bridged upper arm and a
hidden pelvis the spine above it. A gap is bridged only where it is at most ``max_gap_s``
long, and from one side alone (a view entry or exit) only up to ``max_hold_s`` from that
side.

The direction is interpolated as a normalised linear blend of the two unit vectors (within a
few per cent of the great-circle arc for the angles one bone turns in a gap). A bridged
joint's standard deviation is its bridged neighbour's (if any) plus ``sigma0 + sigma_rate``
times the time to the nearer end of its bone's gap: the per-coordinate RMS error of bridged
joints on the simulator (``workshop-6``, development seeds 1-3) was 37 mm within 0.1 s of an
end, 81 mm at 0.1-0.3 s, 142 mm at 0.3-0.6 s, 198 mm at 0.6-1 s. The default offline path
(:func:`~tracking.fusion.offline.fuse_offline` ``bridging``) bridges gaps up to 0.5 s and
holds 0.1 s: longer bridging gained little more coverage for several mm of MPJPE, and even
the truth at a gap's ends does not carry much further (the benchmark's ``ours_long_bridge``
and ``oracle_bridge_truth``, ``docs/fusion.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from tracking import lastaxis
from tracking.body import BONES, Joint

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

_SL, _SR = int(Joint.ShoulderLeft), int(Joint.ShoulderRight)
_HL, _HR = int(Joint.HipLeft), int(Joint.HipRight)


@dataclass(frozen=True)
class BridgeConfig:
    """``max_gap_s``: the longest gap bridged from both sides; ``max_hold_s``: how far a bone's
    direction is held from one side only; ``sigma0`` (m) and ``sigma_rate`` (m/s): the
    reported standard deviation of a bridged joint, growing with the time to its gap's nearer
    end."""

    max_gap_s: float = 0.5
    max_hold_s: float = 0.1
    sigma0: float = 0.035
    sigma_rate: float = 0.2


@dataclass(frozen=True)
class Bridged:
    """``positions`` (T, P, 25, 3) with the bridged joints filled in; ``bridged`` (T, P, 25)
    which ones were; ``sigma`` (T, P, 25) their standard deviation (m; NaN elsewhere)."""

    positions: FloatArray
    bridged: BoolArray
    sigma: FloatArray


def heading(positions: FloatArray) -> FloatArray:
    """``(T, P)`` each person's heading (rad about ``+y``) from the shoulder and hip lines of
    skeletons ``(T, P, 25, 3)``; where neither line is there, the nearest instant's (NaN if
    none)."""
    p = np.asarray(positions, dtype=np.float64)
    v = np.nan_to_num(p[..., _SL, :] - p[..., _SR, :]) + np.nan_to_num(
        p[..., _HL, :] - p[..., _HR, :]
    )
    angle = np.arctan2(v[..., 2], v[..., 0])
    known = (v[..., 0] ** 2 + v[..., 2] ** 2) > 1e-12
    return _nearest(np.where(known, angle, np.nan))


def _nearest(x: FloatArray) -> FloatArray:
    """``(T, P)``: each NaN replaced by the value at the nearest instant that has one."""
    t_n = x.shape[0]
    idx = np.arange(t_n)[:, None]
    known = np.isfinite(x)
    prev = np.maximum.accumulate(np.where(known, idx, -1), axis=0)
    nxt = np.minimum.accumulate(np.where(known, idx, t_n)[::-1], axis=0)[::-1]
    d_prev = np.where(prev >= 0, idx - prev, t_n + 1)
    d_next = np.where(nxt < t_n, nxt - idx, t_n + 1)
    pick = np.clip(np.where(d_prev <= d_next, prev, nxt), 0, max(t_n - 1, 0))
    out = np.take_along_axis(x, pick, axis=0)
    return np.asarray(np.where(np.minimum(d_prev, d_next) <= t_n, out, np.nan))


def _rotate_y(v: FloatArray, angle: FloatArray) -> FloatArray:
    """``(..., 3)`` vectors turned by ``angle`` (...) about ``+y`` (x towards z)."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.empty(v.shape)
    out[..., 0] = c * v[..., 0] - s * v[..., 2]
    out[..., 1] = v[..., 1]
    out[..., 2] = s * v[..., 0] + c * v[..., 2]
    return out


def bridge(
    positions: FloatArray,
    present: BoolArray,
    bones: FloatArray,
    dt_s: float,
    config: BridgeConfig | None = None,
) -> Bridged:
    """Bridge the hidden joints of skeletons ``(T, P, 25, 3)`` (NaN: no estimate) at the
    instants ``present`` ``(T, P)``, with the persons' bone lengths ``(P, 24)`` (m), instants
    ``dt_s`` apart (module docstring)."""
    c = config or BridgeConfig()
    x = np.array(positions, dtype=np.float64, copy=True)
    t_n, p_n = x.shape[:2]
    bridged = np.zeros(x.shape[:-1], dtype=bool)
    sigma = np.full(x.shape[:-1], np.nan)
    if t_n == 0 or p_n == 0:
        return Bridged(x, bridged, sigma)
    fin_all = lastaxis.all_finite(x)  # (T, P, 25)
    # Only the instants with a person present and a joint missing can change: the spreading
    # below works on those rows alone, whole bones at a time.
    tt, pp = np.nonzero(np.asarray(present, dtype=bool) & ~fin_all.all(axis=-1))
    if tt.size == 0:
        return Bridged(x, bridged, sigma)
    yaw = heading(x)
    max_gap = c.max_gap_s / dt_s
    max_hold = c.max_hold_s / dt_s
    # Each bone's unit direction in the person's frame, where both its joints are estimated.
    d = x[:, :, BONES[:, 1]] - x[:, :, BONES[:, 0]]  # (T, P, 24, 3)
    n = lastaxis.norm(d)
    known = np.isfinite(n) & (n > 1e-9)
    with np.errstate(invalid="ignore", divide="ignore"):
        local = _rotate_y(d / n[..., None], -np.nan_to_num(yaw)[..., None])
    idx = np.arange(t_n)[:, None, None]
    prev = np.maximum.accumulate(np.where(known, idx, -1), axis=0)[tt, pp]  # (N, 24)
    nxt = np.minimum.accumulate(np.where(known, idx, t_n)[::-1], axis=0)[::-1][tt, pp]
    has_prev, has_next = prev >= 0, nxt < t_n
    gap = np.where(has_prev & has_next, nxt - prev, np.inf)
    to_prev = np.where(has_prev, tt[:, None] - prev, np.inf)
    to_next = np.where(has_next, nxt - tt[:, None], np.inf)
    both = gap <= max_gap
    one = ~both & (np.minimum(to_prev, to_next) <= max_hold)
    b_all = np.arange(len(BONES))[None]
    u_prev = local[np.clip(prev, 0, t_n - 1), pp[:, None], b_all]  # (N, 24, 3)
    u_next = local[np.clip(nxt, 0, t_n - 1), pp[:, None], b_all]
    with np.errstate(invalid="ignore", divide="ignore"):
        f = np.where(both, to_prev / gap, 0.0)[..., None]
    blend = np.where(
        both[..., None],
        (1 - f) * u_prev + f * u_next,
        np.where((to_prev <= to_next)[..., None], u_prev, u_next),
    )
    bl = lastaxis.norm(blend)
    length = np.asarray(bones, dtype=np.float64)[pp]  # (N, 24)
    can = (both | one) & np.isfinite(bl) & (bl > 1e-6) & np.isfinite(length)
    with np.errstate(invalid="ignore", divide="ignore"):
        world_dir = _rotate_y(blend / bl[..., None], np.nan_to_num(yaw)[tt, pp][:, None])
    step = length[..., None] * world_dir  # (N, 24, 3): parent -> child
    near = np.minimum(to_prev, to_next) * dt_s
    xr = x[tt, pp]  # (N, 25, 3)
    fin = fin_all[tt, pp]
    br = np.zeros(fin.shape, dtype=bool)
    sr = np.full(fin.shape, np.nan)
    # Outwards from whatever is estimated, along the bones in either direction: a hidden
    # pelvis from the spine above it, a hidden foot from its ankle. Bones in their order,
    # the parent side first, each sweep seeing what the earlier bones put.
    for _ in range(len(BONES)):
        grew = False
        for b, (q, j) in enumerate(BONES.tolist()):
            for src, dst, sign in ((q, j, 1.0), (j, q, -1.0)):
                rows = np.flatnonzero(can[:, b] & fin[:, src] & ~fin[:, dst])
                if rows.size == 0:
                    continue
                xr[rows, dst] = xr[rows, src] + sign * step[rows, b]
                fin[rows, dst] = True
                br[rows, dst] = True
                s_src = np.where(br[rows, src], sr[rows, src], 0.0)
                sr[rows, dst] = s_src + c.sigma0 + c.sigma_rate * near[rows, b]
                grew = True
        if not grew:
            break
    x[tt, pp] = xr
    bridged[tt, pp] = br
    sigma[tt, pp] = sr
    return Bridged(x, bridged, sigma)
