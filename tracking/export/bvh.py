"""BVH export of one person of a fused recording (Blender, MotionBuilder).

Hierarchy: the 25 Kinect v2 joints under ``SpineBase`` (the root), each joint a ``JOINT``
with ``Zrotation Xrotation Yrotation`` channels (the root adds ``X/Y/Zposition``), each leaf
with an ``End Site``. By default (``"branches"``) each side branch, a child other than its
parent's :data:`~tracking.export.frames.PRIMARY_CHILD` (the hips off SpineBase, the shoulders
off SpineShoulder, the thumbs off the hands), hangs under its own zero-offset joint at the
parent (:data:`BRANCH_JOINTS`: ``PelvisLeft``, ``ClavicleLeft``, ``ThumbBaseLeft``, ...), the
way the CMU motion-capture files carry ``LHipJoint`` and ``LeftCollar``. One rotation per
joint cannot place all children of a joint whose children move against each other (a shrug,
a hip tilt, a thumb); with a joint per branch every bone is aimed on its own, so every joint
lands where the fusion put it, up to the change of its own bone's length. ``"kinect"``
writes the 25 joints only (one least-squares rotation per joint, side joints approximate).

The skeleton is the worker's: bone lengths from the recording's metadata where a fusion
stored them (:func:`metadata_bone_lengths`), else each bone's median length over the frames
where both its joints are Tracked. The rest pose is a T-pose (arms out along the worker's
left/right, legs down, feet forward, facing +z); side branches (hips, shoulders, thumbs) sit
where they are, by the median, in their parent's frame, at their bone's length.

Rotations start from the stable joint frames of :mod:`tracking.export.frames` (joint ``j``'s
global rotation ``F_j(t) @ F_j(rest).T``); each joint is then turned so that its children,
placed by forward kinematics from its rebuilt position, land as near their fused positions
as one rotation allows (:func:`_aimed`), so errors do not add up along a chain; a branch joint
turns by the shortest arc, in its parent's frame, from the rest offset onto the side joint.
Channel values are the Euler angles ``R = Rz Rx Ry`` (intrinsic, the order the channels are
listed) of each joint's rotation relative to its parent, unwrapped so that no channel jumps
by 360 degrees. The world frame is ergotrack's (+y up), so importers that expect Y-up files
(Blender's default) need no axis option; lengths are centimetres by default (Blender: import
with scale 0.01) or metres.

The motion covers every frame of the session (the fused recording) at one constant ``Frame
Time``; BVH has no way to mark a frame missing, so frames without the person hold their last
pose (the first before they appear), and :attr:`BvhMotion.present` says which are held. A
joint missing in a frame keeps its last frame (see the joint-frame rules); a branch joint
whose side joint is missing keeps its last turn.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Literal

import numpy as np
import numpy.typing as npt
from scipy.spatial.transform import Rotation

from tracking.body import JOINT_NAMES, N_JOINTS, PARENT, Joint, JointSeries, TrackingState
from tracking.export.errors import ExportConfigError
from tracking.export.frames import PRIMARY_CHILD, FrameParams, JointFrames, joint_frames
from tracking.export.sources import fused_stream
from tracking.recording import Recording

FloatArray = npt.NDArray[np.float64]
Unit = Literal["cm", "m"]
_SCALE: Final = {"cm": 100.0, "m": 1.0}

J = Joint
#: T-pose bone directions (worker's frame: +x left, +y up, +z forward), child joint -> unit.
_REST_DIRECTION: dict[Joint, tuple[float, float, float]] = {
    J.SpineMid: (0.0, 1.0, 0.0),
    J.SpineShoulder: (0.0, 1.0, 0.0),
    J.Neck: (0.0, 1.0, 0.0),
    J.Head: (0.0, 1.0, 0.0),
}
for _side, _sx in (("Left", 1.0), ("Right", -1.0)):
    for _name, _d in {
        "Shoulder": (1.0, -0.15, 0.0),
        "Elbow": (1.0, 0.0, 0.0),
        "Wrist": (1.0, 0.0, 0.0),
        "Hand": (1.0, 0.0, 0.0),
        "HandTip": (1.0, 0.0, 0.0),
        "Thumb": (0.5, 0.0, 0.85),
        "Hip": (1.0, -0.4, 0.0),
        "Knee": (0.0, -1.0, 0.0),
        "Ankle": (0.0, -1.0, 0.0),
        "Foot": (0.0, -0.2, 1.0),
    }.items():
        _REST_DIRECTION[Joint[_name + _side]] = (_sx * _d[0], _d[1], _d[2])

#: Bone lengths (m) for bones never measured in a recording (a 1.75 m worker).
_DEFAULT_LENGTH: dict[Joint, float] = {
    J.SpineMid: 0.25, J.SpineShoulder: 0.22, J.Neck: 0.07, J.Head: 0.14,
}  # fmt: skip
for _side in ("Left", "Right"):
    for _name, _len in {
        "Shoulder": 0.18, "Elbow": 0.28, "Wrist": 0.25, "Hand": 0.07, "HandTip": 0.08,
        "Thumb": 0.05, "Hip": 0.10, "Knee": 0.43, "Ankle": 0.43, "Foot": 0.13,
    }.items():  # fmt: skip
        _DEFAULT_LENGTH[Joint[_name + _side]] = _len

_CHILDREN: list[list[int]] = [
    [c for c in range(N_JOINTS) if PARENT[c] == j] for j in range(N_JOINTS)
]

Hierarchy = Literal["branches", "kinect"]
HIERARCHIES: Final[tuple[str, ...]] = ("branches", "kinect")

#: The side branches (children other than a joint's :data:`PRIMARY_CHILD`) and the name of the
#: zero-offset joint that carries the bone to each in the ``"branches"`` hierarchy. It sits at
#: the parent joint (``PelvisLeft`` at SpineBase, ``ClavicleLeft`` at SpineShoulder,
#: ``ThumbBaseLeft`` at HandLeft), so importers draw it as the bone parent -> side joint.
BRANCH_JOINTS: Final[dict[Joint, str]] = {
    J.HipLeft: "PelvisLeft",
    J.HipRight: "PelvisRight",
    J.ShoulderLeft: "ClavicleLeft",
    J.ShoulderRight: "ClavicleRight",
    J.ThumbLeft: "ThumbBaseLeft",
    J.ThumbRight: "ThumbBaseRight",
}


@dataclass(frozen=True)
class _Tree:
    """The file's joints: nodes ``0..24`` are the Kinect joints (by index), then the branch
    joints. ``joint[k]``: the Kinect joint a node is, or for a branch joint the side joint it
    carries; ``children[k]``: in file order (the Kinect order, a branch joint in place of its
    side joint); ``order``: parents first."""

    names: tuple[str, ...]
    parents: tuple[int, ...]
    joint: tuple[int, ...]
    branch: tuple[bool, ...]
    children: tuple[tuple[int, ...], ...]
    order: tuple[int, ...]


def _tree(hierarchy: Hierarchy) -> _Tree:
    if hierarchy not in HIERARCHIES:
        raise ExportConfigError(
            f"bvh: hierarchy must be one of {', '.join(HIERARCHIES)}, got {hierarchy!r}"
        )
    names = list(JOINT_NAMES)
    parents = [int(p) for p in PARENT]
    joint = list(range(N_JOINTS))
    branch = [False] * N_JOINTS
    if hierarchy == "branches":
        for side, name in BRANCH_JOINTS.items():
            names.append(name)
            parents.append(int(PARENT[side]))
            joint.append(int(side))
            branch.append(True)
            parents[side] = len(names) - 1
    n = len(names)
    children = tuple(
        tuple(sorted((c for c in range(n) if parents[c] == k), key=lambda c: joint[c]))
        for k in range(n)
    )
    order = [int(J.SpineBase)]
    for k in order:
        order.extend(children[k])
    return _Tree(tuple(names), tuple(parents), tuple(joint), tuple(branch), children, tuple(order))


@dataclass(frozen=True, eq=False)
class BvhMotion:
    """A skeleton and its motion, metres and rotation matrices (before formatting).

    The file's ``K`` joints are ``names`` with ``parents`` (``-1`` for the root): the 25 Kinect
    joints first, by index, then the branch joints of the ``"branches"`` hierarchy
    (:data:`BRANCH_JOINTS`). ``offsets`` ``(K, 3)``: each joint's offset from its parent in the
    rest pose (the root's and the branch joints' are zero); ``end_sites`` ``(K, 3)``: the End
    Site offset of each leaf (NaN for other joints); ``root_positions`` ``(T, 3)``;
    ``local_rotations`` ``(T, K, 3, 3)``: each joint's rotation relative to its parent (the
    root's is global).
    """

    offsets: FloatArray
    end_sites: FloatArray
    root_positions: FloatArray
    local_rotations: FloatArray
    frame_time_s: float
    #: ``(T,)`` the person is in the frame (else the frame holds their last pose)
    present: npt.NDArray[np.bool_] | None = None
    names: tuple[str, ...] = tuple(JOINT_NAMES)
    parents: tuple[int, ...] = tuple(int(p) for p in PARENT)

    @property
    def held_frames(self) -> int:
        return 0 if self.present is None else int((~self.present).sum())


def _rest_skeleton(lengths: FloatArray) -> FloatArray:
    p = np.zeros((N_JOINTS, 3))
    p[J.SpineBase] = (0.0, 1.0, 0.0)
    for j in _order():
        if j != J.SpineBase:
            d = np.asarray(_REST_DIRECTION[Joint(j)])
            p[j] = p[PARENT[j]] + lengths[j] * d / np.linalg.norm(d)
    return p


def _order() -> list[int]:
    """Joints parents-first."""
    out = [int(J.SpineBase)]
    for j in out:
        out.extend(_CHILDREN[j])
    return out


def _robust_median(values: FloatArray, good: npt.NDArray[np.bool_], fair: npt.NDArray[np.bool_],
                   *, at_least: int = 5) -> FloatArray | None:  # fmt: skip
    """Median of ``values`` over the ``good`` rows (both joints Tracked), else the ``fair``
    ones (both usable) when too few are good; ``None`` when there are none."""
    for sel in (good, fair):
        if int(sel.sum()) >= at_least:
            return np.asarray(np.median(values[sel], axis=0), dtype=np.float64)
    if fair.any():
        return np.asarray(np.median(values[fair], axis=0), dtype=np.float64)
    return None


def person_bone_lengths(
    pos: FloatArray, tracked: npt.NDArray[np.bool_], usable: npt.NDArray[np.bool_]
) -> FloatArray:
    """``(25,)`` each joint's bone length from its parent (metres; index 0 unused), the median
    over the frames where both joints are Tracked (usable ones where fewer than 5 are);
    a 1.75 m worker's length for a bone never seen."""
    lengths = np.zeros(N_JOINTS)
    for c in range(1, N_JOINTS):
        par = PARENT[c]
        length = np.linalg.norm(pos[:, c] - pos[:, par], axis=-1)
        got = _robust_median(length, tracked[:, c] & tracked[:, par], usable[:, c] & usable[:, par])
        lengths[c] = _DEFAULT_LENGTH[Joint(c)] if got is None else float(got)
    return lengths


