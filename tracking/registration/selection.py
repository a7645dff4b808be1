"""Model selection on held-out time blocks of the same walk.

Every optional step of a registration (direction balance, view bias, the centre-axis joints
besides the Neck, the all-joint fit) can help or hurt depending on the walk: the balance
breaks when the person squats in place with a sideways lean, the view-bias model rests on an
assumed shape. Whether a step helps is decided on the data itself: the walk is cut into
``folds`` contiguous time blocks, each candidate is fitted with one block left out and scored
on that block, and a candidate replaces the incumbent (the caller's ``plain``) only where its
mean held-out score is lower by more than ``margin``. The plain fit is always a candidate, so
the chosen fit is never worse on held-out data of its own walk than the plain fit, beyond
the margin.

The score of a pose on a block is the median distance of every joint Tracked in both views
(front/rear relabelled, :func:`~tracking.registration.alljoint.joint_correspondences`) after
the pose, in camera space: what a user sees as "the two skeletons do not lie on each other".
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Final

import numpy as np
import numpy.typing as npt

from tracking.registration.alljoint import joint_correspondences
from tracking.registration.pairing import Pairs
from tracking.registration.rigid import apply

FloatArray = npt.NDArray[np.float64]
#: ``fitter(sample_weight (N,)) -> b_to_a (4, 4)`` in camera space, or ``None`` on failure.
Fitter = Callable[[FloatArray], FloatArray | None]

#: Held-out blocks of the walk.
FOLDS: Final = 4
#: Relative improvement of the held-out score a step must bring to be kept.
MARGIN: Final = 0.01


def time_blocks(n: int, blocks: int) -> npt.NDArray[np.int64]:
    """``(n,)`` label ``0..blocks-1`` of contiguous, equally long runs of samples."""
    if n <= 0:
        return np.zeros(0, dtype=np.int64)
    return np.minimum((np.arange(n) * blocks) // n, blocks - 1).astype(np.int64)


def held_out_score(pairs: Pairs, b_to_a: FloatArray, mask: npt.NDArray[np.bool_]) -> float:
    """Median all-joint distance (m) of the samples in ``mask`` under ``b_to_a`` (camera
    space), front/rear relabelled; ``inf`` without correspondences."""
    eye = np.eye(4)
    corr = joint_correspondences(pairs, eye, eye, b_to_a)
    keep = mask[corr.sample]
    if not keep.any():
        return float("inf")
    d = np.linalg.norm(apply(b_to_a, corr.src[keep]) - corr.dst[keep], axis=1)
    return float(np.median(d))


@dataclass(frozen=True)
class Selection:
    """The chosen candidate, every candidate's mean held-out score (mm; ``inf`` where a fold
    failed), the plain candidate's name and every candidate's score per fold (mm)."""

    chosen: str
    scores_mm: dict[str, float] = field(default_factory=dict)
    plain: str = "plain"
    fold_mm: dict[str, list[float]] = field(default_factory=dict)

    def indistinguishable(self) -> list[str]:
        """The candidates other than the chosen one that the held-out blocks cannot tell
        apart from it: their mean score is worse by no more than one standard error of the
        paired per-fold differences (the one-standard-error rule, Hastie, Tibshirani and
        Friedman, "The Elements of Statistical Learning", 2009, 7.10)."""
        ref = np.asarray(self.fold_mm.get(self.chosen, []), dtype=np.float64)
        out = []
        for name, folds in self.fold_mm.items():
            d = np.asarray(folds, dtype=np.float64) - ref
            if name == self.chosen or len(d) < 2 or len(d) != len(ref):
                continue
            if not np.isfinite(d).all():
                continue
            se = float(np.std(d, ddof=1)) / np.sqrt(len(d))
            if float(np.mean(d)) <= se:
                out.append(name)
        return out


def select(
    pairs: Pairs,
    fitters: Mapping[str, Fitter],
    *,
    plain: str,
    folds: int = FOLDS,
    margin: float = MARGIN,
) -> Selection:
    """Cross-validate ``fitters`` on ``folds`` time blocks of ``pairs`` (module docstring).
    ``plain`` names the incumbent every other must beat by ``margin``."""
    labels = time_blocks(len(pairs), folds)
    scores: dict[str, float] = {}
    per_fold: dict[str, list[float]] = {}
    for name, fitter in fitters.items():
        per_fold[name] = []
        for k in range(folds):
            held = labels == k
            pose = fitter((~held).astype(np.float64))
            if pose is None:
                per_fold[name] = [float("inf")] * folds
                break
            per_fold[name].append(held_out_score(pairs, pose, held) * 1000.0)
        scores[name] = float(np.mean(per_fold[name]))
    best = min(scores, key=lambda s: scores[s])
    chosen = plain
    if np.isfinite(scores[best]) and (
        not np.isfinite(scores[plain]) or scores[best] < (1.0 - margin) * scores[plain]
    ):
        chosen = best
    return Selection(chosen, {k: round(v, 2) for k, v in scores.items()}, plain, per_fold)
