"""BVH round trip: write a fused recording, read it back with the PyPI ``bvh`` parser (an
independent reader), rebuild the joint positions by forward kinematics here, compare."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from bvh import Bvh
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from tests.tracking.export.synthetic import (
    EPOCH_NS,
    PERIOD_NS,
    fused_frames,
    fused_recording,
    posed,
)
from tracking.body import (
    JOINT_NAMES,
    N_JOINTS,
    PARENT,
    Joint,
    JointSeries,
    SensorFrame,
    TrackingState,
)
from tracking.export.bench_bvh import bvh_forward_kinematics, bvh_round_trip
from tracking.export.bvh import BRANCH_JOINTS, bvh_motion, format_bvh, write_bvh
from tracking.export.errors import ExportConfigError
from tracking.recording import Recording, SensorInfo, SensorStream

#: Stated tolerance of the round trip on the synthetic worker (metres): position error of every
#: tracked joint in the frames checked. Measured: 0.019 mm worst (print rounding, median bone
#: lengths of float32 positions; each joint is aimed at its fused children).
TOLERANCE_M = 0.002
#: Tolerance where every bone keeps one length (metres): what the file's print rounding (4
#: decimals of centimetres and degrees) leaves.
ROUNDING_M = 2e-5


def _fk(doc: Bvh, frame: int) -> dict[str, np.ndarray]:
    """World positions (BVH units) of every joint: p_child = p + R_parent @ offset."""
    out: dict[str, np.ndarray] = {}

    def visit(node, parent_rot: np.ndarray, parent_pos: np.ndarray) -> None:
        name = node.name
        offset = np.array(doc.joint_offset(name))
        channels = doc.joint_channels(name)
        values = {c: doc.frame_joint_channel(frame, name, c) for c in channels}
        if "Xposition" in values:
            pos = np.array([values["Xposition"], values["Yposition"], values["Zposition"]])
        else:
            pos = parent_pos + parent_rot @ offset
        rot_channels = [c for c in channels if c.endswith("rotation")]
        order = "".join(c[0] for c in rot_channels)
        local = Rotation.from_euler(order, [values[c] for c in rot_channels], degrees=True)
        rot = parent_rot @ local.as_matrix()
        out[name] = pos
        for child in node.filter("JOINT"):
            visit(child, rot, pos)

    visit(next(doc.root.filter("ROOT")), np.eye(3), np.zeros(3))
    return out


def test_round_trip_reconstructs_joint_positions(tmp_path: Path) -> None:
    rec = fused_recording(90)
    out = tmp_path / "worker.bvh"
    pid, _ = write_bvh(rec, out)
    assert pid == 7
    doc = Bvh(out.read_text())
    names = doc.get_joints_names()
    assert names[0] == "SpineBase" and set(names) == set(JOINT_NAMES) | set(BRANCH_JOINTS.values())
    for side, branch in BRANCH_JOINTS.items():  # a zero-offset joint at the parent, per branch
        assert doc.joint_parent(side.name).name == branch
        assert doc.joint_parent(branch).name == JOINT_NAMES[PARENT[side]]
        assert doc.joint_offset(branch) == (0.0, 0.0, 0.0)
        assert doc.joint_channels(branch) == ["Zrotation", "Xrotation", "Yrotation"]
    assert len(doc.frames) == 90
    assert float(doc.search("Frame", "Time:")[0].value[2]) == pytest.approx(
        PERIOD_NS / 1e9, abs=1e-6
    )
    stream = rec.streams["fusion"]
    worst = 0.0
    for t in range(0, 90, 7):
        got = _fk(doc, t)
        body = stream.frame(t).bodies[0]
        for j, name in enumerate(JOINT_NAMES):
            if body.states[j] == TrackingState.NotTracked:
                continue
            err = float(np.linalg.norm(got[name] / 100.0 - body.positions[j]))
            worst = max(worst, err)
    print(f"BVH round trip: worst joint error {worst * 1000:.3f} mm")
    assert worst < TOLERANCE_M


def test_metres_and_bad_person(tmp_path: Path) -> None:
    rec = fused_recording(10)
    write_bvh(rec, tmp_path / "m.bvh", unit="m")
    doc = Bvh((tmp_path / "m.bvh").read_text())
    root = doc.frame_joint_channel(0, "SpineBase", "Yposition")
    assert root == pytest.approx(1.0, abs=1e-3)  # the synthetic worker's pelvis height
    with pytest.raises(ExportConfigError, match=r"no person 99 .* persons are \[7\]"):
        write_bvh(rec, tmp_path / "x.bvh", person=99)


def _with_gaps(n: int, absent: set[int]) -> Recording:
    """The synthetic worker, missing from the frames in ``absent`` (the frames stay)."""
    frames = []
    for f in fused_frames(n):
        bodies = () if f.frame_number in absent else f.bodies
        frames.append(SensorFrame("fusion", f.frame_number, f.timestamp_ns, bodies))
    return Recording(
        sensors=(SensorInfo("fusion", model="ergotrack fusion"),),
        streams={"fusion": SensorStream.from_frames("fusion", frames)},
    )


def test_every_session_frame_on_a_constant_frame_time(tmp_path: Path) -> None:
    absent = {0, 1, 10, 11, 12, 29}
    rec = _with_gaps(30, absent)
    out = tmp_path / "gaps.bvh"
    _, motion = write_bvh(rec, out)
    doc = Bvh(out.read_text())
    assert len(doc.frames) == 30  # the whole session, not the 24 frames with the person
    assert float(doc.search("Frame", "Time:")[0].value[2]) == pytest.approx(PERIOD_NS / 1e9)
    assert motion.present is not None and motion.held_frames == len(absent)
    assert set(np.flatnonzero(~motion.present)) == absent
    stream = rec.streams["fusion"]
    # absent frames hold the last pose (the first one before the person appears)
    for t, source in [(0, 2), (1, 2), (10, 9), (12, 9), (29, 28)]:
        held, last = _fk(doc, t), _fk(doc, source)
        for name in JOINT_NAMES:
            np.testing.assert_allclose(held[name], last[name], atol=1e-9)
    for t in (2, 9, 13, 28):  # present frames are the fused skeleton
        got = _fk(doc, t)
        body = stream.frame(t).bodies[0]
        assert np.linalg.norm(got["Head"] / 100.0 - body.positions[Joint.Head]) < TOLERANCE_M


def test_bone_lengths_from_metadata_are_preferred(tmp_path: Path) -> None:
    base = fused_recording(20)
    measured = person_bone_lengths_of(base)
    meta = {"bone_lengths_m": {"7": {"ElbowLeft": 0.31, "KneeRight": 0.45}}}
    rec = Recording(sensors=base.sensors, streams=base.streams, meta=meta)
    _, motion = write_bvh(rec, tmp_path / "meta.bvh", unit="m")
    lengths = np.linalg.norm(motion.offsets, axis=-1)
    assert lengths[Joint.ElbowLeft] == pytest.approx(0.31)
    assert lengths[Joint.KneeRight] == pytest.approx(0.45)
    assert lengths[Joint.WristLeft] == pytest.approx(measured[Joint.WristLeft])  # not given
    # The offline fusion's own names ("Parent-Child", None where it could not estimate a bone).
    fusion_meta = {"bone_lengths_m": {"7": {"ShoulderLeft-ElbowLeft": 0.29, "WristLeft": None}}}
    rec = Recording(sensors=base.sensors, streams=base.streams, meta=fusion_meta)
    _, motion = write_bvh(rec, tmp_path / "fusion-meta.bvh", unit="m")
    lengths = np.linalg.norm(motion.offsets, axis=-1)
    assert lengths[Joint.ElbowLeft] == pytest.approx(0.29)
    assert lengths[Joint.WristLeft] == pytest.approx(measured[Joint.WristLeft])
    for bad, message in [
        ({"7": {"Elbow": 0.3}}, "no bone 'Elbow'"),
        ({"7": {"HipLeft-ElbowLeft": 0.3}}, "no bone 'HipLeft-ElbowLeft'"),
        ({"7": {"ElbowLeft": -1}}, r"expected metres in \(0, 2\), got -1"),
        ({"7": [0.3]}, "must map joint names to metres"),
    ]:
        broken = Recording(sensors=base.sensors, streams=base.streams, meta={"bone_lengths_m": bad})
        with pytest.raises(ExportConfigError, match=message):
            write_bvh(broken, tmp_path / "bad.bvh")
    assert not (tmp_path / "bad.bvh").exists()


def person_bone_lengths_of(rec: Recording) -> np.ndarray:
    _, motion = write_bvh(rec, Path(os.devnull), unit="m")
    return np.linalg.norm(motion.offsets, axis=-1)


def test_round_trip_on_the_documented_pipeline(pipeline_fused: Path, tmp_path: Path) -> None:
    """The figure docs/export.md states, from simulate, register, fuse, export."""
    result = bvh_round_trip(pipeline_fused, tmp_path)
    assert result["frames"] == result["present_frames"] + result["held_frames"]
    assert result["timeline_s"] == pytest.approx(result["session_s"], abs=1e-6)
    tracked, rigid = result["tracked"], result["rigid_oracle"]["tracked"]
    print(f"BVH round trip on the pipeline: {tracked}; rigid worker: {rigid}")
    # A rigid worker with the same motion comes back to within print rounding.
    assert rigid["max_mm"] < ROUNDING_M * 1000
    # The offline fusion holds each person to one set of bone lengths, which the file uses,
    # and every bone is aimed on its own (a joint per side branch): the fused skeleton comes
    # back to within print rounding, far inside docs/export.md's targets (median 5 mm, p95
    # 15 mm), Tracked and Inferred alike.
    assert tracked["max_mm"] < ROUNDING_M * 1000
    assert result["inferred"]["max_mm"] < ROUNDING_M * 1000
    assert result["joints_in_file"] == 31 and set(result["per_joint_tracked"]) <= set(JOINT_NAMES)
    # Both baselines of the same run (25 Kinect joints only) fall short of it.
    assert result["baseline_kinect_joints_tracked"]["p95_mm"] > tracked["p95_mm"]
    assert result["baseline_fused_directions_tracked"]["median_mm"] > tracked["median_mm"]


def test_kinect_hierarchy_has_the_25_joints_only(tmp_path: Path) -> None:
    rec = fused_recording(20)
    out = tmp_path / "kinect.bvh"
    _, motion = write_bvh(rec, out, hierarchy="kinect")
    doc = Bvh(out.read_text())
    assert doc.get_joints_names() == [n for n in _file_order(JOINT_NAMES, PARENT)]
    assert len(motion.names) == N_JOINTS
    for c in range(1, N_JOINTS):
        assert doc.joint_parent(JOINT_NAMES[c]).name == JOINT_NAMES[PARENT[c]]
    with pytest.raises(ExportConfigError, match="hierarchy must be one of branches, kinect"):
        write_bvh(rec, tmp_path / "bad.bvh", hierarchy="cmu")  # type: ignore[arg-type]


def _file_order(names: list[str] | tuple[str, ...], parents: object) -> list[str]:
    """Depth first from the root, children in joint order (how the file lists them)."""
    par = [int(p) for p in parents]  # type: ignore[attr-defined]
    out: list[str] = []

    def walk(j: int) -> None:
        out.append(names[j])
        for c in range(len(par)):
            if par[c] == j:
                walk(c)

    walk(par.index(-1))
    return out


#: Side joints, the parent they turn about, and the joints that move with them.
_SIDES = [
    (Joint.SpineBase, [Joint.HipLeft, Joint.KneeLeft, Joint.AnkleLeft, Joint.FootLeft]),
    (Joint.SpineBase, [Joint.HipRight, Joint.KneeRight, Joint.AnkleRight, Joint.FootRight]),
    (Joint.SpineShoulder, [Joint.ShoulderLeft, Joint.ElbowLeft, Joint.WristLeft,
                           Joint.HandLeft, Joint.HandTipLeft, Joint.ThumbLeft]),
    (Joint.SpineShoulder, [Joint.ShoulderRight, Joint.ElbowRight, Joint.WristRight,
                           Joint.HandRight, Joint.HandTipRight, Joint.ThumbRight]),
    (Joint.HandLeft, [Joint.ThumbLeft]),
    (Joint.HandRight, [Joint.ThumbRight]),
]  # fmt: skip


def _moving_branches(angles: np.ndarray) -> JointSeries:
    """The synthetic worker with each side branch turned about its parent joint by
    ``angles`` ``(T, 6, 3)`` (rotation vectors, rad) per frame: shrugs, hip hikes and thumbs
    that move against the rest of the body while every bone keeps its length."""
    t = angles.shape[0]
    pos = np.empty((t, N_JOINTS, 3))
    for k in range(t):
        p = posed(k * PERIOD_NS / 1e9)
        for (pivot, moving), rv in zip(_SIDES, angles[k], strict=True):
            p[moving] = Rotation.from_rotvec(rv).apply(p[moving] - p[pivot]) + p[pivot]
        pos[k] = p
    return JointSeries(
        timestamp_ns=EPOCH_NS + PERIOD_NS * np.arange(t, dtype=np.int64),
        positions=pos,
        states=np.full((t, N_JOINTS), TrackingState.Tracked, dtype=np.uint8),
        orientations=np.full((t, N_JOINTS, 4), np.nan),
    )


@settings(max_examples=15, deadline=None)
@given(
    st.integers(min_value=2, max_value=6),
    st.floats(min_value=0.05, max_value=0.6),
    st.integers(min_value=0, max_value=2**32 - 1),
)
def test_branch_joints_place_side_branches_that_move(
    frames: int, amplitude: float, seed: int
) -> None:
    """With a joint per side branch, every joint comes back to within print rounding however
    the branches move against their parents; one rotation per joint (``kinect``) cannot."""
    rng = np.random.default_rng(seed)
    angles = rng.uniform(-amplitude, amplitude, size=(frames, len(_SIDES), 3))
    series = _moving_branches(angles)
    truth = np.asarray(series.positions)
    errors = {}
    for hierarchy in ("branches", "kinect"):
        motion = bvh_motion(series, hierarchy=hierarchy)
        names, fk = bvh_forward_kinematics(format_bvh(motion))
        got = fk[:, [names.index(n) for n in JOINT_NAMES]] / 100.0
        errors[hierarchy] = np.linalg.norm(got - truth, axis=-1)
    assert errors["branches"].max() < ROUNDING_M
    if amplitude > 0.2:  # the branches move far from any one rigid arrangement
        assert errors["kinect"].max() > 100 * ROUNDING_M


def test_own_reader_reads_the_file_as_the_pypi_reader(tmp_path: Path) -> None:
    """ergotrack's BVH reader (the simulator's, for CMU files) and the PyPI one agree on the
    file, branch joints and End Sites included."""
    from tracking.sources.bvh import read_bvh

    out = tmp_path / "worker.bvh"
    write_bvh(fused_recording(12), out)
    own = read_bvh(out)
    names, fk = bvh_forward_kinematics(out.read_text())
    assert set(names) <= set(own.names)
    world = np.asarray(own.world_positions())[:, [list(own.names).index(n) for n in names]]
    np.testing.assert_allclose(world, fk, atol=1e-9)
