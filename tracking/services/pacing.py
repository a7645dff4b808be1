"""When the fusion service fuses: the live fused instants and the moment each is due.

A fused instant ``t`` interpolates every sensor between its frames before and after ``t``, so
it can be fused as soon as every live sensor has a frame at or after ``t``. A sensor whose
next frame is overdue (a period after its newest capture, plus its own usual transport and a
margin: :meth:`FusionPacer.grace_ns`) is not waited for: the frame was dropped, or is later
than this sensor's frames ever are, and a dropped frame leaves a gap that is never
interpolated across anyway (``AlignConfig.max_gap_ns``), so waiting for it would only add
latency. Every instant is fused at the latest once the interpolation delay has passed
(``t + delay_ns`` on the reference clock), with whatever has arrived.

The instants lie on a grid one period apart whose phase follows the cameras' phases: unsynced
cameras capture at their own phases within a period, and the wait for the last of them is
shortest right after the widest gap between two cameras' phases, so the grid sits just
before the capture phase that follows that gap (``margin_ns`` earlier, for timestamp jitter).
With every camera in phase the fused frame is due as soon as the last camera's frame arrives.
"""

from __future__ import annotations

from collections import deque
from itertools import pairwise

from tracking.conventions import NS_PER_MS, NS_PER_S

#: Arrival lags kept per sensor, and how often (in frames) its grace is recomputed from them.
LAG_FRAMES = 90
GRACE_EVERY = 15


