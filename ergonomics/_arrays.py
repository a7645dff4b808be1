"""Small array helpers shared by the ergonomics engine: band scoring, table lookup, runs.

Everything here is vectorised over frames. Missing data is ``NaN`` in float arrays and is never
turned into a score: a band or table lookup of ``NaN`` is ``NaN``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


def as_float(value: npt.ArrayLike) -> FloatArray:
    """``value`` as a float64 array (booleans become 0.0 / 1.0)."""
    return np.asarray(value, dtype=np.float64)


def flag(condition: npt.ArrayLike, *inputs: npt.ArrayLike) -> FloatArray:
    """``1.0`` where ``condition`` holds, ``0.0`` where not, ``NaN`` where any input is ``NaN``.

    A comparison with ``NaN`` is ``False`` in numpy; this keeps "unknown" distinct from "no".
    """
    out = as_float(condition).copy()
    for value in inputs:
        arr = as_float(value)
        out = np.where(np.isnan(arr), np.nan, out)
    return np.asarray(out, dtype=np.float64)


def either(*flags: npt.ArrayLike) -> FloatArray:
    """Logical OR of 0/1/NaN flags: 1 if any is 1, else NaN if any is NaN, else 0."""
    stack = np.stack(np.broadcast_arrays(*[as_float(f) for f in flags]))
    any_true = np.any(stack == 1.0, axis=0)
    any_nan = np.any(np.isnan(stack), axis=0)
    return np.where(any_true, 1.0, np.where(any_nan, np.nan, 0.0))


def bands(
    values: npt.ArrayLike,
    edges: Sequence[float],
    scores: Sequence[float],
    *,
    upper_closed: bool = True,
) -> FloatArray:
    """Score ``values`` by bands between increasing ``edges``; ``len(scores) == len(edges) + 1``.

    With ``upper_closed`` a value equal to an edge belongs to the band below it, i.e. the bands
    are ``(-inf, e0], (e0, e1], ...``; otherwise ``[e0, e1)``. ``NaN`` values score ``NaN``.
    """
    arr = as_float(values)
    if len(scores) != len(edges) + 1:
        raise ValueError("bands: need one score more than edges")
    idx = np.searchsorted(
        np.asarray(edges, dtype=np.float64), arr, side="left" if upper_closed else "right"
    )
    out = np.asarray(scores, dtype=np.float64)[np.clip(idx, 0, len(scores) - 1)]
    return np.where(np.isnan(arr), np.nan, out)


def lookup(table: npt.NDArray[np.float64], *indices: npt.ArrayLike) -> FloatArray:
    """``table[i0 - 1, i1 - 1, ...]`` for 1-based scores, vectorised by fancy indexing.

    Each index is clamped to the table's range (the methods' "8+" / "7+" rows and columns);
    a ``NaN`` index gives ``NaN``.
    """
    arrs = np.broadcast_arrays(*[as_float(i) for i in indices])
    missing = np.zeros(arrs[0].shape, dtype=bool)
    idx = []
    for axis, arr in enumerate(arrs):
        missing |= np.isnan(arr)
        filled = np.where(np.isnan(arr), 1.0, arr)
        idx.append(np.clip(filled.astype(np.int64), 1, table.shape[axis]) - 1)
    out = np.asarray(table, dtype=np.float64)[tuple(idx)]
    return np.where(missing, np.nan, out)


def round_half_up(value: npt.ArrayLike, decimals: int) -> FloatArray:
    """Round as the printed worksheets do (0.865 -> 0.87), not banker's rounding.

    The inner ``round(..., 6)`` removes binary representation error (0.865 * 100 = 86.4999...).
    """
    scale = 10.0**decimals
    return np.asarray(np.floor(np.round(as_float(value) * scale, 6) + 0.5) / scale)


def runs(mask: npt.ArrayLike) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Start and stop indices (stop exclusive) of the runs of ``True`` in a 1-D mask."""
    m = np.asarray(mask, dtype=bool)
    padded = np.concatenate([[False], m, [False]])
    change = np.flatnonzero(padded[1:] != padded[:-1])
    return change[0::2].astype(np.int64), change[1::2].astype(np.int64)


def run_duration_s(mask: npt.ArrayLike, t_s: FloatArray) -> FloatArray:
    """For every frame, the duration in seconds of the run of ``True`` it belongs to (0 outside).

    A run's duration is from its first frame to the frame after its last one (or the last frame
    plus one median frame period at the end), so a single frame lasts one period.
    """
    m = np.asarray(mask, dtype=bool)
    out = np.zeros(m.shape[0], dtype=np.float64)
    if m.size == 0:
        return out
    starts, stops = runs(m)
    ends = _frame_end_times(t_s)
    durations = ends[stops - 1] - t_s[starts]
    lengths = stops - starts
    out[m] = np.repeat(durations, lengths)
    return out


