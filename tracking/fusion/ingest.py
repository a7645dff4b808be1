"""Cleaning of raw sensor bodies before fusion uses them (live engine and batch path alike).

A joint said to be tracked without a finite position, or with a state out of range, counts as
NotTracked; a body with every joint NotTracked is dropped; orientations are normalised (NaN
when they vanish); a missing confidence is the state's (:data:`STATE_CONFIDENCE`), clipped to
[0, 1] and zero for NotTracked joints.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from tracking import lastaxis
from tracking.body import TrackingState
from tracking.body.frame import STATE_CONFIDENCE

FloatArray = npt.NDArray[np.float64]

_NOT_TRACKED: Final = int(TrackingState.NotTracked)
#: Marks a state outside 0..2 (the engine stores raw states as uint8 with this value).
BAD_STATE: Final = 255


@dataclass(frozen=True)
class Cleaned:
    """Bodies ``(m, 25, ...)`` after cleaning: ``positions`` (m, 25, 3) (NaN where not
    finite), ``states`` (m, 25), ``orientations`` (m, 25, 4) unit or NaN, ``confidence``
    (m, 25); ``bad`` (m,) a body had bad values, ``empty`` (m,) every joint NotTracked."""

    positions: FloatArray
    states: npt.NDArray[np.uint8]
    orientations: FloatArray
    confidence: FloatArray
    bad: npt.NDArray[np.bool_]
    empty: npt.NDArray[np.bool_]


def clean_bodies(
    positions: FloatArray,
    states: npt.NDArray[np.integer],
    orientations: FloatArray,
    confidence: FloatArray,
) -> Cleaned:
    """Clean ``m`` raw bodies (see the module docstring). ``states`` outside 0..2 (or equal
    to :data:`BAD_STATE`) are bad; ``confidence`` NaN means unknown."""
    pos = np.asarray(positions, dtype=np.float64)
    st_in = np.asarray(states)
    finite = lastaxis.all_finite(pos)
    # Unsigned states (a recording's, the engine's buffer) cannot be negative: one test.
    bad_state = (st_in > 2) if st_in.dtype.kind == "u" else (st_in < 0) | (st_in > 2)
    bad = (bad_state | (~finite & (st_in != _NOT_TRACKED))).any(axis=-1)
    st = np.where(finite & ~bad_state, st_in, _NOT_TRACKED).astype(np.uint8)
    empty = (st == _NOT_TRACKED).all(axis=-1)
    pos = np.where(finite[..., None], pos, np.nan)
    ori = np.asarray(orientations, dtype=np.float64)
    norm = lastaxis.norm(ori)[..., None]
    unit = norm > 1e-6
    ori = np.where(unit, ori / np.where(unit, norm, 1.0), np.nan)  # no 0 / 0 to silence
    conf = np.asarray(confidence, dtype=np.float64)
    conf = np.where(np.isnan(conf), STATE_CONFIDENCE[st], conf)
    # np.minimum/np.maximum: np.clip's values at a fraction of its call overhead.
    conf = np.minimum(np.maximum(conf, 0.0), 1.0) * (st != _NOT_TRACKED)
    return Cleaned(pos, st, ori, conf, np.asarray(bad), np.asarray(empty))
