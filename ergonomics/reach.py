"""Reachability of station targets from the tracked hand trajectories, and for other body sizes.

For each target (e.g. the antenna mount on the car roof): the closest approach of either hand
(the Hand joint, the palm centre), whether it came within the target's tolerance, and the posture
at that moment.

For the design population (:mod:`ergonomics.anthropometry`) the tracked posture at the moment of
closest approach is scaled about the point on the floor between the ankles by the ratio of
statures; a body size reaches the target when the target lies within its forward grip reach
of its scaled shoulder (plus the tolerance). This keeps the worker's strategy (lean, step) and
asks whether a smaller or larger person using it would get there; it ignores that they might
stand on tiptoe or lean further.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ergonomics._arrays import FloatArray
from ergonomics.angles._vectors import left_right
from ergonomics.angles.body import BodyAngles
from ergonomics.anthropometry import DEFAULT_POPULATION, POPULATIONS, SOURCE, BodySize, Population
from ergonomics.inputs import ReachTarget
from ergonomics.provenance import Sourced, derived, entered
from tracking.body import Joint
from tracking.lastaxis import norm

_HANDS = {
    "left": (Joint.ShoulderLeft, Joint.HandLeft),
    "right": (Joint.ShoulderRight, Joint.HandRight),
}
#: Head joint to the top of the head (m): the Kinect Head joint sits near the centre of the head.
HEAD_TO_VERTEX_M = 0.10


@dataclass(frozen=True)
class PopulationReach:
    """Whether one body size would reach the target."""

    label: str
    reached: bool
    distance_m: float
    reach_m: float


@dataclass(frozen=True)
class ReachResult:
    """One target against the trajectories."""

    target: str
    position_m: tuple[float, float, float]
    reached: bool
    closest_m: float
    hand: str
    frame: int
    time_s: float
    posture: Mapping[str, float | list[float]]
    scores: Mapping[str, float]
    stature: Sourced[float]
    #: The worker's own body first when one is given, then the population's P5–P95 bodies.
    population: tuple[PopulationReach, ...]
    source: str = SOURCE
    population_name: str = POPULATIONS[DEFAULT_POPULATION].name


def estimate_stature(positions: FloatArray, up: FloatArray, floor_offset_m: float) -> float:
    """Stature from the skeleton: the 95th percentile of the Head height plus head-to-vertex."""
    head = positions[:, Joint.Head] @ up + floor_offset_m
    head = head[np.isfinite(head)]
    return float(np.percentile(head, 95)) + HEAD_TO_VERTEX_M if head.size else float("nan")


def reach_targets(
    positions: FloatArray,
    t_s: FloatArray,
    targets: tuple[ReachTarget, ...],
    *,
    up: FloatArray,
    floor_offset_m: float = 0.0,
    body_height_m: float | None = None,
    posture_at: Mapping[str, FloatArray] | None = None,
    angles_at: BodyAngles | None = None,
    population: Population = POPULATIONS[DEFAULT_POPULATION],
    body: BodySize | None = None,
) -> list[ReachResult]:
    """Reach results for ``targets`` (positions ``(T, 25, 3)`` with NaN for missing joints).

    ``population``'s bodies, and the worker's own ``body`` (a percentile of the same
    population or measured dimensions) ahead of them, are checked in the tracked posture.

    ``posture_at`` maps score names to ``(T,)`` arrays reported at the closest frame;
    ``angles_at`` is a :class:`~ergonomics.angles.BodyAngles` whose frame is reported.
    """
    stature = (
        entered(float(body_height_m))
        if body_height_m is not None
        else derived(estimate_stature(positions, up, floor_offset_m), "from the Head joint height")
    )
    ankles = left_right(positions, Joint.AnkleLeft, Joint.AnkleRight).mean(axis=1)
    ground = ankles - ((ankles @ up) + floor_offset_m)[:, None] * up
    out = []
    for target in targets:
        p = np.asarray(target.position_m)
        best = (np.inf, "left", 0)
        for hand, (_, j) in _HANDS.items():
            d = norm(positions[:, j] - p)
            if np.isfinite(d).any() and np.nanmin(d) < best[0]:
                best = (float(np.nanmin(d)), hand, int(np.nanargmin(d)))
        closest, hand, k = best
        shoulder = positions[k, _HANDS[hand][0]]
        pop = []
        for size in ((body,) if body is not None else ()) + population.sizes:
            scale = size.stature_m / stature.value
            sh = ground[k] + scale * (shoulder - ground[k])
            dist = float(np.linalg.norm(p - sh))
            pop.append(
                PopulationReach(
                    size.label,
                    bool(dist <= size.forward_grip_reach_m + target.tolerance_m),
                    dist,
                    size.forward_grip_reach_m,
                )
            )
        posture = angles_at.frame(k) if angles_at is not None else {}
        scores = {name: float(v[k]) for name, v in (posture_at or {}).items()}
        out.append(
            ReachResult(
                target.name,
                target.position_m,
                bool(closest <= target.tolerance_m),
                closest,
                hand,
                k,
                float(t_s[k]),
                posture,
                scores,
                stature,
                tuple(pop),
                population.source,
                population.name,
            )
        )
    return out
