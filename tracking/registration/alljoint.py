"""All-joint registration: every joint's time correspondences, front/rear handled, robust.

The neck (and the centre-axis joints) trace a path; when that path is a vertical line or a
spot, as in squats on the spot, it does not fix the rotation about itself, however many
samples there are. The limbs do: at every instant the body spans a volume (shoulders, hands,
knees, feet), so every joint Tracked in both views at the same instant is a correspondence,
and the pose is fixed by a single stance.

Front/rear: the Kinect v2 SDK reports a person seen from behind as if seen from the front,
with left and right exchanged (the paper, 4.3); the Azure body tracker does not, but a
recording may hold either. Per sample the labelling of b that agrees better with a under the
current pose (as given, or left/right exchanged by :data:`~tracking.body.MIRROR`) is used; the
decision is taken on the sum of robust residuals of the joints Tracked in both views, and
iterated with the fit.

Fit: Tukey-biweight IRLS of all correspondences from a fitted start (the centre-axis fit; a
start is needed for the front/rear decision anyway, so no RANSAC), each row weighted by the
product of the two joints' confidences and the caller's per-sample weight (0 leaves a sample
out: held-out blocks, bootstrap resampling).

Least-squares twin (:func:`least_squares_twin`): the same correspondences, every one weighted
alike, one closed-form fit. Where the two cameras' body models place joints systematically
differently, the robust and the least-squares fit settle on different poses; the difference
is a property of the data, not of the sample (it does not shrink with resampling), and it is
reported as part of the pose's uncertainty (:mod:`~tracking.registration.uncertainty`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from tracking.body import MIRROR, TrackingState
from tracking.registration.pairing import Pairs
from tracking.registration.rigid import (
    MIN_POINTS,
    TUKEY_C,
    FitFailed,
    Model,
    RigidFit,
    apply,
    fit,
)

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

#: Residual scale (m) of the front/rear decision: a joint further off counts this much.
SWAP_CAP_M: Final = 0.25
#: Fit / relabel rounds.
ROUNDS: Final = 2


@dataclass(frozen=True)
class JointCorrespondences:
    """Every joint Tracked in both views at a paired instant: ``src`` (b) and ``dst`` (a)
    ``(M, 3)`` m in the fit's frames, ``sample`` ``(M,)`` index into the pairs, ``joint``
    ``(M,)`` joint index of a, ``weight`` ``(M,)`` product of the two confidences;
    ``mirrored`` ``(N,)`` samples whose b was relabelled left/right."""

    src: FloatArray
    dst: FloatArray
    sample: IntArray
    joint: IntArray
    weight: FloatArray
    mirrored: npt.NDArray[np.bool_]

    def __len__(self) -> int:
        return int(self.src.shape[0])


def _stack(
    pa: FloatArray, pb: FloatArray, ok: npt.NDArray[np.bool_], wa: FloatArray, wb: FloatArray
) -> tuple[FloatArray, FloatArray, IntArray, IntArray, FloatArray]:
    s_idx, j_idx = np.nonzero(ok)
    return pb[s_idx, j_idx], pa[s_idx, j_idx], s_idx, j_idx, wa[s_idx, j_idx] * wb[s_idx, j_idx]


def _tracked(pairs: Pairs, side: str) -> npt.NDArray[np.bool_]:
    p = pairs.a if side == "a" else pairs.b
    states = pairs.states_a if side == "a" else pairs.states_b
    ok = np.isfinite(p).all(axis=2)
    if states is not None:
        ok &= states == TrackingState.Tracked
    return np.asarray(ok)


def joint_correspondences(
    pairs: Pairs,
    to_a: FloatArray,
    to_b: FloatArray,
    b_to_a: FloatArray | None = None,
) -> JointCorrespondences:
    """All joints' correspondences of ``pairs`` in the frames ``to_a`` / ``to_b`` ``(4, 4)``
    map the cameras to; with ``b_to_a`` (a pose between those frames) each sample's b is
    relabelled left/right where that agrees better with a (module docstring)."""
    n, j = pairs.a.shape[:2]
    pa = apply(to_a, pairs.a.reshape(-1, 3)).reshape(n, j, 3)
    pb = apply(to_b, pairs.b.reshape(-1, 3)).reshape(n, j, 3)
    ok_a, ok_b = _tracked(pairs, "a"), _tracked(pairs, "b")
    mirrored = np.zeros(n, dtype=bool)
    if b_to_a is not None and n:
        pbt = apply(b_to_a, pb.reshape(-1, 3)).reshape(n, j, 3)
        costs = []
        for perm in (np.arange(j), MIRROR):
            ok = ok_a & ok_b[:, perm]
            d = np.linalg.norm(np.nan_to_num(pa - pbt[:, perm]), axis=2)
            costs.append(np.where(ok, np.minimum(d, SWAP_CAP_M), SWAP_CAP_M).sum(axis=1))
        mirrored = costs[1] < costs[0]
    pb = np.where(mirrored[:, None, None], pb[:, MIRROR], pb)
    ok_b = np.where(mirrored[:, None], ok_b[:, MIRROR], ok_b)
    ones = np.ones((n, j))
    src, dst, sample, joint, weight = _stack(pa, pb, ok_a & ok_b, ones, ones)
    return JointCorrespondences(src, dst, sample, joint, weight, mirrored)


def _irls(
    src: FloatArray,
    dst: FloatArray,
    prior: FloatArray,
    start: FloatArray,
    *,
    model: Model,
    fit_height: bool,
    iterations: int = 8,
) -> RigidFit | FitFailed:
    """Tukey-biweight IRLS from ``start`` (no RANSAC: the start is a fitted pose)."""
    k = MIN_POINTS[model]
    pose = start
    w = prior
    scale = 0.0
    for _ in range(iterations):
        r = np.linalg.norm(apply(pose, src) - dst, axis=1)
        scale = max(1.4826 * float(np.median(r[prior > 0])), 1e-4)
        u = r / (TUKEY_C * scale)
        w = np.where(u < 1.0, (1.0 - u**2) ** 2, 0.0) * prior
        if np.count_nonzero(w) < max(k, 3) * 3:
            return FitFailed(
                "the reweighting left too few joint correspondences", code="reweighted_away"
            )
        pose = fit(src, dst, w, model=model, fit_height=fit_height)
    r = np.linalg.norm(apply(pose, src) - dst, axis=1)
    inl = w > 0
    return RigidFit(pose, r, inl, float(np.sqrt(np.mean(r[inl] ** 2))), scale, model)


def fit_all_joints(
    pairs: Pairs,
    to_a: FloatArray,
    to_b: FloatArray,
    start: FloatArray,
    *,
    model: Model,
    fit_height: bool = True,
    sample_weight: FloatArray | None = None,
    rounds: int = ROUNDS,
) -> tuple[RigidFit, JointCorrespondences] | FitFailed:
    """The all-joint pose between the frames ``to_a`` / ``to_b`` from ``start`` ``(4, 4)``
    (a pose of the same frames, e.g. the centre-axis fit): front/rear relabelling and the
    robust fit, ``rounds`` times. ``sample_weight`` ``(N,)`` >= 0 per paired instant."""
    n = len(pairs)
    sw = np.ones(n) if sample_weight is None else np.asarray(sample_weight, dtype=np.float64)
    pose = start
    result: RigidFit | FitFailed = FitFailed("no round ran")
    corr: JointCorrespondences | None = None
    for _ in range(rounds):
        corr = joint_correspondences(pairs, to_a, to_b, pose)
        w = corr.weight * sw[corr.sample]
        keep = w > 0
        if keep.sum() < 30:
            return FitFailed(
                f"{int(keep.sum())} joint correspondences; at least 30 are needed",
                code="few_joint_correspondences",
                params={"n": int(keep.sum()), "needed": 30},
            )
        result = _irls(
            corr.src[keep], corr.dst[keep], w[keep], pose, model=model, fit_height=fit_height
        )
        if isinstance(result, FitFailed):
            return result
        pose = result.b_to_a
    if corr is None or isinstance(result, FitFailed):
        return FitFailed("no fit round ran (rounds < 1)")
    return result, corr


def least_squares_twin(
    pairs: Pairs,
    to_a: FloatArray,
    to_b: FloatArray,
    pose: FloatArray,
    *,
    model: Model,
    fit_height: bool = True,
    sample_weight: FloatArray | None = None,
) -> FloatArray | FitFailed:
    """The least-squares rigid fit ``(4, 4)`` (frames ``to_a`` / ``to_b``) of the all-joint
    correspondences that ``pose`` (the robust all-joint pose of the same frames) labels
    front/rear, each row weighted by the confidences and ``sample_weight`` ``(N,)`` only,
    no reweighting (module docstring)."""
    n = len(pairs)
    sw = np.ones(n) if sample_weight is None else np.asarray(sample_weight, dtype=np.float64)
    corr = joint_correspondences(pairs, to_a, to_b, pose)
    w = corr.weight * sw[corr.sample]
    keep = w > 0
    if keep.sum() < 30:
        return FitFailed(
            f"{int(keep.sum())} joint correspondences; at least 30 are needed",
            code="few_joint_correspondences",
            params={"n": int(keep.sum()), "needed": 30},
        )
    return fit(corr.src[keep], corr.dst[keep], w[keep], model=model, fit_height=fit_height)
