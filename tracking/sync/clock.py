"""Sensor clocks against the reference clock, and NTP-style offset estimates.

A sensor's clock reads ``t_sensor = t_ref + offset_ns + drift_ppm * 1e-6 * t_ref``
(the same model the simulator's ground truth uses, :class:`~tracking.recording.SensorTruth`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from tracking.errors import ValidationError


@dataclass(frozen=True)
class ClockModel:
    """Offset (ns) and drift (ppm) of a sensor clock relative to the reference clock."""

    offset_ns: int = 0
    drift_ppm: float = 0.0

    def __post_init__(self) -> None:
        if not np.isfinite(self.drift_ppm) or abs(self.drift_ppm) > 1e4:
            raise ValidationError(
                f"drift_ppm: expected a finite drift below 1e4 ppm, got {self.drift_ppm}"
            )

    def to_reference(self, sensor_ns: npt.ArrayLike) -> npt.NDArray[np.int64]:
        """Reference-clock instants (ns) of sensor-clock timestamps (ns)."""
        t = np.asarray(sensor_ns, dtype=np.int64)
        # int64 arithmetic for the offset keeps nanoseconds exact at epoch-sized values.
        shifted = t - np.int64(self.offset_ns)
        if self.drift_ppm == 0.0:
            return shifted
        return shifted - np.rint(
            shifted * (self.drift_ppm * 1e-6 / (1 + self.drift_ppm * 1e-6))
        ).astype(np.int64)

    def to_reference_ns(self, sensor_ns: int) -> int:
        """:meth:`to_reference` of one timestamp in plain Python integers (the same rounding,
        half to even; a numpy call per frame costs more than the arithmetic)."""
        shifted = int(sensor_ns) - int(self.offset_ns)
        if self.drift_ppm == 0.0:
            return shifted
        return shifted - round(shifted * (self.drift_ppm * 1e-6 / (1 + self.drift_ppm * 1e-6)))

    def to_sensor(self, reference_ns: npt.ArrayLike) -> npt.NDArray[np.int64]:
        """Sensor-clock readings (ns) at reference-clock instants (ns)."""
        t = np.asarray(reference_ns, dtype=np.int64)
        return t + np.int64(self.offset_ns) + np.rint(t * (self.drift_ppm * 1e-6)).astype(np.int64)


@dataclass(frozen=True)
class OffsetSample:
    """One NTP-style exchange: ``offset_ns`` of the remote clock and the round-trip ``delay_ns``."""

    offset_ns: int
    delay_ns: int


def ntp_sample(t0: int, t1: int, t2: int, t3: int) -> OffsetSample:
    """Offset and delay from one request (RFC 5905, section 8).

    ``t0`` request sent (local clock), ``t1`` request received (remote), ``t2`` reply sent
    (remote), ``t3`` reply received (local); all ns. ``offset = ((t1 - t0) + (t2 - t3)) / 2`` is
    how far the remote clock is ahead; ``delay = (t3 - t0) - (t2 - t1)``.
    """
    delay = (t3 - t0) - (t2 - t1)
    if delay < 0:
        raise ValidationError(
            f"round trip with negative delay ({delay} ns): timestamps out of order "
            f"(t0={t0}, t1={t1}, t2={t2}, t3={t3})"
        )
    return OffsetSample(offset_ns=((t1 - t0) + (t2 - t3)) // 2, delay_ns=delay)


def best_offset(samples: list[OffsetSample]) -> OffsetSample:
    """The sample with the shortest round trip: its offset has the smallest error bound
    (``delay / 2``), the NTP clock filter's rule."""
    if not samples:
        raise ValidationError("no round-trip samples to estimate a clock offset from")
    return min(samples, key=lambda s: s.delay_ns)