def metadata_bone_lengths(meta: Mapping[str, Any], person: int) -> FloatArray | None:
    """Bone lengths a fusion stored for ``person`` in the recording's metadata, if any.

    Read from ``meta["bone_lengths_m"][str(person)]``, as the offline fusion's kinematic body
    writes it: a mapping of bones, named ``"Parent-Child"`` (or by the child joint alone), to
    metres, ``None`` where the fusion could not estimate a bone. Returns ``(25,)`` with NaN for
    bones not given, or ``None`` when the recording has none for the person.
    """
    table = meta.get("bone_lengths_m")
    if not isinstance(table, Mapping):
        return None
    entry = table.get(str(person), table.get(person))
    if entry is None:
        return None
    if not isinstance(entry, Mapping):
        raise ExportConfigError(
            f"bvh: metadata bone_lengths_m[{person}] must map joint names to metres, "
            f"got {type(entry).__name__}"
        )
    out = np.full(N_JOINTS, np.nan)
    for name, value in entry.items():
        parent, _, child = str(name).rpartition("-")
        if (
            child not in JOINT_NAMES
            or child == JOINT_NAMES[J.SpineBase]
            or (parent and parent != JOINT_NAMES[int(PARENT[JOINT_NAMES.index(child)])])
        ):
            raise ExportConfigError(f"bvh: metadata bone_lengths_m[{person}]: no bone {name!r}")
        if value is None:  # the fusion could not estimate this bone
            continue
        if isinstance(value, bool) or not isinstance(value, int | float) or not 0 < value < 2:
            raise ExportConfigError(
                f"bvh: metadata bone_lengths_m[{person}][{name!r}]: expected metres in (0, 2), "
                f"got {value!r}"
            )
        out[JOINT_NAMES.index(child)] = float(value)
    return out


