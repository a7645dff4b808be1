"""``ergotrack bench export``: time formatting one 20-joint DTrack frame, and measure the BVH
round trip on the documented pipeline's recording (:mod:`tracking.export.bench_bvh`).

Measured in the same run: :func:`~tracking.export.dtrack.format_dtrack` (vectorised angles and
digits: the numbers of a frame written by a few numpy operations into one byte buffer) and a
baseline that formats joint by joint the naive way (scipy
Euler angles per joint, an f-string per value, string concatenation). Both get the same
pose; the baseline's output is checked to be the same bytes. Also timed: the same frame with
the ``6dj`` line, whose joints are computed once for both lines.
"""

from __future__ import annotations

import json
import platform
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from rich.table import Table
from scipy.spatial.transform import Rotation

from tracking.body import N_JOINTS, Body, SensorFrame, TrackingState
from tracking.cli._console import console
from tracking.export.dtrack import EOL, DTrackLayout, format_dtrack
from tracking.export.joint_map import default_joint_map
from tracking.export.pose import PoseFrame, Poser

#: Requirement: one 20-joint frame in under 100 microseconds.
BUDGET_US = 100.0


def _pose() -> PoseFrame:
    """A 20-joint pose of a worker standing at an angle (positions from a fixed seed)."""
    rng = np.random.default_rng(7)
    base = np.array([0.0, 1.0, 0.0]) + rng.normal(scale=0.3, size=(N_JOINTS, 3))
    base[:, 1] = np.abs(base[:, 1])
    body = Body(
        tracking_id=1,
        positions=base,
        states=np.full(N_JOINTS, TrackingState.Tracked, dtype=np.uint8),
    )
    frame = SensorFrame("fusion", 123_456, 1_700_000_000_123_456_789, (body,))
    return Poser().update(frame)


def naive_format_dtrack(pose: PoseFrame, layout: DTrackLayout, *, latency_us: int = 0) -> bytes:
    """The baseline: the same datagram, formatted joint by joint without vectorising."""
    sec = pose.timestamp_ns // 1_000_000_000
    usec = (pose.timestamp_ns % 1_000_000_000) // 1000
    out = f"fr {pose.frame_number}{EOL}"
    out += f"ts {sec % 86400}.{usec:06d}{EOL}"
    out += f"ts2 {sec} {usec} {latency_us}{EOL}"
    out += f"6dcal {layout.n_cal}{EOL}"
    blocks = []
    person = pose.person_in(0)
    assert person is not None
    for k, bid in enumerate(layout.joint_map.ids):
        q = person.quality[k]
        if q < 0:
            blocks.append(f"[{bid} -1.000][0 0 0 0 0 0][0 0 0 0 0 0 0 0 0]")
            continue
        r = person.rotations[k]
        eta, theta, phi = Rotation.from_matrix(r).as_euler("XYZ", degrees=True)
        block = f"[{bid} {q:.3f}]["
        for v in person.positions_m[k] * 1000.0:
            block += f"{v + 0.0:.3f} "
        block += f"{eta + 0.0:.4f} {theta + 0.0:.4f} {phi + 0.0:.4f}]["
        block += " ".join(f"{r[i, c] + 0.0:.6f}" for c in range(3) for i in range(3)) + "]"
        blocks.append(block)
    out += f"6d {len(blocks)} " + " ".join(blocks) + EOL
    return out.encode("ascii")


def _time_us(fn: Callable[[], bytes], n: int, repeats: int = 5) -> float:
    best = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best.append((time.perf_counter() - t0) / n * 1e6)
    return float(np.median(best))


def bench_export(
    json_path: Path | None = None,
    *,
    n: int = 2000,
    bvh: bool = True,
    fused: Path | None = None,
) -> dict[str, Any]:
    """Time both formatters and, with ``bvh``, measure the BVH round trip on ``fused`` (default:
    a recording made by the documented pipeline in a temporary folder); print tables, write
    ``json_path``; returns the results."""
    results = _bench_format(n)
    if bvh:
        results["bvh_round_trip"] = _bench_bvh(fused)
    if json_path is not None:
        json_path.write_text(json.dumps(results, indent=2) + "\n", encoding="utf-8")
    return results


