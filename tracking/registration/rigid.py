"""Closed-form rigid fits of time correspondences, robust to outliers.

Two models, both closed form (weighted Kabsch / Umeyama without scale, Umeyama 1991, eq. 39-42):

* ``full``: six degrees of freedom, ``dst ~ R src + t``.
* ``yaw``: points already in floor frames (:mod:`tracking.registration.floor`), so the pose left
  is a rotation about ``+y`` and a horizontal translation; heights are fixed by the floors
  (``fit_height`` lets the data move ``t_y`` as well). This is the floor constraint of the
  paper's 4.2.1 applied to correspondences.

:func:`fit_robust` draws minimal samples (RANSAC, Fischler & Bolles 1981) with an explicit
``rng``, keeps the consensus set and refines it by iteratively reweighted least squares with
Tukey's biweight (scale from the median absolute deviation). It returns a :class:`RigidFit`
carrying its residuals and inliers, or a :class:`FitFailed` carrying the reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Final, Literal

import numpy as np
import numpy.typing as npt

from tracking.errors import ValidationError

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]
Model = Literal["full", "yaw"]

MIN_POINTS: Final[dict[str, int]] = {"full": 3, "yaw": 2}
#: Tukey biweight tuning constant (95 % efficiency at the normal distribution).
TUKEY_C: Final = 4.685


@dataclass(frozen=True)
class RigidFit:
    """``b_to_a`` ``(4, 4)`` maps source points (frame b) onto target points (frame a);
    ``residuals_m`` ``(N,)`` distances after the fit, ``inliers`` ``(N,)`` bool, ``rms_m`` over
    the inliers, ``scale_m`` the robust residual scale."""

    b_to_a: FloatArray
    residuals_m: FloatArray
    inliers: npt.NDArray[np.bool_]
    rms_m: float
    scale_m: float
    model: Model

    def __bool__(self) -> bool:
        return True


@dataclass(frozen=True)
class FitFailed:
    """A fit that could not be made; ``reason`` says why. Falsy."""

    reason: str
    #: The case for machines (a client words it by this, with ``params``, in its own
    #: language); empty where none is defined.
    code: str = ""
    params: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return False


def as_transform(r: FloatArray, t: FloatArray) -> FloatArray:
    """``(..., 4, 4)`` from rotations ``(..., 3, 3)`` and translations ``(..., 3)``."""
    m = np.zeros((*r.shape[:-2], 4, 4))
    m[..., :3, :3] = r
    m[..., :3, 3] = t
    m[..., 3, 3] = 1.0
    return m


def apply(transform: FloatArray, points: npt.ArrayLike) -> FloatArray:
    """``(N, 3)`` points mapped by a ``(4, 4)`` transform."""
    p = np.asarray(points, dtype=np.float64)
    return np.asarray(p @ transform[:3, :3].T + transform[:3, 3])


def invert(transform: FloatArray) -> FloatArray:
    """Inverse of a rigid ``(4, 4)`` transform."""
    r = transform[:3, :3]
    return as_transform(r.T, -r.T @ transform[:3, 3])


def _weighted_means(
    src: FloatArray, dst: FloatArray, w: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Batched weighted centroids ``(K, 3)`` and normalised weights ``(K, N)``."""
    wn = w / np.sum(w, axis=-1, keepdims=True)
    return np.einsum("kn,kni->ki", wn, src), np.einsum("kn,kni->ki", wn, dst), wn


def kabsch_batch(src: FloatArray, dst: FloatArray, w: FloatArray) -> FloatArray:
    """``(K, 4, 4)`` least-squares rigid transforms of ``K`` weighted problems: ``src``, ``dst``
    ``(K, N, 3)``, ``w`` ``(K, N)`` non-negative (Umeyama 1991, eq. 39-42, no scale)."""
    cs, cd, wn = _weighted_means(src, dst, w)
    h = np.einsum("kn,kni,knj->kij", wn, src - cs[:, None], dst - cd[:, None])
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(np.swapaxes(vt, -1, -2) @ np.swapaxes(u, -1, -2)))
    d = np.where(d == 0, 1.0, d)
    s = np.broadcast_to(np.eye(3), h.shape).copy()
    s[:, 2, 2] = d
    r = np.swapaxes(vt, -1, -2) @ s @ np.swapaxes(u, -1, -2)
    t = cd - np.einsum("kij,kj->ki", r, cs)
    return as_transform(r, t)