def _timeline(
    timestamps_ns: npt.NDArray[np.int64], session_ns: npt.NDArray[np.int64] | None,
    frame_time_s: float | None,
) -> tuple[npt.NDArray[np.int64], int, float]:  # fmt: skip
    """Each of the person's frames' index on the session's constant-rate grid, the grid's
    length and its frame time (s)."""
    ts = np.asarray(timestamps_ns, dtype=np.int64)
    session = ts if session_ns is None or len(session_ns) == 0 else np.asarray(session_ns, np.int64)
    if frame_time_s is None:
        dt = np.diff(np.unique(session)).astype(np.float64) / 1e9
        frame_time_s = float(np.median(dt)) if dt.size else 1.0 / 30.0
    if not frame_time_s > 0:
        raise ExportConfigError(f"bvh: frame time must be positive, got {frame_time_s}")
    t0 = int(min(session.min(), ts.min()))
    t1 = int(max(session.max(), ts.max()))
    index = np.rint((ts - t0) / (frame_time_s * 1e9)).astype(np.int64)
    n = int(np.rint((t1 - t0) / (frame_time_s * 1e9))) + 1
    return index, n, frame_time_s


def bvh_motion(
    series: JointSeries,
    *,
    params: FrameParams = FrameParams(),
    frame_time_s: float | None = None,
    session_ns: npt.ArrayLike | None = None,
    bone_lengths: npt.ArrayLike | None = None,
    aim: bool = True,
    hierarchy: Hierarchy = "branches",
) -> BvhMotion:
    """The BVH skeleton and motion of one person's world-frame joint series.

    ``session_ns``: the timestamps of every frame of the session (the fused recording); the
    motion covers it from first to last on a constant frame time (default: the median frame
    spacing), and frames without the person hold their last pose (the first before they
    appear). ``bone_lengths`` ``(25,)`` (metres, NaN where unknown): lengths to use instead
    of the recording's medians. ``aim``: turn each bone to point from its rebuilt parent at
    the fused joint (:func:`_aimed`); without it, bones take the fused bone directions.
    ``hierarchy``: ``"branches"`` (default) gives each side branch its own zero-offset joint
    (:data:`BRANCH_JOINTS`), so every bone is aimed on its own; ``"kinect"`` writes the 25
    Kinect joints only, where a joint with several children turns them all with one rotation
    (the least-squares one) and the side joints sit only near their fused positions.
    """
    tree = _tree(hierarchy)
    pos_in = np.asarray(series.positions, dtype=np.float64)
    if pos_in.shape[0] == 0:
        raise ExportConfigError("bvh: the person has no frames")
    usable_in = np.asarray(series.states != TrackingState.NotTracked) & np.all(
        np.isfinite(pos_in), axis=-1
    )
    tracked_in = usable_in & np.asarray(series.states == TrackingState.Tracked)
    if not usable_in[:, J.SpineBase].any():
        raise ExportConfigError("bvh: SpineBase (the root) is never tracked")
    session = None if session_ns is None else np.asarray(session_ns, dtype=np.int64)
    index, n, frame_time_s = _timeline(series.timestamp_ns, session, frame_time_s)
    order = np.argsort(index, kind="stable")
    lengths = person_bone_lengths(pos_in, tracked_in, usable_in)
    if bone_lengths is not None:
        given = np.asarray(bone_lengths, dtype=np.float64)
        if given.shape != (N_JOINTS,):
            raise ExportConfigError(f"bvh: bone_lengths: expected 25 values, got {given.shape}")
        lengths = np.where(np.isfinite(given) & (given > 0), given, lengths)
    rest_pos = _rest_skeleton(lengths)
    rest = joint_frames(rest_pos, np.ones(N_JOINTS, dtype=bool)).rotations

    # joint frames over the person's own frames, in time order (continuity across gaps)
    m = order.size
    rot_p = np.empty((m, N_JOINTS, 3, 3))
    valid_p = np.zeros((m, N_JOINTS), dtype=bool)
    fresh_p = np.zeros((m, N_JOINTS), dtype=bool)
    prev: JointFrames | None = None
    for k, t in enumerate(order):
        prev = joint_frames(pos_in[t], usable_in[t], previous=prev, params=params)
        rot_p[k], valid_p[k], fresh_p[k] = prev.rotations, prev.valid, prev.valid & (prev.age == 0)
    pos_p, usable_p, tracked_p = pos_in[order], usable_in[order], tracked_in[order]
    # Before a joint's first valid frame, take that frame; never valid: follow its parent.
    for j in range(N_JOINTS):
        idx = np.flatnonzero(valid_p[:, j])
        if idx.size:
            last = np.maximum.accumulate(np.where(valid_p[:, j], np.arange(m), -1))
            rot_p[:, j] = rot_p[np.where(last >= 0, last, idx[0]), j]
    k_nodes = len(tree.names)
    global_p = np.empty((m, k_nodes, 3, 3))
    global_p[:, :N_JOINTS] = np.einsum("tjab,jcb->tjac", rot_p, rest)
    for j in _order():
        if not valid_p[:, j].any() and j != J.SpineBase:
            global_p[:, j] = global_p[:, PARENT[j]]
    for k in range(N_JOINTS, k_nodes):  # a branch joint starts as its parent joint
        global_p[:, k] = global_p[:, tree.parents[k]]

    offsets = np.zeros((k_nodes, 3))
    side = [c for c in range(1, N_JOINTS) if PRIMARY_CHILD[PARENT[c]] != c]
    for c in range(1, N_JOINTS):
        if c not in side:
            offsets[c] = lengths[c] * rest[PARENT[c]][:, 1]
    # a side branch (hips, shoulders, thumbs): where it sits in its parent's frame
    _measure_sides(offsets, side, rot_p, pos_p, pos_p, usable_p, tracked_p, fresh_p,
                   rest, rest_pos, lengths, tree)  # fmt: skip
    end_sites = np.full((k_nodes, 3), np.nan)
    for j in range(N_JOINTS):
        if not _CHILDREN[j]:
            end_sites[j] = 0.25 * lengths[j] * rest[j][:, 1]

    have = usable_p[:, J.SpineBase]
    last = np.maximum.accumulate(np.where(have, np.arange(m), -1))
    root_p = pos_p[np.where(last >= 0, last, np.flatnonzero(have)[0]), J.SpineBase]
    if aim:
        aimed, built = _aimed(global_p, tree, offsets, pos_p, usable_p, root_p)
        # once more with the side branches' offsets measured in the aimed frames
        aimed_frames = aimed[:, :N_JOINTS] @ rest[None]
        _measure_sides(offsets, side, aimed_frames, built[:, :N_JOINTS], pos_p, usable_p,
                       tracked_p, fresh_p, rest, rest_pos, lengths, tree, keep=True)  # fmt: skip
        global_p, _ = _aimed(global_p, tree, offsets, pos_p, usable_p, root_p)
    elif tree.branch[-1]:
        global_p, _ = _aimed(global_p, tree, offsets, pos_p, usable_p, root_p, joints=False)
    local_p = global_p.copy()
    for k in range(1, k_nodes):
        local_p[:, k] = np.einsum("tba,tbc->tac", global_p[:, tree.parents[k]], global_p[:, k])

    # onto the session's grid: each grid frame takes the person's latest frame at or before
    # it (the first before they appear)
    slot = np.full(n, -1, dtype=np.int64)
    slot[index[order]] = np.arange(m)
    present = slot >= 0
    filled = np.maximum.accumulate(slot)
    filled = np.where(filled >= 0, filled, 0)
    return BvhMotion(
        offsets, end_sites, root_p[filled], local_p[filled], frame_time_s, present=present,
        names=tree.names, parents=tree.parents,
    )  # fmt: skip


