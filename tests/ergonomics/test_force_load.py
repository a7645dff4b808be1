"""A task's force is scored with its load: ``max(load_kg, force_n / g)`` (RULA force/load,
REBA load/force, OWAS load), derived from the entered force where the force decides."""

from __future__ import annotations

import numpy as np
import pytest

from ergonomics.analysis import analyze_series
from ergonomics.inputs import FROM_FORCE, STANDARD_GRAVITY, StationInput, TaskInput
from ergonomics.synthetic import synthetic_series
from tracking.errors import ValidationError

G = 9.80665  # standard gravity, m/s² (CGPM 1901)


def scored(task: TaskInput) -> dict[str, float]:
    """The load items of each method for a neutral posture held with ``task``."""
    a = analyze_series(synthetic_series(30), StationInput(defaults=task))
    m = a.frames.methods
    return {
        "rula": float(np.nanmax(m["rula"].parts["force_load"])),
        "reba": float(np.nanmax(m["reba"].parts["load"])),
        "owas": float(np.nanmax(m["owas"].parts["load"])),
    }


def test_standard_gravity() -> None:
    assert STANDARD_GRAVITY == G


@pytest.mark.parametrize(
    ("kg", "method", "below", "above"),
    [
        (2.0, "rula", 0.0, 1.0),  # RULA: < 2 kg 0, 2-10 kg intermittent 1
        (10.0, "rula", 1.0, 2.0),  # > 10 kg intermittent 2
        (5.0, "reba", 0.0, 1.0),  # REBA: < 5 kg 0, 5-10 kg 1
        (10.0, "reba", 1.0, 2.0),  # > 10 kg 2
    ],
)
def test_a_force_just_below_or_above_a_class_boundary(
    kg: float, method: str, below: float, above: float
) -> None:
    just_below = TaskInput(load_kg=0.5, force_n=(kg - 0.01) * G)
    just_above = TaskInput(load_kg=0.5, force_n=(kg + 0.01) * G)
    assert scored(just_below)[method] == below
    assert scored(just_above)[method] == above
    # the same classes as the mass whose weight the force is
    assert scored(TaskInput(load_kg=kg + 0.01))[method] == above


def test_the_larger_of_load_and_force_is_scored_with_its_provenance() -> None:
    heavy_load = TaskInput(load_kg=12.0, force_n=20.0, entered_fields=frozenset({"load_kg"}))
    assert heavy_load.scored_load_kg == 12.0 and not heavy_load.force_decides
    assert heavy_load.scored_load().provenance == "entered"
    assert scored(heavy_load)["rula"] == 2.0  # the force (2.04 kg) does not lower it

    push = TaskInput(load_kg=1.0, force_n=150.0)
    assert push.force_decides and push.scored_load_kg == pytest.approx(150.0 / G)
    source = push.scored_load()
    assert source.provenance == "derived" and source.note.startswith(FROM_FORCE)
    assert "150 N" in source.note
    a = analyze_series(synthetic_series(30), StationInput(defaults=push))
    for method, item in (("rula", "force_load"), ("reba", "load"), ("owas", "load")):
        assert FROM_FORCE in a.frames.methods[method].provenance[item], method
    plain = analyze_series(synthetic_series(30), StationInput(defaults=heavy_load))
    assert FROM_FORCE not in plain.frames.methods["rula"].provenance["force_load"]


def test_a_force_does_not_count_as_a_mass_for_eaws() -> None:
    # EAWS section 1 leaves out frames where a load over 3 kg is handled (section 3); a
    # force belongs to section 2 and must not remove postures.
    def section1(task: TaskInput) -> object:
        s = synthetic_series(60, trunk_flexion=np.radians(70.0))  # bent: posture points to lose
        return analyze_series(s, StationInput(defaults=task)).to_dict(include_frames=False)["eaws"][
            "postures"
        ]

    idle = section1(TaskInput())
    assert section1(TaskInput(force_n=60.0)) == idle  # 6.1 kg as force
    assert section1(TaskInput(load_kg=6.1)) != idle  # 6.1 kg handled: left to section 3


@pytest.mark.parametrize("force", [-1.0, float("nan"), 20_000.0, True])
def test_a_bad_force_is_refused(force: float) -> None:
    with pytest.raises(ValidationError, match="force_n"):
        TaskInput(force_n=force)
