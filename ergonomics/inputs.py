"""Station and task data an expert enters: what no skeleton shows.

Loads, forces, coupling, grip and support, muscle-use overrides, cycle and shift data, reach
targets and lift descriptions come from a TOML file (``ergonomics analyze --station FILE``)::

    [station]
    name = "roof antenna"
    cycle_time_s = 60.0        # EAWS s/min basis; default: the analysed duration
    gender = "m"               # EAWS/KIM load ratings

    [defaults]                 # applies to frames outside every [[task]]
    load_kg = 0.0

    [[task]]
    name = "screwing"
    start_s = 12.0
    end_s = 30.0
    load_kg = 1.5
    force_n = 40.0             # scored with the load as max(load_kg, force_n / g)
    load_pattern = "repeated"  # intermittent | static | repeated

    [[lift]]
    name = "battery module"
    weight_kg = 12.0
    coupling = "fair"

    [[target]]
    name = "antenna mount"
    position_m = [0.1, 1.95, -0.45]

    [[posture]]                # captured as a named reference posture
    name = "screwing posture"
    task = "screwing"          # its most typical frame; left out: the whole analysed series

    [eaws]
    accessibility = "complicated"

Every field has a documented default (the dataclass defaults below). Results name each value's
provenance: ``entered`` with note ``"default"`` where the file left a field out.
"""

from __future__ import annotations

import dataclasses
import functools
import tomllib
import types
import typing
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path
from typing import Any, Literal, TypeVar, Union, get_args, get_origin, get_type_hints

import numpy as np
import scipy.constants

from ergonomics.anthropometry import DEFAULT_POPULATION, POPULATIONS, BodySize
from ergonomics.provenance import Sourced, derived, entered
from tracking.errors import ValidationError

LoadPattern = Literal["intermittent", "static", "repeated"]
RebaCoupling = Literal["good", "fair", "poor", "unacceptable"]
NioshCoupling = Literal["good", "fair", "poor"]
Duration = Literal["short", "moderate", "long"]
Gender = Literal["m", "f"]

MAX_LOAD_KG = 1000.0
#: Largest action force accepted, N.
MAX_FORCE_N = 10_000.0
#: Standard acceleration of gravity, m/s² (CGPM 1901, ISO 80000-3): force N -> load kg.
STANDARD_GRAVITY: float = scipy.constants.g
#: The provenance note of a load scored from the entered force.
FROM_FORCE = "derived from entered force"


