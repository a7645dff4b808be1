"""Quality weights of a view: the paper's per-body heuristics (eqs. 1-3) and ours, per joint.

The paper (Otto et al., "Towards ubiquitous tracking", section 4.2.5) gives every skeleton of
every sensor one weight built from three measures:

* eq. (1), distance: ``w(d) = 1 - (d - 2.5 m)^2`` for ``1.5 m < d <= 3.5 m``, else 0, with
  ``d`` the distance from the sensor to the user's neck joint;
* eq. (2), rotation: ``w(phi) = 1 - |phi| / 30 deg`` for ``|phi| <= 30 deg``, else 0, with
  ``phi`` the user's rotation about the vertical away from facing the sensor; every rear view
  weighs zero;
* eq. (3), lateral frustum: ``w(alpha) = 1 - |alpha| / 25 deg`` for ``|alpha| <= 25 deg``, else
  0, with ``alpha`` the horizontal angle of the centre-axis joints in the camera frame.

The paper does not write out how the three combine; a weight of zero from any one of them
must silence the view ("we propose zero weight if ..."), so :func:`paper_body_weight` takes
their product. The paper's outlook asks for "more fine-grained weighting, e.g. on a per-joint
or per-bone level"; :func:`joint_weights` is that: the same three ideas evaluated per joint
and softened so that no view is thrown away outright, times the joint's tracking state and
confidence, and occlusion evidence (see ``docs/fusion.md``).

All angles in radians, distances in metres. Every function is vectorised over leading axes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from tracking import lastaxis
from tracking.body import CENTER_JOINTS, JOINT_GROUPS, N_JOINTS, Joint

FloatArray = npt.NDArray[np.float64]

#: Eq. (1): the most reliable distance and the half-width of the accepted band (m).
BEST_DISTANCE_M: Final = 2.5
DISTANCE_BAND_M: Final = 1.0
#: Eq. (2): the largest user rotation for reliably tracked limbs.
MAX_ROTATION_RAD: Final = float(np.radians(30.0))
#: Eq. (3): half of the 50 deg lateral frustum.
MAX_LATERAL_RAD: Final = float(np.radians(25.0))
#: Kinect v2 depth camera half field of view (horizontal, vertical) and tracking range.
HALF_FOV_RAD: Final = (float(np.radians(70.6 / 2)), float(np.radians(60.0 / 2)))
RANGE_M: Final = (0.5, 4.5)

_CENTER: Final = np.array([int(j) for j in CENTER_JOINTS])


def distance_weight(d: npt.ArrayLike) -> FloatArray:
    """Eq. (1): ``1 - (d - 2.5)^2`` on ``(1.5, 3.5]`` metres, 0 elsewhere (and for NaN)."""
    d = np.asarray(d, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        inside = (d > BEST_DISTANCE_M - DISTANCE_BAND_M) & (d <= BEST_DISTANCE_M + DISTANCE_BAND_M)
        return np.where(inside, 1.0 - (d - BEST_DISTANCE_M) ** 2, 0.0)


def rotation_weight(phi: npt.ArrayLike, rear: npt.ArrayLike | None = None) -> FloatArray:
    """Eq. (2): ``1 - |phi| / 30 deg`` for ``|phi| <= 30 deg``, else 0; ``rear`` views weigh 0."""
    phi = np.abs(np.asarray(phi, dtype=np.float64))
    with np.errstate(invalid="ignore"):
        w = np.where(phi <= MAX_ROTATION_RAD, 1.0 - phi / MAX_ROTATION_RAD, 0.0)
    if rear is not None:
        w = np.where(np.asarray(rear, dtype=bool), 0.0, w)
    return np.asarray(w)


def lateral_weight(alpha: npt.ArrayLike) -> FloatArray:
    """Eq. (3): ``1 - |alpha| / 25 deg`` for ``|alpha| <= 25 deg``, else 0 (and for NaN)."""
    alpha = np.abs(np.asarray(alpha, dtype=np.float64))
    with np.errstate(invalid="ignore"):
        return np.where(alpha <= MAX_LATERAL_RAD, 1.0 - alpha / MAX_LATERAL_RAD, 0.0)


def horizontal_angle(p_cam: npt.ArrayLike) -> FloatArray:
    """``(...)`` horizontal angle (rad) of camera-space points ``(..., 3)`` off the optical
    axis, ``atan2(x, z)`` (positive towards the sensor's left, ``+x``)."""
    p = np.asarray(p_cam, dtype=np.float64)
    return np.asarray(np.arctan2(p[..., 0], p[..., 2]))


def vertical_angle(p_cam: npt.ArrayLike) -> FloatArray:
    """``(...)`` vertical angle (rad) of camera-space points ``(..., 3)``, ``atan2(y, z)``."""
    p = np.asarray(p_cam, dtype=np.float64)
    return np.asarray(np.arctan2(p[..., 1], p[..., 2]))


def body_lateral_angle(p_cam: npt.ArrayLike) -> FloatArray:
    """``(...)`` eq. (3)'s ``alpha`` of bodies ``(..., 25, 3)``: the largest ``|alpha|`` of the
    centre-axis joints (all of them must stay inside the 50 deg frustum); NaN joints are
    skipped, a body with none gives NaN."""
    a = np.abs(horizontal_angle(np.asarray(p_cam)[..., _CENTER, :]))
    with np.errstate(invalid="ignore"):
        worst = np.where(np.isnan(a), -np.inf, a).max(axis=-1)
    return np.asarray(np.where(np.isfinite(worst), worst, np.nan))


def paper_body_weight(
    d: npt.ArrayLike, phi: npt.ArrayLike, alpha: npt.ArrayLike, rear: npt.ArrayLike
) -> FloatArray:
    """The paper's weight of one skeleton: eq. (1) x eq. (2) x eq. (3), shapes broadcast.

    ``d`` neck distance (m), ``phi`` user rotation (rad), ``alpha`` from
    :func:`body_lateral_angle` (rad), ``rear`` the front/rear decision (rear weighs zero).
    """
    return np.asarray(distance_weight(d) * rotation_weight(phi, rear) * lateral_weight(alpha))


def soft_body_weight(
    d: npt.ArrayLike, phi: npt.ArrayLike, alpha: npt.ArrayLike, rear: npt.ArrayLike
) -> FloatArray:
    """A continuation of the paper's weight beyond its cut-offs, used only as the fallback when
    every view of a person weighs zero: the same shapes stretched to the tracking range
    (0.5-4.5 m), a quarter turn and the full field of view; rear views still weigh zero."""
    d = np.asarray(d, dtype=np.float64)
    phi = np.abs(np.asarray(phi, dtype=np.float64))
    alpha = np.abs(np.asarray(alpha, dtype=np.float64))
    with np.errstate(invalid="ignore"):
        wd = np.clip(1.0 - ((d - BEST_DISTANCE_M) / 2.0) ** 2, 0.0, 1.0)
        wphi = np.clip(1.0 - phi / (np.pi / 2), 0.0, 1.0)
        walpha = np.clip(1.0 - alpha / HALF_FOV_RAD[0], 0.0, 1.0)
    w = np.nan_to_num(wd * wphi * walpha)
    return np.asarray(np.where(np.asarray(rear, dtype=bool), 0.0, w))


def _group_of_joint() -> npt.NDArray[np.int64]:
    """``(25,)`` 0 torso, 1 arms, 2 hands, 3 legs (see :data:`JOINT_GROUPS`)."""
    out = np.zeros(N_JOINTS, dtype=np.int64)
    for g, name in enumerate(("torso", "arms", "hands", "legs")):
        for j in JOINT_GROUPS[name]:
            out[int(j)] = g
    return out


GROUP: Final = _group_of_joint()


@dataclass(frozen=True)
class JointWeightConfig:
    """Parameters of our per-joint weights (:func:`joint_weights`).

    Attributes
    ----------
    distance_gain
        Noise growth away from 2.5 m: the variance factor is ``(1 + g (d - 2.5)^2)^2``
        (eq. (1)'s peak, kept as a smooth inverse-variance weight instead of a cut-off).
    side_gain
        Per joint group (torso, arms, hands, legs): how much the error grows in a side view,
        ``sigma ~ 1 + k |sin phi|``; limbs suffer more than the torso (eq. (2)'s argument:
        limbs are reliable up to 30 deg). Halved from (0.5, 1, 1, 0.8) on the simulator
        (workshop-6 seeds 2-4, see ``docs/fusion.md``): a side view's error grows less than
        those factors said, and discounting it threw information away.
    rear_factor
        Per group: weight of an (un-mirrored) rear view relative to a front view. The paper
        drops rear views; once un-mirrored, the visible joints of a rear view are nearly as
        good as a front view's (the hidden ones are Inferred and weighed down by their state),
        so we keep the torso of a rear view at 0.9 and its limbs lower (raised from (0.8, 0.3,
        0.2, 0.5) on the simulator, seeds 2-4; the simulator's rear views are as good as its
        front views but for the limb degradation, a real Kinect's may be worse: to re-check on
        real rear views with ground truth).
    inferred
        Weight of an Inferred joint relative to a Tracked one (NotTracked weighs zero).
    edge_margin_rad
        Width of the band inside the frustum's edges over which a joint's weight falls to its
        floor (eq. (3)'s idea applied to every joint's own position).
    edge_floor
        Weight of a joint right at the edge of the field of view.
    occluded_factor
        Weight factor of a joint whose line of sight passes through another person's torso.
    residual_m
        Scale of the robust re-weighting against the other views' consensus (Cauchy weight
        ``1 / (1 + (r / s)^2)``): a guard against gross outliers (a joint a quarter metre off
        the others). Measured on the simulator (workshop-6, seeds 2-5): a tight scale (40 mm)
        *costs* accuracy, with two or three views that disagree by a few cm it leans on
        whichever is heavier (0.4-0.6 mm MPJPE and 3-6 points of coverage); 0.25 m was as good
        as no re-weighting at all.
    """

    distance_gain: float = 0.25
    side_gain: tuple[float, float, float, float] = (0.25, 0.5, 0.5, 0.4)
    rear_factor: tuple[float, float, float, float] = (0.9, 0.5, 0.4, 0.7)
    inferred: float = 0.08
    edge_margin_rad: float = float(np.radians(10.0))
    edge_floor: float = 0.1
    occluded_factor: float = 0.2
    residual_m: float = 0.25


def joint_weights(
    p_cam: FloatArray,
    states: npt.NDArray[np.uint8],
    confidence: FloatArray,
    phi: FloatArray,
    rear: npt.NDArray[np.bool_],
    config: JointWeightConfig,
) -> FloatArray:
    """Our per-joint weights before occlusion and consensus evidence.

    Parameters
    ----------
    p_cam : (..., 25, 3)
        Joint positions in the camera frame (m), NaN where missing.
    states : (..., 25)
        Tracking states; confidence ``(..., 25)`` in [0, 1] multiplies in.
    phi, rear : (...)
        User rotation (rad) and the rear decision of each view.

    Returns
    -------
    (..., 25) weights >= 0, zero where the joint has no position.
    """
    d = lastaxis.norm(p_cam)
    w = 1.0 / (1.0 + config.distance_gain * (d - BEST_DISTANCE_M) ** 2) ** 2
    out_of_range = (d < RANGE_M[0]) | (d > RANGE_M[1])
    side = np.abs(np.sin(phi))[..., None]
    w = w / (1.0 + np.asarray(config.side_gain)[GROUP] * side) ** 2
    w = np.where(rear[..., None], w * np.asarray(config.rear_factor)[GROUP], w)
    state_w = np.array([0.0, config.inferred, 1.0])[np.minimum(states, 2)]
    w = w * state_w * confidence
    # Eq. (3) per joint: fall to edge_floor over a margin inside the field of view, 0 outside.
    ax = HALF_FOV_RAD[0] - np.abs(horizontal_angle(p_cam))
    ay = HALF_FOV_RAD[1] - np.abs(vertical_angle(p_cam))
    edge = np.minimum(ax, ay) / config.edge_margin_rad
    frustum = np.where(
        edge < 0, 0.0, config.edge_floor + (1 - config.edge_floor) * np.clip(edge, 0, 1)
    )
    w = w * frustum
    return np.asarray(np.where(out_of_range | ~np.isfinite(w), 0.0, w))


def neck_distance(p_cam: FloatArray) -> FloatArray:
    """``(...)`` eq. (1)'s ``d``: distance (m) from the sensor to the neck joint of bodies
    ``(..., 25, 3)`` in camera space."""
    return np.asarray(lastaxis.norm(p_cam[..., int(Joint.Neck), :]))


@dataclass(frozen=True)
class Views:
    """Every sensor's view of every person at one instant (``S`` sensors, ``P`` persons).

    ``present`` (S, P); ``world`` / ``cam`` (S, P, 25, 3) positions (m), NaN where missing;
    ``states`` / ``confidence`` (S, P, 25); ``orientations`` (S, P, 25, 4) world;
    ``rear`` (S, P); ``d`` (S, P) neck distance (eq. 1); ``phi`` (S, P) user rotation (eq. 2);
    ``alpha`` (S, P) centre-axis lateral angle (eq. 3); ``camera`` (S, 3) camera centres.
    """

    present: npt.NDArray[np.bool_]
    world: FloatArray
    cam: FloatArray
    states: npt.NDArray[np.uint8]
    confidence: FloatArray
    orientations: FloatArray
    rear: npt.NDArray[np.bool_]
    d: FloatArray
    phi: FloatArray
    alpha: FloatArray
    camera: FloatArray


def occlusion_factor(
    views: Views, torsos: FloatArray, factor: float, radius_m: float = 0.18
) -> FloatArray:
    """``(S, ..., P, 25)`` weight factor: ``factor`` where the line of sight from the camera to
    a joint passes within ``radius_m`` of another person's torso segment (SpineBase-Neck) lying
    in front of the joint, else 1.

    ``torsos`` (..., P, 2, 3): each person's torso ends (NaN for slots without a person), the
    leading ``(...)`` those of ``views.world`` (S, ..., P, 25, 3) after the sensor axis (live:
    none; batch: time). Live, the persons' current fused skeletons are not known yet, so the
    engine passes the last ones.
    """
    lead = views.world.ndim - 4  # axes between the sensors and the persons
    c = views.camera.reshape(views.camera.shape[0], *([1] * (lead + 3)), 3)
    x = views.world[..., None, :]  # (S, ..., P, 25, 1, 3)
    a = torsos[None, ..., None, None, :, 0, :]  # (1, ..., 1, 1, Q, 3)
    b = torsos[None, ..., None, None, :, 1, :]
    u = x - c
    v = b - a
    w0 = c - a
    # Closest points of the segments c + s u and a + t v (s, t in [0, 1]).
    uu = lastaxis.dot(u, u)
    vv = lastaxis.dot(v, v)
    uv = lastaxis.dot(u, v)
    uw = lastaxis.dot(u, w0)
    vw = lastaxis.dot(v, w0)
    den = uu * vv - uv * uv
    with np.errstate(invalid="ignore", divide="ignore"):
        s = np.clip(np.where(den > 1e-12, (uv * vw - vv * uw) / den, 0.0), 0.0, 1.0)
        t = np.clip(np.where(vv > 1e-12, (uv * s + vw) / vv, 0.0), 0.0, 1.0)
        s = np.clip(np.where(uu > 1e-12, (uv * t - uw) / uu, 0.0), 0.0, 1.0)
        # w0 + s u - t v, component by component (no (..., 1) broadcasts).
        g = [w0[..., i] + s * u[..., i] - t * v[..., i] for i in range(3)]
        gap = np.sqrt((g[0] * g[0] + g[1] * g[1]) + g[2] * g[2])
        # In front of the joint: the closest point is short of the joint by more than a torso.
        dist_joint = np.sqrt(uu)
        in_front = s * dist_joint < dist_joint - radius_m
        hit = (gap < radius_m) & in_front
    p_n = torsos.shape[-3]
    hit = hit & ~np.eye(p_n, dtype=bool)[:, None, :]  # a person does not hide itself
    return np.asarray(np.where(hit.any(axis=-1), factor, 1.0))


def robust_reweight(
    positions: FloatArray, weights: FloatArray, scale_m: float, passes: int = 2
) -> FloatArray:
    """Cauchy re-weighting against the consensus: ``passes`` times, the weighted mean of the
    views ``positions`` (S, ..., 3) is formed and each view's weight ``(S, ...)`` multiplied by
    ``1 / (1 + (r / scale_m)^2)`` of its distance ``r`` to it (iteratively re-weighted least
    squares for a Cauchy loss)."""
    ok = np.asarray(lastaxis.all_finite(positions))
    p = np.where(ok[..., None], positions, 0.0)
    base = np.where(ok, weights, 0.0)
    w = base
    for _ in range(passes):
        total = w.sum(axis=0)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = (w[..., None] * p).sum(axis=0) / total[..., None]
        r = p - mean[None]
        r2 = lastaxis.dot(r, r)
        w = base / (1.0 + np.where(np.isnan(r2), 0.0, r2) / scale_m**2)
    return np.asarray(w)