def _measure_sides(
    offsets: FloatArray,
    side: list[int],
    frames: FloatArray,
    parent_pos: FloatArray,
    pos: FloatArray,
    usable: npt.NDArray[np.bool_],
    tracked: npt.NDArray[np.bool_],
    fresh: npt.NDArray[np.bool_],
    rest: FloatArray,
    rest_pos: FloatArray,
    lengths: FloatArray,
    tree: _Tree,
    *,
    keep: bool = False,
) -> None:
    """Set each side joint's rest offset (in place) to where it sits, by the median, in its
    parent's joint frame ``frames`` ``(T, 25, 3, 3)`` (columns: the frame's axes in the world),
    from ``parent_pos`` ``(T, 25, 3)``; with a branch joint carrying it, scaled to the bone's
    length so that turning it reaches the joint. ``keep``: leave an offset never measured."""
    for c in side:
        par = int(PARENT[c])
        rel = np.nan_to_num(pos[:, c] - parent_pos[:, par])
        local = np.einsum("tba,tb->ta", frames[:, par], rel)
        good = tracked[:, c] & tracked[:, par] & fresh[:, par]
        fair = usable[:, c] & usable[:, par] & fresh[:, par]
        got = _robust_median(local, good, fair)
        if got is None:
            if not keep:
                offsets[c] = rest_pos[c] - rest_pos[par]
            continue
        off = rest[par] @ got
        norm = float(np.linalg.norm(off))
        if tree.parents[c] != par and norm > 1e-9:
            off = off * (lengths[c] / norm)
        offsets[c] = off