@dataclass(frozen=True)
class TaskInput:
    """Expert data for one task (a time window) or, as ``[defaults]``, for the whole recording.

    Attributes
    ----------
    name
        Task name.
    start_s, end_s
        The window in seconds from the start of the recording (``None``: from the start / to
        the end).
    load_kg
        Mass handled, kg. 0. Scored with ``force_n`` as :attr:`scored_load_kg`.
    force_n
        Action force exerted, N. 0. RULA (McAtamney & Corlett 1993, "force/load", steps 8/15)
        and REBA (Hignett & McAtamney 2000, "load/force") rate a load or a force in one item,
        in kg, and the OWAS load class is "load or force" (see
        ``../shared/reference/ergonomics-methods.md`` 2.1.4, 2.2.3, 2.3): the force is
        scored as the mass whose weight it equals, ``force_n / g`` with the standard gravity
        ``g`` = 9.80665 m/s² (``scipy.constants.g``; CGPM 1901), and the larger of the two is
        scored (:attr:`scored_load_kg`). Not a lift (NIOSH) and not an EAWS section 3 load
        (forces are EAWS section 2, entered as points).
    load_pattern
        ``intermittent`` (default), ``static`` or ``repeated`` (RULA force/load).
    shock
        Shock or rapid build-up of force (RULA, REBA). False.
    coupling
        Hand coupling, REBA: good (default), fair, poor, unacceptable.
    arm_supported
        Arm supported or person leaning (RULA/REBA −1, ISO 11226). False.
    trunk_supported
        Full trunk support (ISO 11226). False.
    seated, back_support
        The worker sits (RULA legs, REBA legs, OWAS legs 1, EAWS sitting lines). False.
    wrist_twist_end_of_range
        RULA wrist twist 2 (Kinect v2 cannot see wrist twist). False (mid-range, 1).
    wrist_deviated
        Wrist bent from the midline (RULA +1, REBA +1). False.
    wrist_bend_deg
        Entered wrist flexion/extension (degrees) for RULA/REBA. ``None`` (default): neutral
        (0 deg), or the measured bend where ``wrist_measured`` says so.
    wrist_measured
        Score the wrist bend measured from the Kinect hand joints (where Elbow, Wrist, Hand and
        HandTip are all Tracked) instead of the entered one. False (default): the methods note
        rates Kinect v2 wrist flexion "not reliable, expert input" (a 0.1 m wrist-hand segment
        with hand-joint noise of several mm reads as 5-20 deg of bend), and on the simulated
        workshop the measured bend agrees less with the true wrist than the neutral default
        does (``ergotrack bench ergonomics``, ``methods_wrist_measured``; docs/benchmarks.md).
    muscle_use
        RULA muscle use and REBA static/repeated activity: ``None`` (default) derives them
        from the motion; True/False overrides.
    rapid_changes
        REBA activity +1 for rapid large-range changes or an unstable base. False.
    """

    name: str = "whole recording"
    start_s: float | None = None
    end_s: float | None = None
    load_kg: float = 0.0
    force_n: float = 0.0
    load_pattern: LoadPattern = "intermittent"
    shock: bool = False
    coupling: RebaCoupling = "good"
    arm_supported: bool = False
    trunk_supported: bool = False
    seated: bool = False
    back_support: bool = False
    wrist_twist_end_of_range: bool = False
    wrist_deviated: bool = False
    wrist_bend_deg: float | None = None
    wrist_measured: bool = False
    muscle_use: bool | None = None
    rapid_changes: bool = False
    entered_fields: frozenset[str] = field(default=frozenset(), compare=False)

    def __post_init__(self) -> None:
        _check_fields(self, f"task {self.name!r}")
        _check_load("load_kg", self.load_kg)
        _check_force("force_n", self.force_n)
        if self.wrist_bend_deg is not None and not -180.0 <= self.wrist_bend_deg <= 180.0:
            raise ValidationError(
                f"task {self.name!r}: wrist_bend_deg: expected an angle in -180..180 degrees, "
                f"got {self.wrist_bend_deg!r}"
            )
        if self.start_s is not None and self.end_s is not None and self.end_s <= self.start_s:
            raise ValidationError(
                f"task {self.name!r}: end_s ({self.end_s}) must be after start_s ({self.start_s})"
            )

    def sourced(self, name: str) -> Sourced[Any]:
        """Field ``name`` with its provenance (entered, or entered default)."""
        return entered(getattr(self, name), "" if name in self.entered_fields else "default")

    @property
    def force_decides(self) -> bool:
        """Whether the force, as kg (``force_n / g``), outweighs the load."""
        return self.force_n / STANDARD_GRAVITY > self.load_kg

    @property
    def scored_load_kg(self) -> float:
        """The load RULA, REBA and OWAS score: ``max(load_kg, force_n / g)``, kg."""
        return max(self.load_kg, self.force_n / STANDARD_GRAVITY)

    def scored_load(self) -> Sourced[float]:
        """:attr:`scored_load_kg` with its provenance: derived from the entered force where
        the force decides, else the entered load."""
        if self.force_decides:
            return derived(
                self.scored_load_kg,
                f"{FROM_FORCE} ({self.force_n:g} N / {STANDARD_GRAVITY:g} m/s² > "
                f"{self.load_kg:g} kg load)",
            )
        return self.sourced("load_kg")


#: The entered lift geometry's fields and their upper limits (cm, degrees), lower limit 0.
LIFT_GEOMETRY_LIMITS: dict[str, float] = {
    "h_origin_cm": 200.0,
    "v_origin_cm": 300.0,
    "h_destination_cm": 200.0,
    "v_destination_cm": 300.0,
    "a_deg": 180.0,
}


