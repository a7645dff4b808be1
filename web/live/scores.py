"""Live RULA and REBA per tracked person, from each fused frame (a few ms per person).

Each person (fusion tracking id) keeps a short sliding window of its last frames; the window is
scored with the engine's per-frame scoring (``ergonomics.scoring.score_frames`` on the angles
of ``ergonomics.angles.body``), the same code ``analyze_series`` runs, without the interval
search, EAWS, NIOSH and reach that a live number does not need. The last frame's score is sent.
The task data (loads) come from the station, as in the sheets (``web.live.inputs``).
"""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np

from ergonomics.angles.body import WORLD_UP, angles_from_positions, masked_positions
from ergonomics.inputs import StationInput
from ergonomics.scoring import score_frames
from tracking.body import Body, JointSeries, SensorFrame, TrackingState
from tracking.body.joints import N_JOINTS

#: Frames per person in the sliding window (~0.17 s at 30 Hz).
WINDOW = 5
#: A person not seen for this many frames is forgotten.
FORGET_AFTER = 90
METHODS = ("rula", "reba")


def _joints(body: Body) -> list[list[float] | None]:
    pos = np.asarray(body.positions, dtype=float)
    ok = (np.asarray(body.states) != TrackingState.NotTracked) & np.isfinite(pos).all(axis=1)
    return [[round(float(v), 3) for v in pos[j]] if ok[j] else None for j in range(N_JOINTS)]


def _number(x: float) -> float | None:
    return round(float(x), 1) if np.isfinite(x) else None


class LiveScorer:
    """Scores of every person in a stream of fused frames (one per SSE connection)."""

    def __init__(self, window: int = WINDOW) -> None:
        self.window = window
        self._seen: dict[int, tuple[int, deque[tuple[int, Body]]]] = {}
        self._count = 0

    def persons(
        self, frame: SensorFrame, station: StationInput | None = None
    ) -> list[dict[str, Any]]:
        """``[{"id", "joints": 25 x [x, y, z] or null, "rula": {"score", "level"}, "reba"}]``,
        scored with ``station``'s task data (``web.live.inputs``; ``None``: the defaults)."""
        self._count += 1
        out = []
        for body in frame.bodies:
            _, window = self._seen.get(body.tracking_id, (0, deque(maxlen=self.window)))
            if window and window[-1][0] >= frame.timestamp_ns:
                window.clear()  # the clock went back (a restarted service)
            window.append((frame.timestamp_ns, body))
            self._seen[body.tracking_id] = (self._count, window)
            scores = score(window, station)
            out.append({"id": str(body.tracking_id), "joints": _joints(body)} | scores)
        self._seen = {k: v for k, v in self._seen.items() if self._count - v[0] <= FORGET_AFTER}
        return out


def score(
    window: deque[tuple[int, Body]] | list[tuple[int, Body]], station: StationInput | None = None
) -> dict[str, Any]:
    """RULA and REBA of the last frame of ``window`` (world frame, y up) with ``station``'s
    entered task data (``None``: the engine's defaults)."""
    series = JointSeries(
        timestamp_ns=np.array([t for t, _ in window], dtype=np.int64),
        positions=np.stack([np.asarray(b.positions, dtype=float) for _, b in window]),
        states=np.stack([np.asarray(b.states, dtype=np.uint8) for _, b in window]),
        orientations=np.full((len(window), N_JOINTS, 4), np.nan),
    )
    angles = angles_from_positions(masked_positions(series), series, up=WORLD_UP)
    frames = score_frames(angles, station, list(METHODS))
    return {
        m: {
            "score": _number(frames.methods[m].score[-1]),
            "level": _number(frames.methods[m].level[-1]),
        }
        for m in METHODS
    }
