"""``ergotrack bench registration-real``: registration on every real two-view pair, scored
against the all-joint rigid oracle of the same data.

Data: every ``<subject>/azure/<set>_master`` + ``<set>_sub`` pair of ``positions_3d.csv``
under the data folder (``shared/data/azure-kinect-two-view``, hardware-synchronised Azure
Kinects, squats on a flywheel).

**Oracle** (scoring only, never seen by the estimator): frames of the two cameras matched by
nearest timestamp within 20 ms, every joint Tracked (confidence >= 2) in both views, one
least-squares rigid fit (Kabsch) of sub onto master: the best any rigid registration can do
on that data (the data README's reference; here over the 25 joints the importer maps).

Per pair: ``oracle_median_mm`` (the oracle's median joint residual), ``median_mm`` (the same
joints' median residual under the registered transform), ``ratio``, ``rotation_error_deg``
(angle of the rotation between the two transforms), ``baseline_error_mm`` (distance between
the sub camera's origin as registered and as the oracle places it, in the master's frame),
``reported_rotation_sd_deg`` / ``reported_translation_sd_mm`` and the 95 % bounds the
registration reports, and its ``warnings``. ``coverage_of_interval``: share of the pairs whose
rotation error *and* camera-origin error both lie within the reported 95 % bounds;
``warned_pairs``: pairs with any warning (a good pair should have none).

Each configuration named in ``configs`` is run on every pair, the first being the baseline
(``default``: :class:`RegistrationConfig` defaults, what ``ergotrack register`` does).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from tracking.body import TrackingState
from tracking.recording import Recording, SensorStream
from tracking.registration.pipeline import PairRegistration, RegistrationConfig, register
from tracking.registration.rigid import apply, as_transform, invert

FloatArray = npt.NDArray[np.float64]

#: Frames of the two cameras further apart than this are not matched by the oracle.
MATCH_NS: Final = 20_000_000
_PAIRS: Final = Path("shared") / "data" / "azure-kinect-two-view"


def _default_data() -> Path:
    """``shared/data/azure-kinect-two-view`` beside the repository, or beside a folder above
    it (a git worktree lies deeper than the checkout whose ``shared`` it uses)."""
    repo = Path(__file__).resolve().parents[2]
    for folder in repo.parents:
        if (folder / _PAIRS).is_dir():
            return folder / _PAIRS
    return repo.parent / _PAIRS


#: Where the real pairs live: beside the repository (:func:`_default_data`).
DEFAULT_DATA: Final = _default_data()


@dataclass(frozen=True)
class Oracle:
    """The all-joint rigid fit ``sub_to_master`` ``(4, 4)`` and the correspondences it came
    from: ``src`` (sub) and ``dst`` (master) ``(M, 3)`` m."""

    sub_to_master: FloatArray
    src: FloatArray
    dst: FloatArray

    def residuals_m(self, sub_to_master: FloatArray) -> FloatArray:
        return np.asarray(np.linalg.norm(apply(sub_to_master, self.src) - self.dst, axis=1))


def pairs_in(root: Path) -> list[tuple[str, Path, Path]]:
    """``(name "subject/set", master csv, sub csv)`` of every pair under ``root``, sorted."""
    out = []
    for master in sorted(root.glob("*/azure/*_master/positions_3d.csv")):
        set_id = master.parent.name.split("_", 1)[0]
        sub = master.parent.parent / f"{set_id}_sub" / "positions_3d.csv"
        if sub.exists():
            out.append((f"{master.parents[2].name}/{set_id}", master, sub))
    return out


def _single_body_frames(s: SensorStream) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """``(timestamps (K,), body rows (K,))`` of the frames holding exactly one body."""
    counts = np.bincount(s.body_frame, minlength=s.n_frames)
    rows = np.flatnonzero(counts[s.body_frame] == 1)
    return s.timestamp_ns[s.body_frame[rows]], rows


def oracle(recording: Recording, master: str = "master", sub: str = "sub") -> Oracle:
    """The all-joint rigid oracle of a two-view recording (module docstring)."""
    m, s = recording.streams[master], recording.streams[sub]
    tm, rm = _single_body_frames(m)
    ts, rs = _single_body_frames(s)
    idx = np.clip(np.searchsorted(tm, ts), 1, len(tm) - 1)
    idx = np.where(np.abs(ts - tm[idx - 1]) <= np.abs(tm[idx] - ts), idx - 1, idx)
    close = np.abs(tm[idx] - ts) <= MATCH_NS
    bm, bs = rm[idx[close]], rs[close]
    ok = (m.states[bm] == TrackingState.Tracked) & (s.states[bs] == TrackingState.Tracked)
    dst = m.positions[bm][ok].astype(np.float64)
    src = s.positions[bs][ok].astype(np.float64)
    rot, _ = Rotation.align_vectors(dst - dst.mean(0), src - src.mean(0))
    t = dst.mean(0) - rot.apply(src.mean(0))
    return Oracle(as_transform(rot.as_matrix(), t), src, dst)


def rotation_angle_deg(r: FloatArray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(r[:3, :3]) - 1.0) / 2.0, -1.0, 1.0))))


def score_pair(
    name: str, reg_pair: PairRegistration, sub_to_master: FloatArray, orc: Oracle
) -> dict[str, Any]:
    """The benchmark's figures of one registered pair against its oracle."""
    res = orc.residuals_m(sub_to_master)
    oracle_med = float(np.median(orc.residuals_m(orc.sub_to_master)))
    q = reg_pair.quality
    rot_err = rotation_angle_deg(sub_to_master[:3, :3].T @ orc.sub_to_master[:3, :3])
    origin_err = float(np.linalg.norm(sub_to_master[:3, 3] - orc.sub_to_master[:3, 3]))
    rot_ci = float(q.extra.get("rotation_ci95_deg", 1.96 * q.rotation_sd_deg))
    trans_sd = q.extra.get("translation_sd_mm")
    trans_ci = q.extra.get("translation_ci95_mm")
    inside_rot = rot_err <= rot_ci
    inside_pos = trans_ci is None or origin_err * 1000.0 <= float(trans_ci)
    return {
        "pair": name,
        "oracle_median_mm": round(oracle_med * 1000.0, 2),
        "median_mm": round(float(np.median(res)) * 1000.0, 2),
        "ratio": round(float(np.median(res)) / oracle_med, 3),
        "rotation_error_deg": round(rot_err, 2),
        "baseline_error_mm": round(origin_err * 1000.0, 1),
        "angle_deg": round(rotation_angle_deg(sub_to_master), 2),
        "oracle_angle_deg": round(rotation_angle_deg(orc.sub_to_master), 2),
        "baseline_m": round(float(np.linalg.norm(sub_to_master[:3, 3])), 3),
        "oracle_baseline_m": round(float(np.linalg.norm(orc.sub_to_master[:3, 3])), 3),
        "reported_rotation_sd_deg": round(q.rotation_sd_deg, 2),
        "reported_rotation_ci95_deg": round(rot_ci, 2),
        "reported_translation_sd_mm": None if trans_sd is None else round(float(trans_sd), 1),
        "reported_translation_ci95_mm": None if trans_ci is None else round(float(trans_ci), 1),
        "inside_interval": bool(inside_rot and inside_pos),
        "warnings": list(q.warnings),
        "steps": list(q.extra.get("selected_steps", q.steps)),
    }


