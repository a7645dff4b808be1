"""A sensor frame as JSON, and back (the ``application/json`` representation).

::

    {"sensor_id": "k1", "frame_number": 812, "timestamp_ns": 27066666400,
     "floor_plane": [a, b, c, d] | null,
     "bodies": [{"tracking_id": 72057594037931648, "hand_left": "Open", "hand_right": "Unknown",
                 "positions": [[x, y, z] x 25], "states": [2, ...], "orientations":
                 [[x, y, z, w] | null x 25], "confidence": [1.0, ...]}]}

Joints come in Kinect v2 SDK order (the service description lists their names); missing
values are ``null``. Positions in metres in the sensor's camera space (the fusion service:
world frame); ``timestamp_ns`` is the capture time on the sensor's clock. ``tracking_id`` is a
64-bit integer: JavaScript clients should parse it as a BigInt (or read ``tracking_id_str``).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from tracking.body import N_JOINTS, Body, HandState, SensorFrame
from tracking.body.frame import STATE_CONFIDENCE
from tracking.conventions import MAX_BODIES
from tracking.errors import ValidationError


def significant(arr: np.ndarray) -> np.ndarray:
    """``arr`` rounded to 7 significant digits, the precision RDF doubles are written with
    (rdflib's Turtle ``%e``): both representations carry exactly the same numbers, about
    1 µm for coordinates below 10 m."""
    a = np.asarray(arr, dtype=np.float64)
    if not a.size:
        return a
    # Python formats each value as ``np.char.mod("%.6e")`` does, at less than half its cost.
    return np.array([float(f"{v:.6e}") for v in a.ravel().tolist()]).reshape(a.shape)


def _rows(arr: np.ndarray) -> list[list[float] | None]:
    out: list[list[float] | None] = []
    for row in significant(arr).tolist():
        out.append(None if any(math.isnan(v) for v in row) else row)
    return out


def frame_to_json(frame: SensorFrame) -> dict[str, Any]:
    """The JSON object (a dict ready for ``json.dumps``) of one frame."""
    floor = frame.floor_plane
    return {
        "sensor_id": frame.sensor_id,
        "frame_number": frame.frame_number,
        "timestamp_ns": frame.timestamp_ns,
        "floor_plane": None if np.isnan(floor).any() else significant(floor).tolist(),
        "bodies": [
            {
                "tracking_id": b.tracking_id,
                "tracking_id_str": str(b.tracking_id),
                "hand_left": b.hand_left.name,
                "hand_right": b.hand_right.name,
                "positions": _rows(b.positions),
                "states": b.states.tolist(),
                "orientations": _rows(b.orientations),
                "confidence": np.asarray(b.confidence).round(4).tolist(),
            }
            for b in frame.bodies
        ],
    }


@dataclass(frozen=True, eq=False)
class FrameArrays:
    """One frame's ``n`` bodies as arrays, as :func:`frame_arrays_from_json` reads them:
    ``tracking_id`` (n,) uint64, ``positions`` (n, 25, 3) m, ``states`` (n, 25) uint8,
    ``orientations`` (n, 25, 4) ``(x, y, z, w)``, ``confidence`` (n, 25), ``hands`` (n, 2)
    :class:`~tracking.body.HandState` values, ``floor_plane`` (4,); NaN where missing."""

    sensor_id: str
    frame_number: int
    timestamp_ns: int
    tracking_id: npt.NDArray[np.uint64]
    positions: npt.NDArray[np.float64]
    states: npt.NDArray[np.uint8]
    orientations: npt.NDArray[np.float64]
    confidence: npt.NDArray[np.float64]
    hands: npt.NDArray[np.uint8]
    floor_plane: npt.NDArray[np.float64]

    def to_sensor_frame(self) -> SensorFrame:
        """The same frame as :class:`~tracking.body.SensorFrame` (one :class:`Body` each)."""
        bodies = tuple(
            Body(
                tracking_id=int(self.tracking_id[i]),
                positions=self.positions[i],
                states=self.states[i],
                orientations=self.orientations[i],
                hand_left=HandState(int(self.hands[i, 0])),
                hand_right=HandState(int(self.hands[i, 1])),
                confidence=self.confidence[i],
            )
            for i in range(self.tracking_id.shape[0])
        )
        return SensorFrame(
            self.sensor_id, self.frame_number, self.timestamp_ns, bodies, self.floor_plane
        )


_NAN3 = [math.nan] * 3
_NAN4 = [math.nan] * 4
_UINT64_MAX = 2**64 - 1


def _rows_array(value: Any, cols: int, what: str) -> npt.NDArray[np.float64]:
    """A (25, cols) array from 25 rows of ``cols`` numbers, ``null`` rows and values as NaN."""
    if value is None:
        return np.full((N_JOINTS, cols), np.nan)
    if not isinstance(value, list) or len(value) != N_JOINTS:
        raise ValidationError(f"{what}: expected a list of {N_JOINTS}, got {type(value).__name__}")
    nan = _NAN3 if cols == 3 else _NAN4
    try:
        a = np.array([nan if r is None else r for r in value], dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValidationError(
            f"{what}: expected {N_JOINTS} rows of {cols} numbers ({exc})"
        ) from None
    if a.shape != (N_JOINTS, cols):
        raise ValidationError(f"{what}: expected {N_JOINTS} rows of {cols} numbers")
    return a


def _joint_values(value: Any, what: str) -> npt.NDArray[np.float64]:
    if not isinstance(value, list) or len(value) != N_JOINTS:
        raise ValidationError(f"{what}: expected a list of {N_JOINTS}, got {type(value).__name__}")
    try:
        a = np.array(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ValidationError(f"{what}: expected {N_JOINTS} numbers ({exc})") from None
    if a.shape != (N_JOINTS,):
        raise ValidationError(f"{what}: expected {N_JOINTS} numbers")
    return a


def _integer(value: Any, what: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValidationError(f"{what}: expected an integer, got {value!r}")
    return value


def frame_arrays_from_json(data: Any) -> FrameArrays:
    """Parse :func:`frame_to_json` output into arrays, strictly (:class:`ValidationError` says
    what is wrong), without building a :class:`Body` per body: the fusion service's input
    path, and under :func:`frame_from_json`."""
    if not isinstance(data, Mapping):
        raise ValidationError(f"a frame must be a JSON object, got {type(data).__name__}")
    try:
        sensor_id = data["sensor_id"]
        if not isinstance(sensor_id, str) or not sensor_id:
            raise ValidationError(f"sensor_id: expected a non-empty string, got {sensor_id!r}")
        frame_number = _integer(data["frame_number"], "frame_number")
        if frame_number < 0:
            raise ValidationError(f"frame_number: must be >= 0, got {frame_number}")
        timestamp_ns = _integer(data["timestamp_ns"], "timestamp_ns")
        raw = data.get("bodies", [])
        if not isinstance(raw, list):
            raise ValidationError(f"bodies: expected a list, got {type(raw).__name__}")
        if len(raw) > MAX_BODIES:
            raise ValidationError(
                f"bodies: the Kinect v2 tracks at most {MAX_BODIES}, got {len(raw)}"
            )
        n = len(raw)
        tid = np.zeros(n, dtype=np.uint64)
        pos = np.empty((n, N_JOINTS, 3))
        ori = np.empty((n, N_JOINTS, 4))
        states = np.empty((n, N_JOINTS))
        conf = np.empty((n, N_JOINTS))
        hands = np.zeros((n, 2), dtype=np.uint8)
        ids = []
        for i, b in enumerate(raw):
            if not isinstance(b, Mapping):
                raise ValidationError(f"bodies[{i}]: expected an object")
            t = b["tracking_id"]
            t = int(t) if isinstance(t, str) else _integer(t, f"bodies[{i}].tracking_id")
            if not 0 <= t <= _UINT64_MAX:
                raise ValidationError(f"tracking_id: {t} is outside the 64-bit unsigned range")
            ids.append(t)
            tid[i] = t
            pos[i] = _rows_array(b["positions"], 3, f"bodies[{i}].positions")
            ori[i] = _rows_array(b.get("orientations"), 4, f"bodies[{i}].orientations")
            states[i] = _joint_values(b["states"], f"bodies[{i}].states")
            c = b.get("confidence")
            conf[i] = np.nan if c is None else _joint_values(c, f"bodies[{i}].confidence")
            hands[i, 0] = _hand(b.get("hand_left", "Unknown"), f"bodies[{i}].hand_left")
            hands[i, 1] = _hand(b.get("hand_right", "Unknown"), f"bodies[{i}].hand_right")
        if len(set(ids)) != n:
            raise ValidationError(f"bodies: tracking ids must be distinct, got {ids}")
        if n and not ((states == 0) | (states == 1) | (states == 2)).all():
            raise ValidationError(
                f"states: tracking states are 0, 1 or 2, got {sorted(set(states.ravel().tolist()))}"
            )
        if n and np.any((conf < 0) | (conf > 1)):
            raise ValidationError("confidence: values must lie in [0, 1]")
        floor = data.get("floor_plane")
        plane = np.full(4, np.nan) if floor is None else _array(floor, (4,), "floor_plane")
    except KeyError as exc:
        raise ValidationError(f"frame JSON lacks the field {exc.args[0]!r}") from None
    except (TypeError, ValueError) as exc:
        if isinstance(exc, ValidationError):
            raise
        raise ValidationError(f"frame JSON holds a bad value ({exc})") from None
    # Missing confidences follow the tracking state, as :class:`Body` fills them in.
    st8 = states.astype(np.uint8)
    conf = np.where(np.isnan(conf), STATE_CONFIDENCE[st8], conf)
    return FrameArrays(
        sensor_id, frame_number, timestamp_ns, tid, pos, st8, ori, conf, hands, plane
    )


def _array(value: Any, shape: tuple[int, ...], what: str) -> np.ndarray:
    if value is None:
        return np.full(shape, np.nan)
    if not isinstance(value, list) or len(value) != shape[0]:
        raise ValidationError(f"{what}: expected a list of {shape[0]}, got {type(value).__name__}")
    if len(shape) == 1:
        return np.array([np.nan if v is None else v for v in value], dtype=np.float64)
    rows = [_array(v, shape[1:], f"{what}[{i}]") for i, v in enumerate(value)]
    return np.array(rows, dtype=np.float64)


def _hand(value: Any, what: str) -> HandState:
    if isinstance(value, str) and value in HandState.__members__:
        return HandState[value]
    raise ValidationError(f"{what}: expected one of {list(HandState.__members__)}, got {value!r}")


def frame_from_json(data: Mapping[str, Any]) -> SensorFrame:
    """Parse :func:`frame_to_json` output strictly; :class:`ValidationError` says what is wrong.

    The checks are :func:`frame_arrays_from_json`'s (one parser for both paths), then each
    body is built as a :class:`Body`, which checks its arrays once more."""
    return frame_arrays_from_json(data).to_sensor_frame()
