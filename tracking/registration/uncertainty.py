"""The pose's uncertainty from resampling time blocks of the walk (moving-block bootstrap).

A joint's error is correlated over about half a second (the same stance, the same occlusion),
so samples are not independent and a formula in the number of samples understates the
uncertainty. The walk is cut into blocks of :data:`BLOCK_S` seconds; a resample draws as many
blocks with replacement (their samples weighted by how often they were drawn), the fit is
repeated, and the spread of the resampled poses around the full-data pose gives the 95 %
bounds (Kuensch, Ann. Statist. 17(3), 1989; Efron & Tibshirani, "An Introduction to the
Bootstrap", 1993, 8.6).

Reported: ``rotation_sd_deg`` (root mean square angle between resampled and full-data
rotation), ``translation_sd_mm`` (the same for the camera's origin, b's origin in a's frame),
``at_person_sd_mm`` (for the point where the person stood, the median neck: what a skeleton
fused from both views moves by), and their 95 % bounds ``*_ci95_*`` (Hotelling's prediction
bound for a 3-D error from as many blocks, see :func:`block_bootstrap`). The bootstrap covers
the estimator's random error; a bias common to all resamples is beyond what resampling can
see. Part of it is added as the model spread (:func:`model_spread`): the poses of the fits the
data cannot tell apart, and the least-squares twin of a robust all-joint fit (the two views'
body models place joints systematically differently, so the robust and the least-squares
definitions of the pose differ by the same amount in every resample; the definitional
uncertainty of JCGM 200:2012, 2.27). A bias every definition shares (a depth-scale error of
one camera) stays unseen.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt
from scipy.stats import f as f_dist

from tracking.registration.rigid import apply
from tracking.registration.selection import Fitter

FloatArray = npt.NDArray[np.float64]

#: Shortest block (s): several times the joints' usual error correlation time.
BLOCK_S: Final = 2.0
#: Resamples.
RESAMPLES: Final = 40
#: Fewest blocks for a bootstrap (fewer: the walk is too short to say).
MIN_BLOCKS: Final = 5
#: Weight of the model spread in the 95 % bound (:func:`combined_bound`).
MODEL_K: Final = 1.0
#: Inflation of the bootstrap's bound (:func:`combined_bound`).
BOOTSTRAP_K: Final = 1.0


@dataclass(frozen=True)
class ModelSpread:
    """How far the plausible alternative models' poses lie from the chosen one: the largest
    rotation (deg), camera-origin (mm) and at-person (mm) differences, and their names."""

    rotation_deg: float
    translation_mm: float
    at_person_mm: float
    models: tuple[str, ...]


def model_spread(
    b_to_a: FloatArray, alternatives: dict[str, FloatArray], person_b: FloatArray
) -> ModelSpread:
    """:class:`ModelSpread` of the ``alternatives`` ``{name: (4, 4)}`` around ``b_to_a``
    ``(4, 4)`` (camera space); zeros without alternatives. ``person_b`` ``(3,)`` where the
    person stood in b's frame."""
    if not alternatives:
        return ModelSpread(0.0, 0.0, 0.0, ())
    centre = apply(b_to_a, person_b[None])[0]
    rot = [_angle_deg(p[:3, :3] @ b_to_a[:3, :3].T) for p in alternatives.values()]
    poses = list(alternatives.values())
    trans = [float(np.linalg.norm(p[:3, 3] - b_to_a[:3, 3])) * 1000.0 for p in poses]
    person = [
        float(np.linalg.norm(apply(p, person_b[None])[0] - centre)) * 1000.0
        for p in alternatives.values()
    ]
    return ModelSpread(max(rot), max(trans), max(person), tuple(alternatives))


def combined_bound(bootstrap_ci95: float, model: float) -> float:
    """The 95 % bound of one figure: the bootstrap's bound of the random error plus the model
    spread, added linearly (a systematic error does not average out against the random one,
    so it is not added in quadrature; the usual bound for an uncorrected bias)."""
    return float(BOOTSTRAP_K * bootstrap_ci95 + MODEL_K * model)


@dataclass(frozen=True)
class PoseUncertainty:
    """95 % bounds and rms spreads of a pose (module docstring); ``resamples`` that ran."""

    rotation_ci95_deg: float
    translation_ci95_mm: float
    at_person_ci95_mm: float
    rotation_sd_deg: float
    translation_sd_mm: float
    at_person_sd_mm: float
    resamples: int
    blocks: int
    block_s: float
    bootstrap_rotation_ci95_deg: float = 0.0
    bootstrap_translation_ci95_mm: float = 0.0
    bootstrap_at_person_ci95_mm: float = 0.0
    model_rotation_deg: float = 0.0
    model_translation_mm: float = 0.0
    model_at_person_mm: float = 0.0
    models: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, float | int | list[str]]:
        return {
            k: round(v, 3) if isinstance(v, float) else list(v) if isinstance(v, tuple) else v
            for k, v in vars(self).items()
        }