@dataclass(frozen=True)
class LiftInput:
    """A lift to screen (NIOSH RNLE, EAWS section 3).

    ``origin_s``/``destination_s`` give the instants of the lift's origin and destination;
    left out, the lift is detected from the hand trajectory. ``frequency_per_min`` left out is
    derived from the detected lifts. ``max_weight_kg`` defaults to ``weight_kg``.

    The lift's geometry as measured at the workplace (NIOSH job analysis worksheet, Waters et
    al. 1994): ``v_origin_cm``/``v_destination_cm`` the hands' height above the floor,
    ``h_origin_cm``/``h_destination_cm`` their horizontal distance from the ankles' midpoint,
    ``a_deg`` the asymmetry angle. All five entered, the lift is rated from them: they belong to
    this task, while a lift detected in the hand trajectory may be any hand movement of the
    recording (reaching overhead and back reads as a lift too).
    """

    name: str = "lift"
    weight_kg: float = 0.0
    max_weight_kg: float | None = None
    frequency_per_min: float | None = None
    duration: Duration = "short"
    coupling: NioshCoupling = "good"
    significant_control: bool = False
    origin_s: float | None = None
    destination_s: float | None = None
    condition_points: float = 0.0
    h_origin_cm: float | None = None
    v_origin_cm: float | None = None
    h_destination_cm: float | None = None
    v_destination_cm: float | None = None
    a_deg: float | None = None
    entered_fields: frozenset[str] = field(default=frozenset(), compare=False)

    def __post_init__(self) -> None:
        _check_fields(self, f"lift {self.name!r}")
        _check_load("weight_kg", self.weight_kg)
        if self.max_weight_kg is not None:
            _check_load("max_weight_kg", self.max_weight_kg)
        for name, hi in LIFT_GEOMETRY_LIMITS.items():
            value = getattr(self, name)
            if value is not None and not 0.0 <= value <= hi:
                raise ValidationError(
                    f"lift {self.name!r}: {name}: expected 0..{hi:g}, got {value!r}"
                )
        given = [n for n in LIFT_GEOMETRY_LIMITS if getattr(self, n) is not None]
        if given and len(given) != len(LIFT_GEOMETRY_LIMITS):
            missing = [n for n in LIFT_GEOMETRY_LIMITS if n not in given]
            raise ValidationError(
                f"lift {self.name!r}: the lift's geometry needs all of "
                f"{', '.join(LIFT_GEOMETRY_LIMITS)}; missing {', '.join(missing)}"
            )

    @property
    def has_geometry(self) -> bool:
        """Whether the lift's geometry was entered (all of :data:`LIFT_GEOMETRY_LIMITS`)."""
        return self.a_deg is not None

    def sourced(self, name: str) -> Sourced[Any]:
        """Field ``name`` with its provenance."""
        return entered(getattr(self, name), "" if name in self.entered_fields else "default")


@dataclass(frozen=True)
class ReachTarget:
    """A point the worker must reach, in the analysed series' frame (metres)."""

    name: str = "target"
    position_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    tolerance_m: float = 0.10
    entered_fields: frozenset[str] = field(default=frozenset(), compare=False)

    def __post_init__(self) -> None:
        pos = tuple(float(x) for x in self.position_m)
        if len(pos) != 3 or not np.all(np.isfinite(pos)):
            raise ValidationError(f"target {self.name!r}: position_m must be 3 finite numbers")
        object.__setattr__(self, "position_m", pos)


@dataclass(frozen=True)
class PostureInput:
    """A reference posture to capture (:mod:`ergonomics.posture`): the most typical frame of
    the window of ``task`` (a ``[[task]]`` name), or of the whole series when left out."""

    name: str = "posture"
    task: str | None = None
    description: str = ""
    entered_fields: frozenset[str] = field(default=frozenset(), compare=False)


@dataclass(frozen=True)
class EawsInput:
    """EAWS items an expert enters (levels as on the form v1.3.6; points where noted)."""

    moving_objects: Literal["none", "middle", "strong", "very strong"] = "none"
    accessibility: Literal["good", "complicated", "poor", "very poor"] = "good"
    other_load: Literal["none", "middle", "strong", "very strong"] = "none"
    vibration_intensity: Literal["light", "visible", "heavy", "very heavy"] = "light"
    vibration_per_min: float = 0.0
    joint_intensity: Literal["neutral", "~1/3 max", "~2/3 max", "maximal"] = "neutral"
    joint_s_per_min: float = 0.0
    asymmetry_points: float = 0.0
    forces_points: float = 0.0
    loads_points: float | None = None
    upper_limb_points: float = 0.0
    lying_s: float = 0.0
    climbing_s: float = 0.0
    entered_fields: frozenset[str] = field(default=frozenset(), compare=False)

    def __post_init__(self) -> None:
        _check_fields(self, "[eaws]")

    def sourced(self, name: str) -> Sourced[Any]:
        """Field ``name`` with its provenance."""
        return entered(getattr(self, name), "" if name in self.entered_fields else "default")