def _aimed(
    global_rot: FloatArray,
    tree: _Tree,
    offsets: FloatArray,
    pos: FloatArray,
    usable: npt.NDArray[np.bool_],
    root: FloatArray,
    *,
    joints: bool = True,
) -> tuple[FloatArray, FloatArray]:
    """``global_rot`` ``(T, K, 3, 3)`` with each joint turned so that its children, placed by
    the file's forward kinematics from the joint's rebuilt position (parents first), land as
    near their fused positions as one rotation allows: the least-squares rotation (Kabsch)
    over the children seen in the frame, the shortest arc onto the one child where only one is.
    With one length per bone, bones along the fused directions let each joint inherit every
    error of the joints above it; aimed, a joint is off by its own bone's change only.

    A branch joint turns, by the shortest arc in its parent's frame, onto its one side joint;
    where that joint is not seen it keeps its last turn (its first before it is seen).
    ``joints=False`` turns the branch joints only. Returns the rotations and ``(T, K, 3)`` the
    rebuilt positions."""
    g = global_rot.copy()
    t = pos.shape[0]
    built = np.zeros((t, len(tree.names), 3))
    built[:, J.SpineBase] = root
    for j in tree.order:
        par = tree.parents[j]
        if tree.branch[j]:
            c = tree.joint[j]
            seen = usable[:, c] & np.all(np.isfinite(pos[:, c]), axis=-1)
            v = np.einsum("tba,tb->ta", g[:, par], np.nan_to_num(pos[:, c] - built[:, j]))
            turn = _arc(np.broadcast_to(offsets[c], (t, 3)), v)
            if seen.any():
                last = np.maximum.accumulate(np.where(seen, np.arange(t), -1))
                turn = turn[np.where(last >= 0, last, np.flatnonzero(seen)[0])]
            else:
                turn = np.broadcast_to(np.eye(3), (t, 3, 3))
            g[:, j] = g[:, par] @ turn
        elif joints:
            kids = [c for c in tree.children[j] if not tree.branch[c]]
            if kids:
                _turn_onto(g[:, j], offsets[kids], pos[:, kids] - built[:, j, None],
                           usable[:, kids])  # fmt: skip
        for c in tree.children[j]:
            built[:, c] = built[:, j] + np.einsum("tab,b->ta", g[:, j], offsets[c])
    return g, built


