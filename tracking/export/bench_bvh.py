"""BVH round trip: how far the written file's forward kinematics sit from the fused skeleton.

The fused recording comes from the documented pipeline (:mod:`tracking.export.pipeline`:
simulate, register, fuse). Its BVH (centimetres, the default) is read back with the PyPI
``bvh`` parser (an independent reader, a dev dependency) and every joint is rebuilt by forward
kinematics here
(``p_child = p_parent + R_parent @ offset``, ``R = R_parent @ Rz Rx Ry`` in channel order).
The errors are taken on the frames where the person is present, on the joints the fusion
reports Tracked (and, apart, Inferred).

The file is written in the default hierarchy (the Kinect joints plus a zero-offset branch joint
per side branch, :data:`~tracking.export.bvh.BRANCH_JOINTS`). Baselines in the same run, both
with the 25 Kinect joints only: each joint turned by the least-squares rotation over its
children (one rotation cannot place all children of SpineBase, SpineShoulder and the hands
when their geometry differs from the rest pose), and every bone along the fused bone's
direction (what the exporter did before it aimed each bone from its rebuilt parent at the
fused joint). Per joint, the errors of the file and of the first baseline.
A second oracle, a rigid worker with the same motion (the file's own forward kinematics fed
back as the fused skeleton), shows what only the exporter's rotations, offsets and rounding
put off: the fused skeleton's bones change length from frame to frame, which a file with one
length per bone cannot follow.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from tracking.body import JOINT_NAMES, N_JOINTS, Body, SensorFrame, TrackingState
from tracking.export.bvh import (
    BvhMotion,
    Hierarchy,
    bvh_motion,
    format_bvh,
    metadata_bone_lengths,
    person_series,
)
from tracking.export.sources import fused_stream
from tracking.recording import Recording, SensorStream, read_recording

FloatArray = npt.NDArray[np.float64]


def bvh_forward_kinematics(text: str) -> tuple[list[str], FloatArray]:
    """Joint names and ``(T, J, 3)`` world positions (file units) of a BVH file's motion, read
    with the PyPI ``bvh`` parser."""
    from bvh import Bvh

    doc = Bvh(text)
    names: list[str] = []
    nodes: list[tuple[str, int]] = []  # (name, parent index)

    def walk(node: Any, parent: int) -> None:
        names.append(node.name)
        nodes.append((node.name, parent))
        me = len(names) - 1
        for child in node.filter("JOINT"):
            walk(child, me)

    walk(next(doc.root.filter("ROOT")), -1)
    frames = np.asarray(doc.frames, dtype=np.float64)
    t = frames.shape[0]
    out = np.zeros((t, len(names), 3))
    rot = np.zeros((t, len(names), 3, 3))
    for k, (name, parent) in enumerate(nodes):
        channels = doc.joint_channels(name)
        start = doc.get_joint_channels_index(name)
        values = frames[:, start : start + len(channels)]
        by = {c: values[:, i] for i, c in enumerate(channels)}
        rch = [c for c in channels if c.endswith("rotation")]
        local = Rotation.from_euler(
            "".join(c[0] for c in rch), np.stack([by[c] for c in rch], axis=1), degrees=True
        ).as_matrix()
        if parent < 0:
            out[:, k] = np.stack([by["Xposition"], by["Yposition"], by["Zposition"]], axis=1)
            rot[:, k] = local
        else:
            offset = np.asarray(doc.joint_offset(name), dtype=np.float64)
            out[:, k] = out[:, parent] + np.einsum("tab,b->ta", rot[:, parent], offset)
            rot[:, k] = np.einsum("tab,tbc->tac", rot[:, parent], local)
    return names, out


def _stats(err_m: FloatArray) -> dict[str, float]:
    e = err_m * 1000.0
    if e.size == 0:
        return {"n": 0, "median_mm": float("nan"), "p95_mm": float("nan"), "max_mm": float("nan")}
    return {
        "n": int(e.size),
        "median_mm": float(np.median(e)),
        "p95_mm": float(np.percentile(e, 95)),
        "max_mm": float(e.max()),
    }


def _rigid_copy(rec: Recording, pid: int, positions: FloatArray) -> Recording:
    """``rec`` with person ``pid``'s fused positions replaced by ``positions`` (``(T, 25, 3)``,
    one row per frame the person is in, in time order): a rigid worker with the same motion."""
    stream = rec.streams["fusion"]
    frames = []
    k = 0
    for frame in stream:
        bodies = []
        for b in frame.bodies:
            if b.tracking_id == pid:
                b = Body(tracking_id=pid, positions=positions[k], states=b.states)
                k += 1
            bodies.append(b)
        frames.append(SensorFrame("fusion", frame.frame_number, frame.timestamp_ns, tuple(bodies)))
    return Recording(
        sensors=rec.sensors, streams={"fusion": SensorStream.from_frames("fusion", frames)}
    )


def _errors(
    rec: Recording, pid: int, workdir: Path, *, aim: bool, hierarchy: Hierarchy
) -> tuple[BvhMotion, FloatArray, FloatArray, FloatArray, npt.NDArray[np.uint8]]:
    """Write, read back, rebuild: the motion, the errors ``(F, 25)`` (m) on the person's
    frames, their fused positions and states, and the rebuilt positions."""
    _, series = person_series(rec, pid)
    motion = bvh_motion(
        series,
        session_ns=fused_stream(rec).timestamp_ns,
        bone_lengths=metadata_bone_lengths(rec.meta, pid),
        aim=aim,
        hierarchy=hierarchy,
    )
    out = workdir / f"round_trip_{hierarchy}{'' if aim else '_fused_directions'}.bvh"
    out.write_text(format_bvh(motion), encoding="ascii")  # centimetres, the default
    names, fk = bvh_forward_kinematics(out.read_text(encoding="ascii"))
    fk = fk[:, [names.index(n) for n in JOINT_NAMES]] / 100.0
    assert motion.present is not None
    grid = np.flatnonzero(motion.present)
    if grid.size != series.timestamp_ns.shape[0]:
        raise RuntimeError("bvh round trip: the person's frames do not map one-to-one")
    order = np.argsort(series.timestamp_ns, kind="stable")
    pos = np.asarray(series.positions, dtype=np.float64)[order]
    states = np.asarray(series.states)[order]
    got = fk[grid]
    return motion, np.linalg.norm(got - pos, axis=-1), pos, got, states


def _per_joint(err: FloatArray, tracked: npt.NDArray[np.bool_]) -> dict[str, dict[str, float]]:
    return {
        JOINT_NAMES[j]: _stats(err[tracked[:, j], j])
        for j in range(N_JOINTS)
        if tracked[:, j].any()
    }


def bvh_round_trip(
    fused: Path | Recording,
    workdir: Path,
    *,
    person: int | None = None,
    rigid_oracle: bool = True,
    hierarchy: Hierarchy = "branches",
) -> dict[str, Any]:
    """Write ``person`` of ``fused`` as BVH (centimetres) in ``hierarchy``, read it back, compare;
    see the module.

    ``rigid_oracle``: also run the round trip on a rigid worker with the same motion (the
    file's own forward kinematics as the fused skeleton), which only the exporter's own
    rotations, offsets and rounding can put off. The baselines are measured with the 25
    Kinect joints only."""
    rec = fused if isinstance(fused, Recording) else read_recording(fused)
    pid, _ = person_series(rec, person)
    motion, err, pos, got, states = _errors(rec, pid, workdir, aim=True, hierarchy=hierarchy)
    _, kinect_err, _, _, _ = _errors(rec, pid, workdir, aim=True, hierarchy="kinect")
    _, base_err, _, _, _ = _errors(rec, pid, workdir, aim=False, hierarchy="kinect")
    tracked = (states == TrackingState.Tracked) & np.isfinite(err)
    inferred = (states == TrackingState.Inferred) & np.isfinite(err)
    frame_times = motion.frame_time_s
    rigid: dict[str, Any] | None = None
    if rigid_oracle:
        copy = _rigid_copy(rec, pid, np.where(np.isfinite(pos[..., :1]), got, np.nan))
        inner = bvh_round_trip(copy, workdir, person=pid, rigid_oracle=False, hierarchy=hierarchy)
        rigid = {"tracked": inner["tracked"], "inferred": inner["inferred"]}
    return {
        "person": pid,
        "hierarchy": hierarchy,
        "joints_in_file": len(motion.names),
        "frames": int(motion.root_positions.shape[0]),
        "present_frames": int(pos.shape[0]),
        "held_frames": motion.held_frames,
        "frame_time_s": frame_times,
        "timeline_s": motion.root_positions.shape[0] * frame_times,
        "session_s": float(
            (rec.streams["fusion"].timestamp_ns[-1] - rec.streams["fusion"].timestamp_ns[0]) / 1e9
        )
        + frame_times,
        "tracked": _stats(err[tracked]),
        "inferred": _stats(err[inferred]),
        "baseline_kinect_joints_tracked": _stats(kinect_err[tracked]),
        "baseline_kinect_joints_inferred": _stats(kinect_err[inferred]),
        "baseline_fused_directions_tracked": _stats(base_err[tracked]),
        "per_joint_tracked": _per_joint(err, tracked),
        "per_joint_tracked_kinect_joints": _per_joint(kinect_err, tracked),
        "rigid_oracle": rigid,
    }
