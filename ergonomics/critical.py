"""Critical postures: intervals held longer than a method's holding time, and frequent movements.

* **Sustained**: a run of frames in a critical zone that lasts longer than the holding time the
  method allows for it (ISO 11226 curves for conditionally acceptable postures, 4 s — the
  static definition — for not-recommended ones, 1 min for the RULA/REBA "static" items).
* **Frequent**: a run of frames where movements into a critical range happen at least as often
  as the method's frequency limit (EN 1005-4: 2/min).

Each interval has start and end times, its duration, the limit it broke and a key frame: the
frame of the most extreme value within it, for a still image in the report.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from ergonomics._arrays import FloatArray, frame_durations, runs
from ergonomics.methods.zones import Zone, ZoneSeries


@dataclass(frozen=True)
class CriticalInterval:
    """One critical interval (times in seconds from the start of the series)."""

    method: str
    item: str
    kind: Literal["sustained", "frequent"]
    start_s: float
    end_s: float
    duration_s: float
    limit: float
    limit_unit: Literal["s", "per min"]
    key_frame: int
    key_time_s: float
    peak: float


def _run_bounds(mask: np.ndarray, t_s: FloatArray) -> tuple[np.ndarray, np.ndarray, FloatArray]:
    """Starts, stops (exclusive) and end times of the runs of ``mask``."""
    starts, stops = runs(mask)
    ends = t_s[stops - 1] + frame_durations(t_s)[stops - 1] if starts.size else np.zeros(0)
    return starts, stops, ends


def sustained(
    method: str,
    item: str,
    mask: npt.ArrayLike,
    t_s: FloatArray,
    value: FloatArray,
    limit_s: float | FloatArray,
) -> list[CriticalInterval]:
    """Runs of ``mask`` longer than the holding time ``limit_s`` (scalar or per frame; a run's
    limit is the strictest of its frames). Key frame: largest ``|value|``."""
    m = np.asarray(mask, dtype=bool)
    starts, stops, ends = _run_bounds(m, t_s)
    if not starts.size:
        return []
    limits = np.broadcast_to(np.asarray(limit_s, dtype=np.float64), m.shape)
    # reduceat over the run starts gives each run's minimum only up to the next start, so the
    # frames between runs (outside the mask) are masked out first.
    run_limit = np.minimum.reduceat(np.where(m, limits, np.inf), starts)
    durations = ends - t_s[starts]
    out = []
    for r in np.flatnonzero(durations > run_limit):
        a, b = int(starts[r]), int(stops[r])
        seg = np.abs(value[a:b])
        k = int(a + (np.nanargmax(seg) if np.isfinite(seg).any() else 0))
        out.append(
            CriticalInterval(
                method,
                item,
                "sustained",
                float(t_s[a]),
                float(ends[r]),
                float(durations[r]),
                float(run_limit[r]),
                "s",
                k,
                float(t_s[k]),
                float(value[k]),
            )
        )
    return out


def _bridged(mask: npt.NDArray[np.bool_], known: npt.NDArray[np.bool_]) -> npt.NDArray[np.bool_]:
    """``mask`` with every run of unknown frames set where the known frames on both sides of
    it are in the mask (a gap inside a run does not end the run)."""
    out = mask & known
    gap_starts, gap_stops = runs(~known)
    for a, b in zip(gap_starts, gap_stops, strict=True):
        if a > 0 and b < mask.size and out[a - 1] and out[b]:
            out[a:b] = True
    return out


def frequent(
    method: str, item: str, rate_per_min: FloatArray, t_s: FloatArray, limit_per_min: float
) -> list[CriticalInterval]:
    """Runs where ``rate_per_min`` ≥ ``limit_per_min``; key frame: the highest rate.

    The rate counts movements over a minute, so frames where it is missing (the angle was not
    measured) inside such a run do not end it: the run goes on across the gap when the rate
    on both sides of it is at the limit or above.
    """
    rate = np.asarray(rate_per_min, dtype=np.float64)
    known = np.isfinite(rate)
    starts, stops, ends = _run_bounds(_bridged(np.nan_to_num(rate) >= limit_per_min, known), t_s)
    out = []
    for a, b, end in zip(starts, stops, ends, strict=True):
        k = int(a + np.nanargmax(rate[a:b]))
        out.append(
            CriticalInterval(
                method,
                item,
                "frequent",
                float(t_s[a]),
                float(end),
                float(end - t_s[a]),
                limit_per_min,
                "per min",
                k,
                float(t_s[k]),
                float(rate_per_min[k]),
            )
        )
    return out


def from_zones(
    method: str,
    zones: list[ZoneSeries],
    t_s: FloatArray,
    *,
    static_s: float = 4.0,
    frequency_limit_per_min: float | None = None,
) -> list[CriticalInterval]:
    """Sustained intervals of every body part: conditionally acceptable postures beyond their
    holding time, not-recommended ones beyond ``static_s``; with ``frequency_limit_per_min``
    also the frequent-movement intervals."""
    out: list[CriticalInterval] = []
    for z in zones:
        cond = z.zone == float(Zone.CONDITIONAL)
        bad = z.zone == float(Zone.NOT_RECOMMENDED)
        out += sustained(method, f"{z.body_part} (conditional)", cond, t_s, z.value, z.max_hold_s)
        out += sustained(method, f"{z.body_part} (not recommended)", bad, t_s, z.value, static_s)
        if frequency_limit_per_min is not None and np.isfinite(z.frequency_per_min).any():
            out += frequent(method, z.body_part, z.frequency_per_min, t_s, frequency_limit_per_min)
    return sorted(out, key=lambda c: (c.start_s, c.method, c.item))
