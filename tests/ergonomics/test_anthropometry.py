"""A named population: its percentile bodies, where a measured value lies among them, and
the reach check that takes its bodies (and the worker's own, first) from it."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ergonomics.anthropometry import DIMENSIONS, POPULATIONS, BodySize, population
from ergonomics.inputs import ReachTarget, StationInput
from ergonomics.reach import reach_targets
from tracking.body import Joint
from tracking.errors import ValidationError

BODYSPACE = POPULATIONS["bodyspace-gb"]


def test_a_percentile_is_read_from_the_table_or_refused_naming_those_held() -> None:
    assert BODYSPACE.body("m", 95).forward_grip_reach_m == 0.840
    assert BODYSPACE.percentiles("f") == (5, 50, 95)
    with pytest.raises(ValueError, match="holds P5, P50, P95 for this sex, not P40"):
        BODYSPACE.body("f", 40)
    with pytest.raises(ValueError, match="unknown population 'din'; known: bodyspace-gb"):
        population("din")
    with pytest.raises(ValidationError, match="population: unknown 'din'"):
        StationInput(population="din")


def test_placement_names_the_percentiles_around_a_value() -> None:
    assert BODYSPACE.placement("m", "stature_m", 1.740) == "P50"
    assert BODYSPACE.placement("m", "stature_m", 1.700) == "P5–P50"
    assert BODYSPACE.placement("m", "stature_m", 1.800) == "P50–P95"
    assert BODYSPACE.placement("m", "stature_m", 1.500) == "below P5"
    assert BODYSPACE.placement("f", "forward_grip_reach_m", 0.900) == "above P95"


@given(st.sampled_from(DIMENSIONS), st.floats(0.3, 2.5), st.sampled_from(["f", "m"]))
def test_placement_is_consistent_with_the_table(dimension: str, value: float, sex: str) -> None:
    bodies = BODYSPACE.of_sex(sex)  # type: ignore[arg-type]
    values = [getattr(b, dimension) for b in bodies]
    where = BODYSPACE.placement(sex, dimension, value)  # type: ignore[arg-type]
    if where.startswith("below"):
        assert value < values[0]
    elif where.startswith("above"):
        assert value > values[-1]
    elif "–" in where:
        lo, hi = (int(p.removeprefix("P")) for p in where.split("–"))
        a, b = (getattr(BODYSPACE.body(sex, p), dimension) for p in (lo, hi))  # type: ignore[arg-type]
        assert a <= value <= b
    else:
        assert abs(getattr(BODYSPACE.body(sex, int(where[1:])), dimension) - value) <= 0.005


def test_reach_checks_the_workers_body_first_with_the_populations_bodies() -> None:
    # One frame: shoulder at 1.45 m, the target 0.80 m in front of it, the hand 0.05 m short.
    positions = np.full((1, 25, 3), np.nan)
    positions[0, Joint.AnkleLeft] = positions[0, Joint.AnkleRight] = (0.0, 0.0, 0.0)
    positions[0, Joint.ShoulderRight] = (0.2, 1.45, 0.0)
    positions[0, Joint.HandRight] = (0.2, 1.45, 0.75)
    positions[0, Joint.Head] = (0.0, 1.70, 0.0)
    target = ReachTarget(name="mount", position_m=(0.2, 1.45, 0.80), tolerance_m=0.02)
    long_arms = BodySize("worker W-1 (measured)", "m", None, 1.80, 1.45, 0.83, 2.2)
    (r,) = reach_targets(
        positions,
        np.array([0.0]),
        (target,),
        up=np.array([0.0, 1.0, 0.0]),
        body_height_m=1.80,
        population=BODYSPACE,
        body=long_arms,
    )
    assert not r.reached  # the hand stopped 50 mm short: more than the tolerance
    first = r.population[0]
    assert first.label == "worker W-1 (measured)" and first.reached  # 0.80 m ≤ 0.83 + 0.02
    assert [p.label for p in r.population[1:]] == [b.label for b in BODYSPACE.sizes]
    assert r.population_name == BODYSPACE.name and r.source == BODYSPACE.source
