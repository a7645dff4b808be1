"""Accuracy of fused skeletons against ground truth (the fusion benchmark's measures).

A *track* is what a method produced: per fusion instant a mapping person id -> ``(25, 3)``
world positions (m). Ground truth is interpolated to the same instants; at every instant
fused persons are matched to true persons by optimal assignment on the mean joint distance
(gated at ``gate_m``). Then

``mpjpe_mm``      mean per-joint position error over matched persons and joints (mm);
``mpjpe_mm_p95``  95th percentile of the same per-joint errors;
``jitter_mm``     mean norm of the second difference of joint positions over three
                  consecutive instants of the same person id (mm);
``coverage``      share of the *observed* (true person, instant) pairs where a fused person
                  is matched and every one of the 25 joints is within 100 mm of the truth;
                  observed: at least one sensor tracks the person then (no method can do
                  anything about an instant no sensor sees; ``observed`` gives their share);
``coverage_body`` the same over the 21 body joints (all but the hand tips and thumbs, which
                  no Kinect tracks reliably and no ergonomic method reads);
``coverage_body_seen`` the same over the observed pairs where every one of the 21 body joints
                  has a position (Tracked or Inferred) in some sensor's body of the person
                  then (``seen``): where a joint is in no view, only the motion before and
                  after or the body's other joints can place it;
``lr_swaps``      (true person, instant) pairs where the fused skeleton fits the truth
                  better with left and right exchanged (lateral joints);
``id_switches``   changes of the fused id matched to a true person between instants where it
                  is matched (the CLEAR-MOT identity switches).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass
from typing import Final

import numpy as np
import numpy.typing as npt
from scipy.optimize import linear_sum_assignment

from tracking.body import MIRROR, N_JOINTS, Joint, JointSeries, TrackingState
from tracking.conventions import KINECT2_PERIOD_NS
from tracking.errors import ValidationError
from tracking.recording import Recording
from tracking.sync import ClockModel, interpolate_series

FloatArray = npt.NDArray[np.float64]
Track = list[dict[int, FloatArray]]

COVERAGE_MM: Final = 100.0
_LATERAL: Final = np.flatnonzero(MIRROR != np.arange(N_JOINTS))
#: The 21 body joints: all but HandTipLeft, ThumbLeft, HandTipRight, ThumbRight.
BODY_JOINTS: Final = np.array(
    [
        int(j)
        for j in Joint
        if j not in (Joint.HandTipLeft, Joint.ThumbLeft, Joint.HandTipRight, Joint.ThumbRight)
    ]
)


@dataclass(frozen=True)
class Scores:
    mpjpe_mm: float
    mpjpe_mm_p95: float
    jitter_mm: float
    coverage: float
    lr_swaps: int
    id_switches: int
    observed: float
    coverage_body: float = float("nan")
    coverage_body_seen: float = float("nan")

    def to_dict(self) -> dict[str, float | int]:
        return asdict(self)


def truth_at(
    persons: Mapping[str, JointSeries], at_ns: npt.NDArray[np.int64]
) -> dict[str, FloatArray]:
    """Every true person's ``(T, 25, 3)`` positions at the instants ``at_ns`` (NaN where the
    person is absent)."""
    out = {}
    for name, series in persons.items():
        gap = int(np.max(np.diff(series.timestamp_ns))) + 1 if len(series) > 1 else 1
        out[name] = np.asarray(
            interpolate_series(series, at_ns, max_gap_ns=gap).positions, dtype=np.float64
        )
    return out


def match(
    track: Track, truth: Mapping[str, FloatArray], gate_m: float = 0.5
) -> list[dict[str, int]]:
    """Per instant, true person -> matched fused id (optimal assignment, gated)."""
    names = list(truth)
    out: list[dict[str, int]] = []
    for t, persons in enumerate(track):
        present = [n for n in names if np.isfinite(truth[n][t]).all()]
        ids = list(persons)
        if not present or not ids:
            out.append({})
            continue
        cost = np.array(
            [
                [float(np.nanmean(np.linalg.norm(persons[i] - truth[n][t], axis=-1))) for i in ids]
                for n in present
            ]
        )
        cost = np.where(np.isfinite(cost), cost, 1e6)
        r, c = linear_sum_assignment(cost)
        out.append({present[a]: ids[b] for a, b in zip(r, c, strict=True) if cost[a, b] < gate_m})
    return out


def score(
    track: Track,
    truth: Mapping[str, FloatArray],
    observed: Mapping[str, npt.NDArray[np.bool_]] | None = None,
    gate_m: float = 0.5,
    seen: Mapping[str, npt.NDArray[np.bool_]] | None = None,
) -> Scores:
    """The measures of the module docstring for ``track`` against ``truth``
    (:func:`truth_at` at the track's instants); ``observed`` (true person -> (T,) bool) marks
    the instants some sensor tracks each person (default: all), ``seen`` (the same,
    :func:`seen_at`) those where every body joint is in some view (default: no
    ``coverage_body_seen``)."""
    matches = match(track, truth, gate_m)
    errors: list[FloatArray] = []
    covered = covered_body = total = swaps = present = 0
    covered_seen = total_seen = 0
    for t, m in enumerate(matches):
        for name in truth:
            if not np.isfinite(truth[name][t]).all():
                continue
            present += 1
            if observed is not None and not observed[name][t]:
                continue
            total += 1
            in_view = seen is not None and bool(seen[name][t])
            total_seen += in_view
            if name not in m:
                continue
            pred, true = track[t][m[name]], truth[name][t]
            e = np.linalg.norm(pred - true, axis=-1)
            errors.append(e)
            within = np.nan_to_num(e, nan=np.inf) < COVERAGE_MM / 1000
            covered += bool(np.all(within))
            covered_body += bool(np.all(within[BODY_JOINTS]))
            covered_seen += in_view and bool(np.all(within[BODY_JOINTS]))
            direct = np.nanmean(e[_LATERAL])
            mirrored = np.nanmean(np.linalg.norm(pred[MIRROR] - true, axis=-1)[_LATERAL])
            swaps += bool(mirrored < direct)
    err = np.concatenate(errors) * 1000 if errors else np.zeros(0)
    err = err[np.isfinite(err)]
    return Scores(
        mpjpe_mm=float(err.mean()) if err.size else float("nan"),
        mpjpe_mm_p95=float(np.percentile(err, 95)) if err.size else float("nan"),
        jitter_mm=jitter_mm(track),
        coverage=covered / total if total else float("nan"),
        lr_swaps=swaps,
        id_switches=id_switches(matches),
        observed=total / present if present else float("nan"),
        coverage_body=covered_body / total if total else float("nan"),
        coverage_body_seen=covered_seen / total_seen if total_seen else float("nan"),
    )


def jitter_mm(track: Track) -> float:
    """Mean norm (mm) of ``p[t+1] - 2 p[t] + p[t-1]`` over persons present at all three."""
    acc: list[FloatArray] = []
    for t in range(1, len(track) - 1):
        for pid, p in track[t].items():
            a, b = track[t - 1].get(pid), track[t + 1].get(pid)
            if a is not None and b is not None:
                acc.append(np.linalg.norm(b - 2 * p + a, axis=-1))
    if not acc:
        return float("nan")
    v = np.concatenate(acc)
    return float(np.nanmean(v) * 1000)


def id_switches(matches: list[dict[str, int]]) -> int:
    """Changes of the matched fused id per true person."""
    last_id: dict[str, int] = {}
    n = 0
    for m in matches:
        for name, pid in m.items():
            n += name in last_id and last_id[name] != pid
            last_id[name] = pid
    return n


def observed_at(
    recording: Recording, at_ns: npt.NDArray[np.int64], within_ns: int = KINECT2_PERIOD_NS
) -> dict[str, npt.NDArray[np.bool_]]:
    """True person -> ``(T,)`` whether some sensor delivered a body of that person within
    ``within_ns`` of each instant (true clocks and latencies of the ground truth, which must
    be present)."""
    return {
        name: np.asarray(v.any(axis=1))
        for name, v in _joints_delivered(recording, at_ns, within_ns, "observed_at", True).items()
    }


def seen_at(
    recording: Recording, at_ns: npt.NDArray[np.int64], within_ns: int = KINECT2_PERIOD_NS
) -> dict[str, npt.NDArray[np.bool_]]:
    """True person -> ``(T,)`` whether every one of the 21 body joints (:data:`BODY_JOINTS`)
    had a position (Tracked or Inferred) in some sensor's body of that person within
    ``within_ns`` of each instant (the ground truth's clocks, latencies and tracking ids)."""
    return {
        name: np.asarray(v[:, BODY_JOINTS].all(axis=1))
        for name, v in _joints_delivered(recording, at_ns, within_ns, "seen_at").items()
    }


def _joints_delivered(
    recording: Recording,
    at_ns: npt.NDArray[np.int64],
    within_ns: int,
    caller: str,
    any_body: bool = False,
) -> dict[str, npt.NDArray[np.bool_]]:
    """True person -> ``(T, 25)`` whether some sensor's body of the person within
    ``within_ns`` of each instant had each joint (not NotTracked, finite; ``any_body``: every
    joint of any body counts)."""
    truth = recording.truth
    if truth is None:
        raise ValidationError(f"{caller}: the recording has no ground truth")
    out = {name: np.zeros((at_ns.shape[0], N_JOINTS), dtype=bool) for name in truth.persons}
    for sid, stream in recording.streams.items():
        st = truth.sensors.get(sid)
        if st is None or stream.n_bodies == 0:
            continue
        clock = ClockModel(st.clock_offset_ns, st.clock_drift_ppm)
        t_body = clock.to_reference(stream.timestamp_ns[stream.body_frame]) - st.latency_ns
        owner = np.array([st.tracking_ids.get(int(t), "") for t in stream.tracking_id])
        has = (stream.states != int(TrackingState.NotTracked)) & np.isfinite(stream.positions).all(
            axis=-1
        )
        if any_body:
            has = np.ones_like(has)
        for name in out:
            mine = np.flatnonzero(owner == name)
            if mine.size == 0:
                continue
            order = np.argsort(t_body[mine], kind="stable")
            ts, joints = t_body[mine][order], has[mine][order]
            # The bodies nearest before and after each instant (the same one when only one).
            i = np.clip(np.searchsorted(ts, at_ns), 0, ts.size - 1)
            h = np.maximum(i - 1, 0)
            for k in (i, h):
                near = np.abs(ts[k] - at_ns) <= within_ns
                out[name] |= near[:, None] & joints[k]
    return out