def _turn_onto(
    g: FloatArray, offsets: FloatArray, targets: FloatArray, seen: npt.NDArray[np.bool_]
) -> None:
    """Turn the rotations ``g`` ``(T, 3, 3)`` in place so that the ``offsets`` ``(C, 3)`` they
    carry point at ``targets`` ``(T, C, 3)``: Kabsch over the children ``seen`` ``(T, C)``,
    the shortest arc where one is seen, unchanged where none is."""
    t = g.shape[0]
    a = np.einsum("tab,kb->tka", g, offsets)  # children as placed now
    w = (seen & np.all(np.isfinite(targets), axis=-1)).astype(np.float64)
    b = np.nan_to_num(targets)
    n_seen = w.sum(axis=1)
    h = np.einsum("tk,tka,tkb->tab", w, b, a)
    u, _, vt = np.linalg.svd(h)
    d = np.sign(np.linalg.det(u @ vt))
    fix = np.ones((t, 3))
    fix[:, 2] = d
    r = np.einsum("tab,tb,tbc->tac", u, fix, vt)
    one = n_seen == 1
    if one.any():
        k = np.argmax(w[one], axis=1)
        idx = np.flatnonzero(one)
        r[one] = _arc(a[idx, k], b[idx, k])
    turn = n_seen >= 1
    g[turn] = r[turn] @ g[turn]