def _bench_bvh(fused: Path | None) -> dict[str, Any]:
    import tempfile

    from tracking.export.bench_bvh import bvh_round_trip
    from tracking.export.pipeline import SCENARIO, SECONDS, SEED, fused_session

    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        source = fused
        if source is None:
            console.print(
                f"making the recording: ergotrack simulate {SCENARIO} --seconds {SECONDS:g} "
                f"--seed {SEED}, register, fuse"
            )
            source = fused_session(work / "pipeline")
        result = bvh_round_trip(source, work)
    result["recording"] = str(fused) if fused is not None else (
        f"ergotrack simulate {SCENARIO} --seconds {SECONDS:g} --seed {SEED}, register, fuse"
    )  # fmt: skip
    table = Table(title=f"BVH round trip (PyPI bvh reader), person {result['person']}: "
                        f"{result['frames']} frames, {result['held_frames']} held, "
                        f"{result['joints_in_file']} joints in the file")  # fmt: skip
    table.add_column("joints")
    table.add_column("n", justify="right")
    table.add_column("median mm", justify="right")
    table.add_column("p95 mm", justify="right")
    table.add_column("max mm", justify="right")
    rows = [
        ("Tracked", result["tracked"]),
        ("Inferred", result["inferred"]),
        (
            "baseline: 25 Kinect joints, least-squares turn, Tracked",
            result["baseline_kinect_joints_tracked"],
        ),
        (
            "baseline: 25 Kinect joints, least-squares turn, Inferred",
            result["baseline_kinect_joints_inferred"],
        ),
        (
            "baseline: bones along the fused directions, Tracked",
            result["baseline_fused_directions_tracked"],
        ),
    ]
    if result["rigid_oracle"] is not None:
        rows.append(("rigid worker, same motion, Tracked", result["rigid_oracle"]["tracked"]))
    for label, st in rows:
        table.add_row(label, str(st["n"]), f"{st['median_mm']:.3g}", f"{st['p95_mm']:.3g}",
                      f"{st['max_mm']:.3g}")  # fmt: skip
    console.print(table)
    joints = Table(title="BVH round trip per joint, Tracked: the file and the 25-joint baseline")
    joints.add_column("joint")
    joints.add_column("n", justify="right")
    for col in ("median mm", "p95 mm", "max mm", "25 joints: median", "p95", "max"):
        joints.add_column(col, justify="right")
    per, kin = result["per_joint_tracked"], result["per_joint_tracked_kinect_joints"]
    for name in sorted(per, key=lambda k: -kin[k]["p95_mm"]):
        a, b = per[name], kin[name]
        joints.add_row(name, str(a["n"]), *(f"{st[k]:.3g}" for st in (a, b)
                       for k in ("median_mm", "p95_mm", "max_mm")))  # fmt: skip
    console.print(joints)
    console.print(
        f"timeline {result['timeline_s']:.3f} s for a {result['session_s']:.3f} s session "
        f"(frame time {result['frame_time_s'] * 1000:.3f} ms)",
        highlight=False,
    )
    return result


def _bench_format(n: int) -> dict[str, Any]:
    pose = _pose()
    layout = DTrackLayout(default_joint_map())
    layout_6dj = DTrackLayout(default_joint_map(), with_6dj=True)
    fast = format_dtrack(pose, layout)
    slow = naive_format_dtrack(pose, layout)
    same = fast == slow
    results: dict[str, Any] = {
        "benchmark": "format one 20-joint DTrack frame",
        "budget_us": BUDGET_US,
        "format_dtrack_us": _time_us(lambda: format_dtrack(pose, layout), n),
        "naive_baseline_us": _time_us(lambda: naive_format_dtrack(pose, layout), max(n // 4, 1)),
        "format_dtrack_6dj_us": _time_us(lambda: format_dtrack(pose, layout_6dj), n),
        "datagram_bytes": len(fast),
        "baseline_output_identical": same,
        "iterations": n,
        "python": platform.python_version(),
        "machine": platform.machine(),
    }
    results["speedup"] = results["naive_baseline_us"] / results["format_dtrack_us"]
    results["within_budget"] = results["format_dtrack_us"] < BUDGET_US
    table = Table(title="DTrack formatting, one 20-joint frame (median of 5 runs)")
    table.add_column("formatter")
    table.add_column("µs / frame", justify="right")
    table.add_column("bytes", justify="right")
    table.add_row("format_dtrack", f"{results['format_dtrack_us']:.1f}", str(len(fast)))
    table.add_row("naive per-joint baseline", f"{results['naive_baseline_us']:.1f}", str(len(slow)))
    table.add_row(
        "format_dtrack with the 6dj line",
        f"{results['format_dtrack_6dj_us']:.1f}",
        str(len(format_dtrack(pose, layout_6dj))),
    )
    console.print(table)
    verdict = "within" if results["within_budget"] else "OVER"
    console.print(
        f"{verdict} the {BUDGET_US:.0f} µs budget; {results['speedup']:.1f}x the baseline; "
        f"outputs identical: {same}"
    )
    return results
