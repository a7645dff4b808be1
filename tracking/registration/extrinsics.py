"""The extrinsics file: every sensor's registered pose, with its quality and provenance.

A registration result is stored as a versioned JSON document (UTF-8)::

    {
      "format": "ergotrack-extrinsics",
      "version": 1,
      "created": "2025-01-31T10:12:00+00:00",        # ISO 8601, UTC
      "master": "kinect-0",
      "world_frame": "floor-aligned frame of the master camera: ...",
      "floor_aligned": true,                         # false: world = master camera space
      "method": {"name": "ours", ...},               # the pipeline and its settings
      "source": {"recording": "walk.etrec", ...},    # the data it came from
      "sensors": {
        "kinect-0": {"cam_to_world": [[...4...], ...4 rows...], "quality": {...},
                     "clock": {"base": "estimated", "offset_ns": ..., "drift_ppm": 0.0,
                               "sd_ns": ..., "note": ...}},
        ...
      },
      "pairs": [{"sensor_a": ..., "sensor_b": ..., "rms_mm": ..., ...}, ...]
    }

``cam_to_world`` maps camera-space points (metres, Kinect v2 camera space,
:mod:`tracking.conventions`) into the world frame: ``p_world = cam_to_world @ [p_cam, 1]``.
The world frame is the master camera's floor-aligned frame (``+y`` up along the master's floor
normal, the floor at ``y = 0``, the origin on the floor below the master's depth sensor, ``+z``
the master's optical axis projected onto the floor, right-handed). Without a floor estimate for
the master (``floor_aligned: false``), the world frame is the master's camera space.

``clock`` (optional) is the sensor's clock model relative to the reference clock, the master's
(:class:`~tracking.registration.clocks.SensorClock`): fusion maps the sensor's timestamps with
it. A file without clocks (written before they were stored) fuses the timestamps as they are.

``quality`` and ``pairs`` are free-form JSON objects (the figures of
:mod:`tracking.registration.quality`; a failed pair's ``failed`` reason with, where it has
one, ``failed_code`` and ``failed_params``); readers must ignore keys they do not know. A new
required key or a change of meaning bumps ``version``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from datetime import UTC, datetime
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt

from tracking.errors import ErgotrackError, ValidationError
from tracking.registration.clocks import SensorClock
from tracking.sync import ClockModel

FORMAT: Final = "ergotrack-extrinsics"
VERSION: Final = 1

WORLD_FRAME_DOC: Final = (
    "floor-aligned frame of the master camera: +y up along the master's floor normal, floor at "
    "y = 0, origin on the floor below the master's depth sensor, +z the master's optical axis "
    "projected onto the floor, right-handed, metres"
)
CAMERA_WORLD_DOC: Final = "camera space of the master camera (no floor estimate), metres"

#: Tolerance on ``R @ R.T = I`` and ``det R = 1`` when a file is read.
RIGID_ATOL: Final = 1e-6


class ExtrinsicsError(ErgotrackError):
    """An extrinsics file cannot be read or holds something other than rigid sensor poses."""

    def __init__(self, reason: str, *, path: str | Path | None = None) -> None:
        self.reason = reason
        self.path = None if path is None else Path(path)
        super().__init__(f"{self.path}: {reason}" if self.path is not None else reason)


def check_rigid(name: str, matrix: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """``matrix`` as a ``(4, 4)`` float64 rigid transform; :class:`ValidationError` saying what is
    wrong otherwise (shape, non-finite values, last row, rotation not orthonormal or a mirror)."""
    m = np.asarray(matrix, dtype=np.float64)
    if m.shape != (4, 4):
        raise ValidationError(f"{name}: expected a 4x4 matrix, got shape {m.shape}")
    if not np.isfinite(m).all():
        raise ValidationError(f"{name}: holds non-finite values")
    if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0], atol=RIGID_ATOL):
        raise ValidationError(f"{name}: last row must be [0, 0, 0, 1], got {m[3].tolist()}")
    r = m[:3, :3]
    ortho = float(np.abs(r @ r.T - np.eye(3)).max())
    if ortho > RIGID_ATOL:
        raise ValidationError(
            f"{name}: the rotation part is not orthonormal (max |R R^T - I| = {ortho:.2e}); "
            "a scaled or sheared matrix is not a camera pose"
        )
    if np.linalg.det(r) < 0:
        raise ValidationError(f"{name}: the rotation part is a reflection (det < 0)")
    return m


@dataclass(frozen=True)
class SensorExtrinsics:
    """One sensor's registered pose: ``cam_to_world`` ``(4, 4)`` float64 and its quality
    figures (JSON-able mapping: ``rms_mm``, ``chain``, ``error_metric``, ``unconstrained``...)."""

    cam_to_world: npt.NDArray[np.float64]
    quality: Mapping[str, Any] = field(default_factory=dict)
    #: The sensor's clock relative to the reference (``None``: not known, timestamps as they
    #: are).
    clock: SensorClock | None = None

    def __post_init__(self) -> None:
        m = check_rigid("cam_to_world", self.cam_to_world).copy()
        m.setflags(write=False)
        object.__setattr__(self, "cam_to_world", m)
        object.__setattr__(self, "quality", dict(self.quality))


@dataclass(frozen=True)
class Extrinsics:
    """Every sensor's pose in the world frame (the module docstring fixes the frame).

    ``sensors`` maps sensor id to :class:`SensorExtrinsics`; ``master`` is one of them and its
    pose is the master's camera-to-floor transform (identity without a floor estimate).
    ``created`` is timezone-aware (UTC when saved). ``method`` and ``source`` say how and from
    what the result was computed; ``pairs`` holds the pairwise quality figures.
    """

    master: str
    sensors: Mapping[str, SensorExtrinsics]
    created: datetime = field(default_factory=lambda: datetime.now(UTC))
    floor_aligned: bool = True
    method: Mapping[str, Any] = field(default_factory=dict)
    source: Mapping[str, Any] = field(default_factory=dict)
    pairs: tuple[Mapping[str, Any], ...] = ()

    def __post_init__(self) -> None:
        if not self.sensors:
            raise ValidationError("extrinsics: no sensors")
        if self.master not in self.sensors:
            raise ValidationError(
                f"extrinsics: master {self.master!r} is not among the sensors "
                f"{sorted(self.sensors)}"
            )
        if self.created.tzinfo is None:
            raise ValidationError("extrinsics: created must be timezone-aware")
        object.__setattr__(self, "sensors", dict(self.sensors))
        object.__setattr__(self, "method", dict(self.method))
        object.__setattr__(self, "source", dict(self.source))
        object.__setattr__(self, "pairs", tuple(dict(p) for p in self.pairs))

    def cam_to_world(self) -> dict[str, npt.NDArray[np.float64]]:
        """``{sensor_id: (4, 4) cam_to_world}`` (read-only arrays) for fusion."""
        return {sid: s.cam_to_world for sid, s in self.sensors.items()}

    def clocks(self) -> dict[str, ClockModel]:
        """``{sensor_id: ClockModel}`` of the sensors whose clock the file stores, for fusion."""
        return {sid: s.clock.model() for sid, s in self.sensors.items() if s.clock is not None}

    def clock_bases(self) -> dict[str, str]:
        """``{sensor_id: base}`` (``shared``, ``estimated``, ``truth``; ``unknown`` without a
        stored clock)."""
        return {
            sid: s.clock.base if s.clock is not None else "unknown"
            for sid, s in self.sensors.items()
        }

    def anchored(self, station_from_world: npt.ArrayLike, *, note: str) -> Extrinsics:
        """The same registration expressed in another world frame, typically the station's
        (the car body's frame), from one measured pose such as the master camera's:
        every ``cam_to_world`` becomes ``station_from_world @ cam_to_world``. ``note`` says
        what the new world frame is; it is kept in ``source["anchor"]`` and ``world_frame``."""
        t = check_rigid("station_from_world", station_from_world)
        if not note.strip():
            raise ValidationError("anchored: say what the new world frame is (note)")
        sensors = {
            sid: SensorExtrinsics(t @ s.cam_to_world, s.quality, s.clock)
            for sid, s in self.sensors.items()
        }
        anchor = {"note": note, "station_from_registered": t.tolist()}
        return replace(self, sensors=sensors, source={**self.source, "anchor": anchor})

    def to_dict(self) -> dict[str, Any]:
        """The JSON document (see the module docstring)."""
        return {
            "format": FORMAT,
            "version": VERSION,
            "created": self.created.astimezone(UTC).isoformat(),
            "master": self.master,
            "world_frame": self._world_frame(),
            "floor_aligned": self.floor_aligned,
            "method": _jsonable(self.method),
            "source": _jsonable(self.source),
            "sensors": {
                sid: {
                    "cam_to_world": s.cam_to_world.tolist(),
                    "quality": _jsonable(s.quality),
                    **({} if s.clock is None else {"clock": _jsonable(s.clock.to_dict())}),
                }
                for sid, s in self.sensors.items()
            },
            "pairs": [_jsonable(p) for p in self.pairs],
        }

    def _world_frame(self) -> str:
        anchor = self.source.get("anchor")
        if isinstance(anchor, Mapping) and anchor.get("note"):
            return f"anchored: {anchor['note']}"
        return WORLD_FRAME_DOC if self.floor_aligned else CAMERA_WORLD_DOC

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], *, path: str | Path | None = None) -> Extrinsics:
        """Parse the JSON document; :class:`ExtrinsicsError` naming the problem otherwise."""
        if not isinstance(data, Mapping):
            raise ExtrinsicsError("expected a JSON object at the top level", path=path)
        if data.get("format") != FORMAT:
            raise ExtrinsicsError(
                f"not an extrinsics file (format {data.get('format')!r}, expected {FORMAT!r})",
                path=path,
            )
        version = data.get("version")
        if not isinstance(version, int) or isinstance(version, bool):
            raise ExtrinsicsError(f"version must be an integer, got {version!r}", path=path)
        if version > VERSION:
            raise ExtrinsicsError(
                f"version {version} is newer than this ergotrack reads ({VERSION}); "
                "update ergotrack",
                path=path,
            )
        if version < 1:
            raise ExtrinsicsError(f"unknown version {version}", path=path)
        for key in ("master", "sensors", "created"):
            if key not in data:
                raise ExtrinsicsError(f"missing key {key!r}", path=path)
        raw_sensors = data["sensors"]
        if not isinstance(raw_sensors, Mapping) or not raw_sensors:
            raise ExtrinsicsError("'sensors' must be a non-empty object", path=path)
        master = data["master"]
        if master not in raw_sensors:
            raise ExtrinsicsError(
                f"master sensor {master!r} is missing from 'sensors' ({sorted(raw_sensors)})",
                path=path,
            )
        sensors: dict[str, SensorExtrinsics] = {}
        for sid, entry in raw_sensors.items():
            if not isinstance(entry, Mapping) or "cam_to_world" not in entry:
                raise ExtrinsicsError(f"sensor {sid!r}: missing 'cam_to_world'", path=path)
            try:
                matrix = np.asarray(entry["cam_to_world"], dtype=np.float64)
                raw_clock = entry.get("clock")
                clock = None if raw_clock is None else SensorClock.from_dict(raw_clock)
                sensors[str(sid)] = SensorExtrinsics(matrix, entry.get("quality", {}), clock)
            except (ValueError, TypeError) as exc:
                raise ExtrinsicsError(f"sensor {sid!r}: {exc}", path=path) from None
        try:
            created = datetime.fromisoformat(str(data["created"]))
        except ValueError:
            raise ExtrinsicsError(
                f"'created' is not an ISO date: {data['created']!r}", path=path
            ) from None
        if created.tzinfo is None:
            created = created.replace(tzinfo=UTC)
        pairs = data.get("pairs", [])
        if not isinstance(pairs, list) or not all(isinstance(p, Mapping) for p in pairs):
            raise ExtrinsicsError("'pairs' must be a list of objects", path=path)
        return cls(
            master=str(master),
            sensors=sensors,
            created=created,
            floor_aligned=bool(data.get("floor_aligned", True)),
            method=data.get("method", {}),
            source=data.get("source", {}),
            pairs=tuple(pairs),
        )

    def require(self, sensor_ids: list[str] | tuple[str, ...]) -> None:
        """:class:`ExtrinsicsError` naming the sensors of ``sensor_ids`` without a pose here."""
        missing = [s for s in sensor_ids if s not in self.sensors]
        if missing:
            raise ExtrinsicsError(
                f"no registered pose for sensor(s) {missing}; the file has {sorted(self.sensors)}; "
                "register again with every sensor of the rig"
            )


def _jsonable(value: Any) -> Any:
    """``value`` with numpy scalars/arrays as Python numbers/lists and NaN/inf as ``None``
    (JSON has no NaN)."""
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return _jsonable(value.item())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Path):
        return str(value)
    return value


def save_extrinsics(path: str | Path, ext: Extrinsics) -> None:
    """Write ``ext`` as JSON to ``path`` (through a temporary file, so a failure mid-way leaves
    an existing file untouched)."""
    path = Path(path)
    text = json.dumps(ext.to_dict(), indent=2, allow_nan=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.part")
    tmp.write_text(text + "\n", encoding="utf-8")
    tmp.replace(path)


def load_extrinsics(path: str | Path) -> Extrinsics:
    """Read an extrinsics file; :class:`ExtrinsicsError` (an :class:`ErgotrackError`) naming the
    file and the problem when it is missing, not JSON, of another format or version, lacks the
    master or a ``cam_to_world``, or holds a matrix that is not rigid."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ExtrinsicsError(f"cannot read the file ({exc})", path=path) from None
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ExtrinsicsError(f"not valid JSON (line {exc.lineno}: {exc.msg})", path=path) from None
    return Extrinsics.from_dict(data, path=path)