def _arc(a: FloatArray, b: FloatArray) -> FloatArray:
    """``(N, 3, 3)`` the shortest-arc rotations taking the directions ``a`` onto ``b``
    (identity where either is zero or they are opposite)."""
    na = np.linalg.norm(a, axis=-1, keepdims=True)
    nb = np.linalg.norm(b, axis=-1, keepdims=True)
    out = np.broadcast_to(np.eye(3), (a.shape[0], 3, 3)).copy()
    ok = (na[:, 0] > 1e-9) & (nb[:, 0] > 1e-9)
    au, bu = a[ok] / na[ok], b[ok] / nb[ok]
    cos = np.einsum("ta,ta->t", au, bu)
    good = cos > -0.99
    v = np.cross(au, bu)[good]
    vx = np.zeros((v.shape[0], 3, 3))
    vx[:, 0, 1], vx[:, 0, 2], vx[:, 1, 2] = -v[:, 2], v[:, 1], -v[:, 0]
    vx[:, 1, 0], vx[:, 2, 0], vx[:, 2, 1] = v[:, 2], -v[:, 1], v[:, 0]
    sub = out[ok]
    sub[good] = np.eye(3) + vx + (vx @ vx) / (1.0 + cos[good])[:, None, None]
    out[ok] = sub
    return out