def yaw_batch(
    src: FloatArray, dst: FloatArray, w: FloatArray, *, fit_height: bool = False
) -> FloatArray:
    """``(K, 4, 4)`` least-squares rotations about ``+y`` plus translations in ``x, z`` (and
    ``y`` with ``fit_height``) of ``K`` weighted problems (shapes as :func:`kabsch_batch`).

    ``R_y(theta)`` maps ``(x, z)`` to ``(c x + s z, -s x + c z)``; maximising
    ``sum w d . R s`` gives ``theta = atan2(sum w (dx sz - dz sx), sum w (dx sx + dz sz))``.
    """
    cs, cd, wn = _weighted_means(src, dst, w)
    s0 = src - cs[:, None]
    d0 = dst - cd[:, None]
    num = np.einsum("kn,kn->k", wn, d0[..., 0] * s0[..., 2] - d0[..., 2] * s0[..., 0])
    den = np.einsum("kn,kn->k", wn, d0[..., 0] * s0[..., 0] + d0[..., 2] * s0[..., 2])
    theta = np.arctan2(num, den)
    c, s = np.cos(theta), np.sin(theta)
    r = np.zeros((len(theta), 3, 3))
    r[:, 0, 0] = c
    r[:, 0, 2] = s
    r[:, 1, 1] = 1.0
    r[:, 2, 0] = -s
    r[:, 2, 2] = c
    t = cd - np.einsum("kij,kj->ki", r, cs)
    if not fit_height:
        t[:, 1] = 0.0
    return as_transform(r, t)


def fit(
    src: npt.ArrayLike,
    dst: npt.ArrayLike,
    weights: npt.ArrayLike | None = None,
    *,
    model: Model = "full",
    fit_height: bool = False,
) -> FloatArray:
    """``(4, 4)`` least-squares ``b_to_a`` with ``dst ~ b_to_a src`` (``(N, 3)`` each,
    optional ``(N,)`` weights), non-robust."""
    s = np.asarray(src, dtype=np.float64)
    d = np.asarray(dst, dtype=np.float64)
    if s.shape != d.shape or s.ndim != 2 or s.shape[1] != 3:
        raise ValidationError(f"src, dst: expected two (N, 3) arrays, got {s.shape}, {d.shape}")
    w = np.ones(len(s)) if weights is None else np.asarray(weights, dtype=np.float64)
    if model == "yaw":
        return yaw_batch(s[None], d[None], w[None], fit_height=fit_height)[0]
    return kabsch_batch(s[None], d[None], w[None])[0]


def _distances(transforms: FloatArray, src: FloatArray, dst: FloatArray) -> FloatArray:
    """``(K, N)`` distances ``|dst - T_k src|``."""
    # A batched matrix product (BLAS), not einsum: the same sums, many times faster for the
    # RANSAC batch (K hypotheses x N points).
    moved = src[None] @ np.swapaxes(transforms[:, :3, :3], -1, -2) + transforms[:, None, :3, 3]
    diff = moved - dst[None]
    return np.asarray(np.sqrt(np.einsum("kni,kni->kn", diff, diff)))


def _squared_distances(transforms: FloatArray, src: FloatArray, dst: FloatArray) -> FloatArray:
    """``(K, N)`` squared distances ``|dst - T_k src|^2`` of many hypotheses, expanded as
    ``|s|^2 + |d|^2 + |t|^2 + 2 s . (R^T t) - 2 d . t - 2 (R s) . d`` (``|R s| = |s|``) into
    one matrix product of per-point features and per-hypothesis coefficients, so that no
    ``(K, N, 3)`` array is formed: for RANSAC's votes. Rounding is about ``1e-15 |p|^2``, far
    below any threshold's square."""
    r, t = transforms[:, :3, :3], transforms[:, :3, 3]
    n, k = len(src), len(transforms)
    features = np.empty((n, 15))
    features[:, :9] = (-2.0 * dst[:, :, None] * src[:, None, :]).reshape(n, 9)  # d_i s_j
    features[:, 9:12] = 2.0 * src
    features[:, 12:] = -2.0 * dst
    coef = np.empty((15, k))
    coef[:9] = r.reshape(k, 9).T
    coef[9:12] = np.einsum("kji,kj->ik", r, t)  # R^T t
    coef[12:] = t.T
    sq = features @ coef
    sq += (np.einsum("ni,ni->n", src, src) + np.einsum("ni,ni->n", dst, dst))[:, None]
    sq += np.einsum("ki,ki->k", t, t)[None]
    return np.asarray(np.maximum(sq, 0.0, out=sq).T)