class FusionPacer:
    """Picks the fused instants (reference clock, ns) from the frames' reference timestamps.

    Feed :meth:`observe` with every frame pushed into the engine (with its arrival time), ask
    :meth:`due` what to fuse now (or when to ask again), and tell :meth:`fused` what was
    fused.
    """

    def __init__(
        self,
        period_ns: int,
        delay_ns: int,
        *,
        margin_ns: int = 2 * NS_PER_MS,
        rephase_ns: int = NS_PER_S,
        max_behind: int = 3,
        grace_min_ns: int = 4 * NS_PER_MS,
    ) -> None:
        if period_ns <= 0 or delay_ns < 0:
            raise ValueError(f"period_ns must be > 0 and delay_ns >= 0: {period_ns}, {delay_ns}")
        self.period_ns = int(period_ns)
        self.delay_ns = int(delay_ns)
        self.margin_ns = int(margin_ns)
        self.rephase_ns = int(rephase_ns)
        self.max_behind = int(max_behind)
        self.grace_min_ns = int(grace_min_ns)
        self.newest: dict[str, int] = {}
        #: Each sensor's last arrival lags (arrival less capture, ns) and the grace they give.
        self._lags: dict[str, deque[int]] = {}
        self._grace: dict[str, int] = {}
        self.last: int | None = None
        self.phase_ns: int | None = None
        self._phased_at: int | None = None
        #: Instants fused once every live sensor had a frame after them; once every one had
        #: that frame or was overdue with it (:meth:`grace_ns`); at their deadline.
        self.when_ready = 0
        self.when_missing = 0
        self.at_deadline = 0
        #: Instants never fused: the service was more than ``max_behind`` periods behind.
        self.skipped = 0

    def observe(self, sensor_id: str, t_ref_ns: int, arrived_ns: int | None = None) -> None:
        """A frame of ``sensor_id`` captured at ``t_ref_ns`` (reference clock) has arrived (at
        ``arrived_ns``, same clock: its lag sets how long a next frame is waited for)."""
        if t_ref_ns > self.newest.get(sensor_id, -(2**62)):
            self.newest[sensor_id] = int(t_ref_ns)
        if arrived_ns is not None:
            lags = self._lags.get(sensor_id)
            if lags is None:
                lags = self._lags[sensor_id] = deque(maxlen=LAG_FRAMES)
            lags.append(int(arrived_ns) - int(t_ref_ns))
            if len(lags) % GRACE_EVERY == 0:
                self._grace[sensor_id] = max(lags)

    def grace_ns(self, sensor_id: str) -> int:
        """How long after a sensor's next frame should have been captured (its newest plus a
        period) it is still waited for: the longest of its last :data:`LAG_FRAMES` arrival
        lags (capture to arrival, the transport of this sensor on this machine now) plus
        ``margin_ns``, at least ``grace_min_ns`` (timestamp jitter) and at most the delay; the
        delay until :data:`GRACE_EVERY` lags are known. The longest, not a percentile: a frame
        given up on that then arrives costs the instant that sensor's view, so a frame is only
        taken for dropped once it is later than any of the last few seconds' were."""
        lag = self._grace.get(sensor_id)
        if lag is None:
            return self.delay_ns
        return min(self.delay_ns, max(self.grace_min_ns, lag + self.margin_ns))

    def live(self) -> list[int]:
        """The newest timestamps of the sensors waited for: those at most one period plus
        the delay behind the newest sensor (a dead or slow one is not waited for)."""
        if not self.newest:
            return []
        top = max(self.newest.values())
        return [n for n in self.newest.values() if n >= top - self.delay_ns - self.period_ns]

    def _phase(self, live: list[int]) -> int:
        """The grid's phase: just before the capture phase that follows the widest gap."""
        p = self.period_ns
        residues = sorted(n % p for n in live)
        gaps = [b - a for a, b in pairwise(residues)]
        gaps.append(residues[0] + p - residues[-1])
        widest = max(range(len(gaps)), key=gaps.__getitem__)
        after = residues[(widest + 1) % len(residues)]
        return (after - self.margin_ns) % p

    def _grid_floor(self, t: int) -> int:
        """The latest grid instant at or before ``t``."""
        assert self.phase_ns is not None
        return t - (t - self.phase_ns) % self.period_ns

    def due(self, now_ns: int) -> tuple[int | None, int | None]:
        """``(instant, None)``: fuse ``instant`` now; ``(None, wake_ns)``: nothing is due
        before ``wake_ns`` (reference clock) unless a frame arrives; ``(None, None)``: no
        frames yet. Due instants come one at a time, oldest first; more than ``max_behind``
        periods behind, the stale ones are skipped (:attr:`skipped`)."""
        live = self.live()
        if not live:
            return None, None
        top = max(live)
        if self._phased_at is None or top - self._phased_at >= self.rephase_ns:
            self.phase_ns = self._phase(live)
            self._phased_at = top
        p = self.period_ns
        # The first instant not fused yet: half a period after the last at least (a new
        # phase may move the grid by less than a period).
        floor = top - self.delay_ns - p if self.last is None else self.last + p // 2
        first = self._grid_floor(floor) + p
        # Every live sensor has a frame at or after this instant: fuse the newest such.
        complete = self._grid_floor(min(live))
        # The same, counting the frames a sensor is overdue with as delivered (they were
        # dropped: nothing is interpolated across the gap they leave).
        covered, give_up = [], first + self.delay_ns
        for sid, n in self.newest.items():
            if n < top - self.delay_ns - p:
                continue  # not live
            grace = self.grace_ns(sid)
            missed = max(0, (now_ns - grace - n) // p)
            covered.append(n + missed * p)
            if n + missed * p < first:
                give_up = min(give_up, n + (missed + 1) * p + grace)
        ready = self._grid_floor(min(covered))
        # The delay has passed for this one: fuse it even without every sensor's frame.
        overdue = self._grid_floor(max(now_ns, top) - self.delay_ns)
        newest = max(ready, overdue)
        if newest < first:
            return None, give_up
        # Never an instant that has not happened yet: a sensor's clock offset estimated short
        # (a slow round trip) stamps its frames in the future of this clock.
        if first > now_ns:
            return None, first
        newest = min(newest, self._grid_floor(now_ns))
        # Every instant in turn (a frame or two behind is jitter, and each fused frame
        # counts); more than ``max_behind`` periods behind, the stale ones are skipped.
        instant = first
        if self.last is None:
            instant = newest  # the first instant: the newest due, nothing is behind yet
        elif newest - first > self.max_behind * p:
            instant = newest
            self.skipped += (newest - first) // p
        if instant <= complete:
            self.when_ready += 1
        elif instant <= ready:
            self.when_missing += 1
        else:
            self.at_deadline += 1
        return instant, None

    def fused(self, instant_ns: int) -> None:
        self.last = int(instant_ns)