def format_bvh(motion: BvhMotion, *, unit: Unit = "cm") -> str:
    """The BVH text of ``motion`` (LF lines, tabs for indentation)."""
    if unit not in _SCALE:
        raise ExportConfigError(f"bvh: unit must be 'cm' or 'm', got {unit!r}")
    s = _SCALE[unit]
    names, parents = motion.names, motion.parents
    children: list[list[int]] = [[] for _ in names]
    for k, par in enumerate(parents):
        if par >= 0:
            children[par].append(k)
    # file order: the Kinect order, a branch joint in place of the side joint it carries
    key = [k if k < N_JOINTS else _carried(k, children) for k in range(len(names))]
    for kids in children:
        kids.sort(key=lambda c: key[c])
    lines: list[str] = ["HIERARCHY"]
    order: list[int] = []

    def emit(j: int, depth: int) -> None:
        order.append(j)
        ind = "\t" * depth
        head = "ROOT" if parents[j] < 0 else "JOINT"
        lines.append(f"{ind}{head} {names[j]}")
        lines.append(f"{ind}{{")
        off = motion.offsets[j] * s
        lines.append(f"{ind}\tOFFSET {off[0]:.6f} {off[1]:.6f} {off[2]:.6f}")
        if parents[j] < 0:
            lines.append(
                f"{ind}\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation"
            )
        else:
            lines.append(f"{ind}\tCHANNELS 3 Zrotation Xrotation Yrotation")
        for c in children[j]:
            emit(c, depth + 1)
        if not children[j]:
            e = motion.end_sites[j] * s
            lines.extend(
                [
                    f"{ind}\tEnd Site",
                    f"{ind}\t{{",
                    f"{ind}\t\tOFFSET {e[0]:.6f} {e[1]:.6f} {e[2]:.6f}",
                    f"{ind}\t}}",
                ]
            )
        lines.append(f"{ind}}}")

    emit(parents.index(-1), 0)
    t = motion.root_positions.shape[0]
    rot = motion.local_rotations[:, order].reshape(-1, 3, 3)
    euler = Rotation.from_matrix(rot).as_euler("ZXY", degrees=True).reshape(t, len(order) * 3)
    euler = np.degrees(np.unwrap(np.radians(euler), axis=0))
    values = np.concatenate([motion.root_positions * s, euler], axis=1)
    lines += ["MOTION", f"Frames: {t}", f"Frame Time: {motion.frame_time_s:.9f}"]
    lines += [" ".join(f"{v:.4f}" for v in row) for row in values.tolist()]
    return "\n".join(lines) + "\n"


def _carried(k: int, children: list[list[int]]) -> int:
    """The Kinect joint a branch joint ``k`` carries (its first Kinect descendant)."""
    while k >= N_JOINTS and children[k]:
        k = children[k][0]
    return k


def person_series(recording: Recording, person: int | None = None) -> tuple[int, JointSeries]:
    """The fused series of ``person`` (a tracking id), or of the person seen in most frames."""
    tracks = fused_stream(recording).tracks()
    if not tracks:
        raise ExportConfigError("bvh: the fused recording holds no person")
    if person is None:
        person = max(tracks, key=lambda k: (tracks[k].timestamp_ns.shape[0], -k))
    if person not in tracks:
        raise ExportConfigError(
            f"bvh: no person {person} in the recording; persons are {sorted(tracks)}"
        )
    return person, tracks[person]


def write_bvh(
    recording: Recording,
    path: str | Path,
    *,
    person: int | None = None,
    unit: Unit = "cm",
    hierarchy: Hierarchy = "branches",
) -> tuple[int, BvhMotion]:
    """Write ``person`` of a fused recording as BVH over the whole session; returns the person
    id and the motion. Bone lengths come from the recording's metadata where a fusion stored
    them (:func:`metadata_bone_lengths`), else from the recording itself."""
    pid, series = person_series(recording, person)
    motion = bvh_motion(
        series,
        session_ns=fused_stream(recording).timestamp_ns,
        bone_lengths=metadata_bone_lengths(recording.meta, pid),
        hierarchy=hierarchy,
    )
    Path(path).write_text(format_bvh(motion, unit=unit), encoding="ascii")
    return pid, motion