def _angle_deg(r: FloatArray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))))


def correlation_time_s(t_ns: npt.NDArray[np.int64], residuals: FloatArray) -> float:
    """Integrated autocorrelation time (s) of per-sample residual vectors ``(N, 3)``: the sum
    of the autocorrelations up to the first negative one (Geyer's initial positive sequence),
    averaged over the three axes, times the median sample step."""
    n = len(t_ns)
    if n < 10:
        return 0.0
    dt = float(np.median(np.diff(t_ns))) / 1e9
    taus = []
    for x in (residuals - residuals.mean(axis=0)).T:
        var = float(x @ x)
        if var <= 0:
            continue
        f = np.fft.rfft(x, 2 * n)
        acf = np.fft.irfft(f * np.conj(f))[:n] / var
        neg = np.flatnonzero(acf < 0)
        stop = int(neg[0]) if neg.size else n
        taus.append(1.0 + 2.0 * float(acf[1:stop].sum()))
    return float(np.mean(taus)) * dt if taus else 0.0


def block_bootstrap(
    t_ns: npt.NDArray[np.int64],
    b_to_a: FloatArray,
    fitter: Fitter,
    person_b: FloatArray,
    *,
    residuals: FloatArray | None = None,
    resamples: int = RESAMPLES,
    block_s: float = BLOCK_S,
    seed: int = 0,
    model: ModelSpread | None = None,
) -> PoseUncertainty | None:
    """Bootstrap ``fitter`` (per-sample weights -> pose) around ``b_to_a`` ``(4, 4)`` over
    blocks of the sample times ``t_ns`` ``(N,)``; ``person_b`` ``(3,)`` where the person
    stood in b's frame. With ``residuals`` ``(N, 3)`` (the fit's per-sample residual vectors)
    a block is at least three of their correlation times long (:func:`correlation_time_s`),
    so that blocks are nearly independent. ``model`` (:func:`model_spread`) is added to the
    bounds (:func:`combined_bound`). ``None`` when the walk has fewer than
    :data:`MIN_BLOCKS` blocks."""
    if len(t_ns) == 0:
        return None
    if residuals is not None:
        block_s = max(block_s, 3.0 * correlation_time_s(t_ns, residuals))
    t = (t_ns - t_ns[0]) / 1e9
    label = np.floor(t / block_s).astype(np.int64)
    _, label = np.unique(label, return_inverse=True)
    n_blocks = int(label.max()) + 1
    if n_blocks < MIN_BLOCKS:
        return None
    rng = np.random.default_rng(seed)
    rot, trans, person = [], [], []
    centre = apply(b_to_a, person_b[None])[0]
    for _ in range(resamples):
        counts = np.bincount(rng.integers(0, n_blocks, n_blocks), minlength=n_blocks)
        pose = fitter(counts[label].astype(np.float64))
        if pose is None:
            continue
        rot.append(_angle_deg(pose[:3, :3] @ b_to_a[:3, :3].T))
        trans.append(float(np.linalg.norm(pose[:3, 3] - b_to_a[:3, 3])) * 1000.0)
        person.append(float(np.linalg.norm(apply(pose, person_b[None])[0] - centre)) * 1000.0)
    if len(rot) < resamples // 2:
        return None
    r, tr, pe = (float(np.sqrt(np.mean(np.square(v)))) for v in (rot, trans, person))
    # A 3-D error whose covariance is estimated from n_blocks nearly independent blocks: its
    # 95 % bound is rms * sqrt(F(3, n_blocks - 1; 0.95)) (Hotelling's T^2 prediction bound;
    # rms^2 / 3 per axis). With many blocks this is the chi(3) bound 1.61 rms; with few it
    # widens, as the spread itself is then uncertain.
    k = float(np.sqrt(f_dist.ppf(0.95, 3, n_blocks - 1)))
    m = model or ModelSpread(0.0, 0.0, 0.0, ())
    return PoseUncertainty(
        rotation_ci95_deg=combined_bound(k * r, m.rotation_deg),
        translation_ci95_mm=combined_bound(k * tr, m.translation_mm),
        at_person_ci95_mm=combined_bound(k * pe, m.at_person_mm),
        rotation_sd_deg=r,
        translation_sd_mm=tr,
        at_person_sd_mm=pe,
        resamples=len(rot),
        blocks=n_blocks,
        block_s=block_s,
        bootstrap_rotation_ci95_deg=k * r,
        bootstrap_translation_ci95_mm=k * tr,
        bootstrap_at_person_ci95_mm=k * pe,
        model_rotation_deg=m.rotation_deg,
        model_translation_mm=m.translation_mm,
        model_at_person_mm=m.at_person_mm,
        models=m.models,
    )