def _frame_end_times(t_s: FloatArray) -> FloatArray:
    """Time at which each frame ends: the next frame's time, the last one plus a median period."""
    if t_s.size < 2:
        return t_s + 1.0 / 30.0
    period = float(np.median(np.diff(t_s)))
    return np.concatenate([t_s[1:], [t_s[-1] + period]])


def frame_durations(t_s: FloatArray) -> FloatArray:
    """Duration each frame stands for (s): the gap to the next frame, capped at 5 median periods.

    The cap keeps a tracking dropout from being counted as a long posture.
    """
    if t_s.size == 0:
        return t_s.copy()
    ends = _frame_end_times(t_s)
    dt = ends - t_s
    if t_s.size >= 2:
        dt = np.minimum(dt, 5.0 * float(np.median(np.diff(t_s))))
    return np.asarray(dt)


def onsets(mask: npt.ArrayLike, known: npt.ArrayLike | None = None) -> BoolArray:
    """``True`` at frames where ``mask`` becomes ``True`` (the frame itself, not the one before).

    The first frame is never an onset: a posture already held when the data starts was not
    moved into during it. With ``known`` (``False`` where the value behind ``mask`` is missing)
    a frame is compared with the last known frame before it, and unknown frames are never
    onsets: a posture held in range before and after a tracking gap was not moved into
    during the gap.
    """
    m = np.asarray(mask, dtype=bool)
    if known is None:
        prev = np.concatenate([m[:1], m[:-1]])
        return np.asarray(m & ~prev)
    k = np.asarray(known, dtype=bool)
    if k.shape != m.shape:
        raise ValueError(f"onsets: known has shape {k.shape}, mask {m.shape}")
    out = np.zeros(m.shape, dtype=bool)
    idx = np.flatnonzero(k)
    if idx.size:
        seen = m[idx]
        out[idx] = seen & ~np.concatenate([seen[:1], seen[:-1]])
    return out


def rolling_rate_per_min(
    events: npt.ArrayLike, t_s: FloatArray, window_s: float = 60.0
) -> FloatArray:
    """Events per minute in a window of ``window_s`` centred on each frame.

    Near the ends the window is cut to the data and the count is scaled by the covered time,
    so a 20 s recording with 2 events reads 6/min, not 2/min.
    """
    ev = np.asarray(events, dtype=bool)
    if ev.size == 0:
        return np.zeros(0)
    cum = np.concatenate([[0], np.cumsum(ev)])
    half = window_s / 2.0
    lo, hi = _window_bounds(np.asarray(t_s), half)
    count = cum[hi] - cum[lo]
    covered = np.minimum(t_s + half, t_s[-1]) - np.maximum(t_s - half, t_s[0])
    covered = np.maximum(covered, 1.0)
    return np.asarray(count / covered * 60.0)


#: The last :func:`_window_bounds` computed: a copy of its times, the half window, the bounds.
_last_bounds: list[tuple[FloatArray, float, npt.NDArray[np.intp], npt.NDArray[np.intp]]] = []


def _window_bounds(
    t_s: FloatArray, half: float
) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """First and past-last frame within ``half`` seconds of each frame (two binary searches
    per frame). The methods ask for the same times and window once per repetition count
    (about ten times per analysis), so the last answer is kept, and reused only when the
    times compare equal to a copy of those it was computed for."""
    if _last_bounds:
        times, h, lo, hi = _last_bounds[0]
        if h == half and times.shape == t_s.shape and np.array_equal(times, t_s):
            return lo, hi
    lo = np.searchsorted(t_s, t_s - half, side="left")
    hi = np.searchsorted(t_s, t_s + half, side="right")
    _last_bounds[:] = [(t_s.copy(), half, lo, hi)]
    return lo, hi


def constant_run_duration_s(values: npt.ArrayLike, t_s: FloatArray) -> FloatArray:
    """For every frame, how long (s) ``values`` has been and stays at the frame's value.

    The run containing the frame is measured from its first to past its last frame; ``NaN``
    values form no run (duration 0). Used for "posture held > 1 min".
    """
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        return np.zeros(0)
    change = np.concatenate([[True], (v[1:] != v[:-1]) | np.isnan(v[1:]) | np.isnan(v[:-1])])
    ids = np.cumsum(change) - 1
    totals = np.bincount(ids, weights=frame_durations(t_s))
    return np.where(np.isnan(v), 0.0, totals[ids])


def increases(values: npt.ArrayLike) -> BoolArray:
    """``True`` where a score rises above the previous frame's (a movement into a worse band)."""
    v = np.asarray(values, dtype=np.float64)
    prev = np.concatenate([v[:1], v[:-1]])
    return np.asarray(v > prev)