def run_config(
    pairs: list[tuple[str, Path, Path]], config: RegistrationConfig
) -> list[dict[str, Any]]:
    """Register every pair with ``config`` and score it."""
    from tracking.sources.azure_csv import read_azure_csv

    rows = []
    for name, master, sub in pairs:
        rec = read_azure_csv([master, sub])
        orc = oracle(rec)
        reg = register(rec, config)
        ext = reg.extrinsics.cam_to_world()
        est = invert(ext["master"]) @ ext["sub"]
        first = reg.pairs[0]
        if not isinstance(first, PairRegistration):
            rows.append({"pair": name, "failed": first.reason})
            continue
        rows.append(score_pair(name, first, est, orc))
    return rows


def summary(rows: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in rows if "failed" not in r]
    return {
        "pairs": rows,
        "worst_ratio": max((r["ratio"] for r in ok), default=float("inf")),
        "worst_rotation_error_deg": max((r["rotation_error_deg"] for r in ok), default=None),
        "worst_baseline_error_mm": max((r["baseline_error_mm"] for r in ok), default=None),
        "coverage_of_interval": (
            round(sum(r["inside_interval"] for r in ok) / len(ok), 3) if ok else None
        ),
        "failed": len(rows) - len(ok),
        "warned_pairs": sum(1 for r in ok if r["warnings"]),
    }


def bench_registration_real(
    configs: Mapping[str, RegistrationConfig],
    json_path: Path | None = None,
    *,
    data: Path = DEFAULT_DATA,
) -> dict[str, Any]:
    """Run every configuration on every pair, print the tables, write JSON (module docstring).
    The first configuration's figures are also the top-level ``pairs`` / ``worst_ratio`` /
    ``coverage_of_interval``."""
    from rich.table import Table

    from tracking.cli._console import console
    from tracking.errors import ValidationError

    pairs = pairs_in(data)
    if not pairs:
        raise ValidationError(
            f"no master/sub pairs under {data} (expected <subject>/azure/<set>_master/"
            "positions_3d.csv and its _sub twin; see shared/data/README.md)"
        )
    results = {label: summary(run_config(pairs, cfg)) for label, cfg in configs.items()}
    for label, res in results.items():
        table = Table(title=f"registration on real pairs: {label}")
        cols = ("pair", "oracle mm", "median mm", "ratio", "rot err deg", "origin err mm",
                "rot 95% deg", "pos 95% mm", "inside", "warnings")  # fmt: skip
        for c in cols:
            table.add_column(c, justify="left" if c in ("pair", "warnings") else "right")
        for r in res["pairs"]:
            if "failed" in r:
                table.add_row(r["pair"], *[""] * 8, f"failed: {r['failed']}")
                continue
            table.add_row(
                r["pair"], f"{r['oracle_median_mm']:.1f}", f"{r['median_mm']:.1f}",
                f"{r['ratio']:.2f}", f"{r['rotation_error_deg']:.2f}",
                f"{r['baseline_error_mm']:.0f}", f"{r['reported_rotation_ci95_deg']:.2f}",
                "" if r["reported_translation_ci95_mm"] is None
                else f"{r['reported_translation_ci95_mm']:.0f}",
                "yes" if r["inside_interval"] else "no", str(len(r["warnings"])),
            )  # fmt: skip
        console.print(table)
        console.print(
            f"worst ratio {res['worst_ratio']:.2f}, coverage of the 95% interval "
            f"{res['coverage_of_interval']}"
        )
    first = next(iter(results.values()))
    doc = {
        "data": str(data),
        "baseline": next(iter(results)),
        "pairs": first["pairs"],
        "worst_ratio": first["worst_ratio"],
        "coverage_of_interval": first["coverage_of_interval"],
        "configs": results,
    }
    if json_path is not None:
        json_path.write_text(json.dumps(doc, indent=2), encoding="utf-8")
        console.print(f"wrote {json_path}")
    return doc
