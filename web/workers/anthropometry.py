"""A worker's anthropometry: a percentile of a named population, or measured dimensions.

Stored as ``Worker.anthropometry``: ``{"population", "basis", "percentile"}`` for a
percentile of the population's table (for the worker's sex), or ``{"population", "basis":
"measured", "shoulder_height_mm", "forward_grip_reach_mm", "vertical_grip_reach_mm"}`` with
the worker's entered stature, measured by tape (forward grip reach from the back of the
shoulders to the grip axis, as the table's). The population is the one the reach check's
P5–P95 bodies come from (:mod:`ergonomics.anthropometry`), so the worker's own body and those
bodies are read from the same data; the worker's body is checked in reach ahead of them.
"""

from __future__ import annotations

from typing import Any, Literal

from pydantic import Field, model_validator

from ergonomics.anthropometry import DIMENSIONS, POPULATIONS, BodySize, population
from web.i18n.catalog import N_
from web.i18n.catalog import gettext as _
from web.schemas import Input

Basis = Literal["percentile", "measured"]
#: Measured dimensions in mm: the form's field, the BodySize dimension and the range a person
#: of working age falls in (wide enough for P1 women to P99 men of any population held).
MEASURED: tuple[tuple[str, str, int, int], ...] = (
    ("shoulder_height_mm", "shoulder_height_m", 1000, 1800),
    ("forward_grip_reach_mm", "forward_grip_reach_m", 500, 1000),
    ("vertical_grip_reach_mm", "vertical_grip_reach_m", 1500, 2500),
)
#: The measured dimensions in words (the English as the field's name reads).
MEASURED_WORDS: dict[str, str] = {
    "shoulder_height_mm": N_("shoulder height mm"),
    "forward_grip_reach_mm": N_("forward grip reach mm"),
    "vertical_grip_reach_mm": N_("vertical grip reach mm"),
}


class AnthropometryIn(Input):
    """The worker's anthropometry as entered (the form and the API share it)."""

    population: str = Field(description="the design population, e.g. bodyspace-gb")
    basis: Basis = Field(description="percentile: read from the table; measured: by tape")
    percentile: int | None = Field(
        default=None, ge=1, le=99, description="basis percentile: e.g. 5, 50, 95"
    )
    shoulder_height_mm: int | None = Field(default=None, ge=1000, le=1800)
    forward_grip_reach_mm: int | None = Field(default=None, ge=500, le=1000)
    vertical_grip_reach_mm: int | None = Field(default=None, ge=1500, le=2500)

    @model_validator(mode="after")
    def _complete(self) -> AnthropometryIn:
        if self.population not in POPULATIONS:
            raise ValueError(_("unknown population %(name)s") % {"name": repr(self.population)})
        if self.basis == "percentile" and self.percentile is None:
            raise ValueError(_("choose the percentile"))
        if self.basis == "measured":
            missing = [name for name, *_ in MEASURED if getattr(self, name) is None]
            if missing:
                raise ValueError(
                    _("enter %(dimensions)s")
                    % {"dimensions": ", ".join(_(MEASURED_WORDS[m]) for m in missing)}
                )
        return self


def sex_code(sex: str | None) -> Literal["f", "m"]:
    return "f" if sex == "female" else "m"


def check_against(data: AnthropometryIn | None, sex: str, stature_mm: int) -> dict[str, str]:
    """Errors by form field (empty when fine): the percentile held for ``sex``; measured
    dimensions that cannot belong together with the stature."""
    if data is None:
        return {}
    pop = POPULATIONS[data.population]
    errors = {}
    if data.basis == "percentile":
        held = pop.percentiles(sex_code(sex))
        if data.percentile not in held:
            errors["body_percentile"] = _("%(population)s holds %(held)s for this sex") % {
                "population": pop.name,
                "held": ", ".join(f"P{p}" for p in held),
            }
        return errors
    if data.shoulder_height_mm is not None and data.shoulder_height_mm >= stature_mm:
        errors["body_shoulder_height_mm"] = _(
            "the shoulder height must be below the stature (%(stature)d mm)"
        ) % {"stature": stature_mm}
    if data.vertical_grip_reach_mm is not None and data.vertical_grip_reach_mm <= stature_mm:
        errors["body_vertical_grip_reach_mm"] = _(
            "the vertical grip reach must be above the stature (%(stature)d mm)"
        ) % {"stature": stature_mm}
    return errors


def body_of(worker: Any, label: str | None = None) -> BodySize | None:
    """The worker's body for the reach check (``None`` without anthropometry or body facts)."""
    data = worker.anthropometry
    if not data or worker.sex is None or worker.stature_mm is None:
        return None
    sex = sex_code(worker.sex)
    pop = population(data["population"])
    name = label or f"worker {worker.code}"
    if data["basis"] == "percentile":
        b = pop.body(sex, int(data["percentile"]))
        return BodySize(f"{name} ({b.label})", sex, b.percentile, *_dims(b))
    return BodySize(
        f"{name} (measured)",
        sex,
        None,
        worker.stature_mm / 1000,
        *(data[field] / 1000 for field, *_ in MEASURED),
    )


def _dims(b: BodySize) -> tuple[float, float, float, float]:
    return tuple(getattr(b, d) for d in DIMENSIONS)


def rows(worker: Any) -> list[dict[str, Any]]:
    """The worker page's table: per dimension the value (mm), where it lies in the population
    and how it is known (``percentile`` of the table, ``measured``, ``entered``)."""
    body = body_of(worker)
    if body is None:
        return []
    pop = POPULATIONS[worker.anthropometry["population"]]
    out = []
    for dimension in DIMENSIONS:
        value = getattr(body, dimension)
        if worker.anthropometry["basis"] == "percentile":
            how = f"P{body.percentile}"
        else:
            how = "entered" if dimension == "stature_m" else "measured"
        out.append(
            {
                "dimension": dimension,
                "mm": round(value * 1000),
                "placement": pop.placement(body.sex, dimension, value),
                "how": how,
            }
        )
    return out


def describe(worker: Any) -> str:
    """One line: ``P50 male of British adults … (source)`` or ``measured, read against …``."""
    data = worker.anthropometry
    if not data:
        return ""
    pop = POPULATIONS[data["population"]]
    if data["basis"] == "percentile":
        return f"P{data['percentile']} {worker.sex} of {pop.name}"
    return f"measured, placed in {pop.name}"