@dataclass(frozen=True)
class StationInput:
    """Everything entered for one station."""

    name: str = "station"
    cycle_time_s: float | None = None
    shift_min: float = 480.0
    gender: Gender = "m"
    body_height_m: float | None = None
    #: The design population of the reach check's bodies (:mod:`ergonomics.anthropometry`).
    population: str = DEFAULT_POPULATION
    #: The worker's own body (a percentile of ``population`` or measured), checked in reach
    #: ahead of the population's bodies; ``None``: not known.
    body: BodySize | None = None
    static_threshold_s: float = 60.0
    defaults: TaskInput = field(default_factory=TaskInput)
    tasks: tuple[TaskInput, ...] = ()
    lifts: tuple[LiftInput, ...] = ()
    targets: tuple[ReachTarget, ...] = ()
    postures: tuple[PostureInput, ...] = ()
    eaws: EawsInput = field(default_factory=EawsInput)
    entered_fields: frozenset[str] = field(default=frozenset(), compare=False)

    def __post_init__(self) -> None:
        _check_fields(self, "[station]")
        if self.cycle_time_s is not None and not self.cycle_time_s > 0:
            raise ValidationError(f"cycle_time_s: must be > 0 s, got {self.cycle_time_s}")
        if self.body_height_m is not None and not 0.5 < self.body_height_m < 2.5:
            raise ValidationError(f"body_height_m: {self.body_height_m} m is not a body height")
        if self.population not in POPULATIONS:
            raise ValidationError(
                f"population: unknown {self.population!r}; known: {', '.join(sorted(POPULATIONS))}"
            )
        names = {t.name for t in self.tasks}
        for p in self.postures:
            if p.task is not None and p.task not in names:
                raise ValidationError(
                    f"posture {p.name!r}: no [[task]] named {p.task!r}; "
                    f"tasks: {', '.join(sorted(names)) or 'none'}"
                )


def _check_force(name: str, value: float) -> None:
    if not isinstance(value, int | float) or isinstance(value, bool) or not np.isfinite(value):
        raise ValidationError(f"{name}: expected a number of N, got {value!r}")
    if value < 0 or value > MAX_FORCE_N:
        raise ValidationError(f"{name}: a force of {value} N is outside 0..{MAX_FORCE_N:g} N")


def _check_load(name: str, value: float) -> None:
    if not isinstance(value, int | float) or isinstance(value, bool) or not np.isfinite(value):
        raise ValidationError(f"{name}: expected a number of kg, got {value!r}")
    if value < 0 or value > MAX_LOAD_KG:
        raise ValidationError(f"{name}: a load of {value} kg is outside 0..{MAX_LOAD_KG:g} kg")


C = TypeVar("C")


@functools.cache
def _scalar_hints(cls: type) -> dict[str, Any]:
    """The fields of ``cls`` with a scalar type (number, flag, text, enumeration)."""
    hints = get_type_hints(cls)
    out = {}
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        inner = [a for a in get_args(hint) if a is not type(None)]
        base = inner[0] if get_origin(hint) in (Union, types.UnionType) and inner else hint
        if base in (bool, float, str) or get_origin(base) is Literal:
            out[f.name] = hint
    return out


def _check_fields(obj: object, where: str) -> None:
    """Every scalar field of a station dataclass has its declared type and, for numbers, is
    finite: a typo in an enumeration ("sttatic") or a flag of 2 built from Python is refused
    just as in a TOML file."""
    cls: type = type(obj)
    for name, hint in _scalar_hints(cls).items():
        value = getattr(obj, name)
        checked = _coerce(f"{where}: {name}", hint, value)
        if isinstance(checked, float) and not np.isfinite(checked):
            raise ValidationError(f"{where}: {name}: expected a finite number, got {value!r}")


