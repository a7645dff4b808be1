"""Body sizes of the design population, 5th percentile female to 95th percentile male.

Source: Pheasant S., Haslegrave C. M. (2006) *Bodyspace: Anthropometry, Ergonomics and the
Design of Work*, 3rd ed., CRC Press, Table 10.1 "Anthropometric estimates for British adults
aged 19–65 years" (stature, shoulder height, vertical grip reach, forward grip reach; mm).
The values below were transcribed for this module without the printed page at hand and are
**unverified**; check them against the book (or replace them with DIN 33402-2 for a German
workforce) before a report relies on them.

*Forward grip reach* is measured from the back of the shoulders to the grip axis; it is used
here as the reach of the arm from the shoulder joint.

A :class:`Population` names its data set and source; the reach check's P5–P95 bodies and a
worker's anthropometric record (a percentile of it, or measured dimensions placed in it) come
from the same one, so the sheet compares like with like. Only the table above is held in the
code; another standard's table (DIN 33402-2 for German adults) is imported by the web app
from a licensed copy (``web.populations``) and registered in :data:`POPULATIONS` beside it.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import pairwise
from typing import Final, Literal


@dataclass(frozen=True)
class BodySize:
    """One percentile of one sex (metres)."""

    label: str
    sex: Literal["f", "m"]
    #: ``None`` for a body measured, not read from a table.
    percentile: int | None
    stature_m: float
    shoulder_height_m: float
    forward_grip_reach_m: float
    vertical_grip_reach_m: float


#: The table's citation, and what is to be said about its values.
CITATION: Final = (
    "Pheasant & Haslegrave (2006) Bodyspace, 3rd ed., Table 10.1, British adults 19-65"
)
CAVEAT: Final = "transcription unverified"
SOURCE: Final = f"{CITATION} ({CAVEAT})"

PERCENTILES: Final = (
    BodySize("P5 female", "f", 5, 1.505, 1.215, 0.650, 1.790),
    BodySize("P50 female", "f", 50, 1.610, 1.310, 0.705, 1.905),
    BodySize("P95 female", "f", 95, 1.710, 1.405, 0.755, 2.020),
    BodySize("P5 male", "m", 5, 1.625, 1.315, 0.720, 1.925),
    BodySize("P50 male", "m", 50, 1.740, 1.425, 0.780, 2.060),
    BodySize("P95 male", "m", 95, 1.855, 1.535, 0.840, 2.190),
)

#: The dimensions of a :class:`BodySize`, in the order forms and tables show them.
DIMENSIONS: Final = (
    "stature_m",
    "shoulder_height_m",
    "forward_grip_reach_m",
    "vertical_grip_reach_m",
)


@dataclass(frozen=True)
class Population:
    """A design population: its name, its source, and its percentile bodies of each sex."""

    key: str
    name: str
    source: str
    sizes: tuple[BodySize, ...]

    def of_sex(self, sex: Literal["f", "m"]) -> tuple[BodySize, ...]:
        """The bodies of ``sex``, smallest percentile first."""
        return tuple(
            sorted((b for b in self.sizes if b.sex == sex), key=lambda b: b.percentile or 0)
        )

    def percentiles(self, sex: Literal["f", "m"]) -> tuple[int, ...]:
        return tuple(b.percentile for b in self.of_sex(sex) if b.percentile is not None)

    def body(self, sex: Literal["f", "m"], percentile: int) -> BodySize:
        """The table's body of ``sex`` at ``percentile`` (``ValueError`` naming those held)."""
        for b in self.of_sex(sex):
            if b.percentile == percentile:
                return b
        held = ", ".join(f"P{p}" for p in self.percentiles(sex))
        raise ValueError(f"{self.name} holds {held} for this sex, not P{percentile}")

    def placement(self, sex: Literal["f", "m"], dimension: str, value_m: float) -> str:
        """Where ``value_m`` of ``dimension`` lies among the bodies of ``sex``: ``"P50"`` (within
        5 mm of it), ``"P5–P50"``, ``"below P5"``, ``"above P95"``."""
        bodies = self.of_sex(sex)
        values = [(f"P{b.percentile}", getattr(b, dimension)) for b in bodies]
        for label, v in values:
            if abs(value_m - v) <= 0.005:
                return label
        if value_m < values[0][1]:
            return f"below {values[0][0]}"
        for (lo, a), (hi, b) in pairwise(values):
            if a <= value_m <= b:
                return f"{lo}–{hi}"
        return f"above {values[-1][0]}"


POPULATIONS: Final = {
    "bodyspace-gb": Population(
        "bodyspace-gb", "British adults aged 19–65 (Bodyspace, 3rd ed.)", SOURCE, PERCENTILES
    ),
}
DEFAULT_POPULATION: Final = "bodyspace-gb"


def population(key: str) -> Population:
    """The population ``key`` (``ValueError`` naming the ones held)."""
    try:
        return POPULATIONS[key]
    except KeyError:
        raise ValueError(
            f"unknown population {key!r}; known: {', '.join(sorted(POPULATIONS))}"
        ) from None