def minimal_samples(rng: np.random.Generator, iterations: int, n: int, k: int) -> IntArray:
    """``(iterations, k)`` distinct point indices ``< n`` per RANSAC hypothesis: the ``k``
    points with the smallest of ``n`` uniform random keys, in key order (the first ``k`` of
    a full sort of the keys; a partition finds them without sorting every row)."""
    keys = rng.random((iterations, n))
    if k >= n:
        return np.asarray(np.argsort(keys, axis=1)[:, :k])
    part = np.argpartition(keys, k - 1, axis=1)[:, :k]
    order = np.argsort(np.take_along_axis(keys, part, axis=1), axis=1)
    return np.asarray(np.take_along_axis(part, order, axis=1))


def fit_robust(
    src: npt.ArrayLike,
    dst: npt.ArrayLike,
    *,
    model: Model = "full",
    fit_height: bool = False,
    threshold_m: float = 0.08,
    iterations: int = 200,
    rng: np.random.Generator | None = None,
    min_inlier_share: float = 0.5,
    weights: npt.ArrayLike | None = None,
) -> RigidFit | FitFailed:
    """Robust ``b_to_a`` from correspondences ``src`` (frame b) -> ``dst`` (frame a), ``(N, 3)``.

    RANSAC over ``iterations`` minimal samples (consensus within ``threshold_m``), then ten
    Tukey-biweight IRLS steps; ``weights`` ``(N,)`` (optional, non-negative) multiply the
    biweights (prior importance of each correspondence). Fails when there are too few points,
    the points are collinear (``full``) or coincide, or fewer than ``min_inlier_share`` of
    them agree.
    """
    s = np.asarray(src, dtype=np.float64)
    d = np.asarray(dst, dtype=np.float64)
    if s.shape != d.shape or s.ndim != 2 or s.shape[1] != 3:
        raise ValidationError(f"src, dst: expected two (N, 3) arrays, got {s.shape}, {d.shape}")
    n = len(s)
    k = MIN_POINTS[model]
    if n < max(k, 3) * 3:
        return FitFailed(
            f"{n} correspondences; at least {max(k, 3) * 3} are needed",
            code="few_correspondences",
            params={"n": n, "needed": max(k, 3) * 3},
        )
    spread = np.sqrt(np.linalg.eigvalsh(np.cov(s.T)))[::-1]
    if spread[0] < 1e-3 or (model == "full" and spread[1] < 1e-3):
        return FitFailed(
            f"the points do not span the space a {model} fit needs "
            f"(extent {spread[0]:.3f} / {spread[1]:.3f} m)",
            code="no_spread",
            params={"model": model, "major_m": round(float(spread[0]), 3),
                    "minor_m": round(float(spread[1]), 3)},
        )  # fmt: skip
    rng = np.random.default_rng(0) if rng is None else rng
    # Minimal samples of distinct points, all solved at once.
    idx = minimal_samples(rng, iterations, n, k)
    ones = np.ones((iterations, k))
    if model == "yaw":
        cand = yaw_batch(s[idx], d[idx], ones, fit_height=fit_height)
    else:
        cand = kabsch_batch(s[idx], d[idx], ones)
    votes = (_squared_distances(cand, s, d) < threshold_m**2).sum(axis=1)
    best = int(np.argmax(votes))
    inliers = _distances(cand[best][None], s, d)[0] < threshold_m
    if inliers.sum() < max(min_inlier_share * n, k):
        return FitFailed(
            f"only {int(inliers.sum())} of {n} correspondences agree on one pose within "
            f"{threshold_m * 1000:.0f} mm (two people, a wrong time alignment or no overlap?)",
            code="few_agree",
            params={"agree": int(inliers.sum()), "n": n, "mm": round(threshold_m * 1000)},
        )
    prior = np.ones(n) if weights is None else np.asarray(weights, dtype=np.float64)
    w = inliers.astype(np.float64)
    transform = cand[best]
    scale = threshold_m
    for _ in range(10):
        transform = (
            yaw_batch(s[None], d[None], w[None], fit_height=fit_height)[0]
            if model == "yaw"
            else kabsch_batch(s[None], d[None], w[None])[0]
        )
        r = _distances(transform[None], s, d)[0]
        scale = max(1.4826 * float(np.median(r[w > 0])), 1e-4)
        u = r / (TUKEY_C * scale)
        w = np.where(u < 1.0, (1.0 - u**2) ** 2, 0.0)
        if np.count_nonzero(w) < k:
            return FitFailed("the reweighting left too few points", code="reweighted_away")
        w = w * prior
        if w.sum() <= 0:
            return FitFailed("the reweighting left too few points", code="reweighted_away")
    residuals = _distances(transform[None], s, d)[0]
    inl = w > 0
    return RigidFit(
        b_to_a=transform,
        residuals_m=residuals,
        inliers=inl,
        rms_m=float(np.sqrt(np.mean(residuals[inl] ** 2))),
        scale_m=scale,
        model=model,
    )