def _coerce(where: str, hint: Any, value: Any) -> Any:
    origin = get_origin(hint)
    if origin in (Union, types.UnionType):
        options = [a for a in get_args(hint) if a is not type(None)]
        if value is None:
            return None
        return _coerce(where, options[0], value)
    if origin is Literal:
        if value not in get_args(hint):
            choices = ", ".join(repr(a) for a in get_args(hint))
            raise ValidationError(f"{where}: expected one of {choices}, got {value!r}")
        return value
    if origin is tuple:
        if not isinstance(value, list | tuple):
            raise ValidationError(f"{where}: expected a list, got {value!r}")
        return tuple(float(v) for v in value)
    if hint is bool:
        if not isinstance(value, bool):
            raise ValidationError(f"{where}: expected true or false, got {value!r}")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValidationError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if hint is str:
        if not isinstance(value, str):
            raise ValidationError(f"{where}: expected a string, got {value!r}")
        return value
    raise ValidationError(f"{where}: unsupported value {value!r}")  # pragma: no cover


def _build(cls: type[C], data: Any, where: str) -> C:
    """``cls(**data)`` with unknown keys and wrong types reported as :class:`ValidationError`."""
    if not isinstance(data, dict):
        raise ValidationError(f"{where}: expected a table, got {data!r}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in fields(cls) if f.name != "entered_fields"}  # type: ignore[arg-type]
    unknown = sorted(set(data) - names)
    if unknown:
        raise ValidationError(
            f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(names))}"
        )
    kwargs = {k: _coerce(f"{where}.{k}", hints[k], v) for k, v in data.items()}
    try:
        return cls(**kwargs, entered_fields=frozenset(data))  # type: ignore[call-arg]
    except ValidationError as exc:
        raise ValidationError(f"{where}: {exc}") from exc


def station_from_dict(data: dict[str, Any]) -> StationInput:
    """A :class:`StationInput` from the TOML structure described in the module docstring."""
    allowed = {"station", "defaults", "task", "lift", "target", "posture", "eaws"}
    unknown = sorted(set(data) - allowed)
    if unknown:
        raise ValidationError(
            f"station file: unknown table(s) {', '.join(unknown)}; "
            f"allowed: {', '.join(sorted(allowed))}"
        )
    head = dict(data.get("station", {}))
    station_fields = {
        f.name for f in fields(StationInput) if f.default is not MISSING or f.name == "name"
    } - {"defaults", "tasks", "lifts", "targets", "postures", "eaws", "entered_fields"}
    unknown = sorted(set(head) - station_fields)
    if unknown:
        raise ValidationError(f"[station]: unknown key(s) {', '.join(unknown)}")
    hints = typing.get_type_hints(StationInput)
    kwargs = {k: _coerce(f"[station].{k}", hints[k], v) for k, v in head.items()}
    tasks = data.get("task", [])
    lifts = data.get("lift", [])
    targets = data.get("target", [])
    postures = data.get("posture", [])
    for key, value in (
        ("task", tasks),
        ("lift", lifts),
        ("target", targets),
        ("posture", postures),
    ):
        if not isinstance(value, list):
            raise ValidationError(f"[[{key}]]: expected an array of tables")
    return StationInput(
        **kwargs,
        defaults=_build(TaskInput, data.get("defaults", {}), "[defaults]"),
        tasks=tuple(_build(TaskInput, t, f"[[task]] {i + 1}") for i, t in enumerate(tasks)),
        lifts=tuple(_build(LiftInput, t, f"[[lift]] {i + 1}") for i, t in enumerate(lifts)),
        targets=tuple(_build(ReachTarget, t, f"[[target]] {i + 1}") for i, t in enumerate(targets)),
        postures=tuple(
            _build(PostureInput, t, f"[[posture]] {i + 1}") for i, t in enumerate(postures)
        ),
        eaws=_build(EawsInput, data.get("eaws", {}), "[eaws]"),
        entered_fields=frozenset(head),
    )


def load_station(path: str | Path) -> StationInput:
    """Read a station TOML file; :class:`ValidationError` names the file and the problem."""
    p = Path(path)
    try:
        data = tomllib.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValidationError(f"{p}: cannot read station file ({exc})") from exc
    except tomllib.TOMLDecodeError as exc:
        raise ValidationError(f"{p}: not valid TOML ({exc})") from exc
    try:
        return station_from_dict(data)
    except ValidationError as exc:
        raise ValidationError(f"{p}: {exc}") from exc
