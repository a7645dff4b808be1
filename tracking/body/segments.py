"""Segment (bone) lengths of one person measured from a tracked skeleton series.

Each bone of :data:`~tracking.body.joints.BONES` is measured in every frame where both of its
joints are ``Tracked`` (inferred joints are guesses of the SDK or the fusion, not
measurements) and finite; its length is the median over those frames, robust to the
occasional mis-tracked frame, and its spread the interquartile range (75th minus 25th
percentile) of the same lengths. A bone seen in no frame has ``NaN`` length and spread.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from tracking.body.joints import BONES, JOINT_NAMES
from tracking.body.series import JointSeries
from tracking.body.states import TrackingState

#: ``"Parent-Child"`` name of each bone of :data:`BONES`, e.g. ``"ShoulderLeft-ElbowLeft"``.
BONE_NAMES: Final[tuple[str, ...]] = tuple(f"{JOINT_NAMES[a]}-{JOINT_NAMES[b]}" for a, b in BONES)


@dataclass(frozen=True, eq=False)
class BoneLengths:
    """Robust per-bone lengths of one series, in the order of :data:`BONES`.

    Attributes
    ----------
    length_m
        ``(24,)`` median length in metres (``NaN`` where ``frames == 0``).
    frames
        ``(24,)`` number of frames the bone was measured in (both joints Tracked).
    spread_m
        ``(24,)`` interquartile range of the measured lengths in metres (``NaN`` likewise).
    n_frames
        Frames in the series.
    """

    length_m: npt.NDArray[np.float64]
    frames: npt.NDArray[np.int64]
    spread_m: npt.NDArray[np.float64]
    n_frames: int

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """``{bone name: {"length_m", "frames", "spread_m"}}`` (``None`` for unmeasured)."""

        def number(x: float) -> float | None:
            return round(float(x), 4) if np.isfinite(x) else None

        return {
            name: {
                "length_m": number(self.length_m[i]),
                "frames": int(self.frames[i]),
                "spread_m": number(self.spread_m[i]),
            }
            for i, name in enumerate(BONE_NAMES)
        }


def measure_bone_lengths(series: JointSeries) -> BoneLengths:
    """Median, count and interquartile range of every bone's length over ``series``'s frames
    where both of its joints are Tracked (``(T, 25, 3)`` metres in, see :class:`BoneLengths`)."""
    lengths = series.bone_lengths()  # (T, 24)
    tracked = np.asarray(series.states) == TrackingState.Tracked
    ok = tracked[:, BONES[:, 0]] & tracked[:, BONES[:, 1]] & np.isfinite(lengths)
    frames = ok.sum(axis=0).astype(np.int64)
    median = np.full(len(BONES), np.nan)
    spread = np.full(len(BONES), np.nan)
    seen = frames > 0
    if seen.any():
        # NaN outside the measured frames; only bones seen at least once are reduced, so no
        # all-NaN column reaches nanpercentile.
        values = np.where(ok, lengths, np.nan)[:, seen]
        q25, q50, q75 = np.nanpercentile(values, [25.0, 50.0, 75.0], axis=0)
        median[seen], spread[seen] = q50, q75 - q25
    return BoneLengths(length_m=median, frames=frames, spread_m=spread, n_frames=len(series))
