"""A.R.T. DTrack2/DTRACK3 ASCII output: one :class:`~tracking.export.pose.PoseFrame` in, one
datagram out (a pure function; :mod:`tracking.export.dtrack_sink` sends it).

Every datagram holds the same lines, CR LF terminated (grammar: shared/reference/protocols.md,
section 1)::

    fr <frame number>
    ts <seconds since 00:00 UTC, 6 decimals>
    ts2 <Unix seconds> <microseconds> <latency in microseconds>
    6dcal <persons x ids per person>
    6d <n> [id qu][x y z eta theta phi][b0 ... b8] ...
    6dj <persons> <persons> [human joints][id qu][x y z eta theta phi][b0 ... b8] ...   (optional)

Body ``id`` is ``slot * joint_map.n_ids + joint id``; every calibrated id of the joint map is
listed in ``6d`` in id order, so ``n`` equals ``6dcal`` when the ids have no gaps. Positions
are millimetres with 3 decimals, the Euler angles ``R = Rx(eta) Ry(theta) Rz(phi)`` in degrees
with 4, the rotation matrix column-wise with 6, the quality with 3. A joint that is not
tracked is sent as ``[id -1.000][0 0 0 0 0 0][0 0 0 0 0 0 0 0 0]``; a slot without a person
lists all its joints so, and its ``6dj`` human has no joints (``[slot 0]``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from tracking.conventions import NS_PER_S, NS_PER_US
from tracking.errors import ValidationError
from tracking.export.errors import ExportConfigError, ExportError
from tracking.export.joint_map import JointMap
from tracking.export.pose import MAX_RANGE_M, PersonPose, PoseFrame
from tracking.export.rotations import euler_xyz_deg

#: Largest datagram sent: ART's VRPN driver reads 20,000 bytes (protocols.md 1.2).
MAX_DATAGRAM_BYTES = 20_000
EOL = "\r\n"

_TAIL = "%.3f][%.3f %.3f %.3f %.4f %.4f %.4f][%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f]"
_UNTRACKED_TAIL = "-1.000][0 0 0 0 0 0][0 0 0 0 0 0 0 0 0]"
#: Longest joint block (without its id) this formatter can write.
_WORST_TAIL = len(_TAIL % ((1.0,) + (-MAX_RANGE_M * 1000,) * 3 + (-180.0,) * 3 + (-1.0,) * 9))


@dataclass(frozen=True)
class DTrackLayout:
    """What the receiver is configured for: ``joint_map`` ids per person, ``n_slots`` persons,
    and whether to send the ``6dj`` line. Refuses layouts whose datagram could exceed
    :data:`MAX_DATAGRAM_BYTES`."""

    joint_map: JointMap
    n_slots: int = 1
    with_6dj: bool = False

    def __post_init__(self) -> None:
        worst = self.worst_case_bytes()
        if worst > MAX_DATAGRAM_BYTES:
            raise ExportConfigError(
                f"{self.n_slots} persons x {len(self.joint_map.ids)} joints"
                f"{' with 6dj' if self.with_6dj else ''} can make datagrams of {worst} bytes; "
                f"the limit is {MAX_DATAGRAM_BYTES}: send fewer persons or joints, or no 6dj"
            )

    @property
    def n_cal(self) -> int:
        return self.n_slots * self.joint_map.n_ids

    def worst_case_bytes(self) -> int:
        ids = len(self.joint_map.ids) * self.n_slots
        id_len = len(str(self.n_cal)) + 3  # "[", id, " " and the block separator
        header = 120  # fr, ts, ts2 (10-digit fields) and 6dcal/6d/6dj headers
        per_human = 2 * len(str(self.n_slots)) + 6
        body = ids * (_WORST_TAIL + id_len)
        total = header + body
        if self.with_6dj:
            total += body + self.n_slots * per_human
        return total


#: Decimal scale of each of the 16 values of a tracked joint block (quality, position mm,
#: Euler angles, matrix).
_SCALE = np.array([1e3] + [1e3] * 3 + [1e4] * 3 + [1e6] * 9)


@functools.lru_cache(maxsize=256)
def _template(ids: tuple[int, ...], tracked: tuple[bool, ...], sep: str) -> str:
    """The ``%`` template of a slot's joint blocks, ids written in, for one tracked mask."""
    return sep.join(
        f"[{i} {_TAIL}" if t else f"[{i} {_UNTRACKED_TAIL}"
        for i, t in zip(ids, tracked, strict=True)
    )


_Values = tuple[tuple[bool, ...], tuple[float, ...]]


def _values(person: PersonPose) -> _Values:
    """Which joints are tracked, and their 16 values each (block order), rounded as printed.

    The ``%`` formatting of these 16 floats per joint takes about half of a frame's time.
    Writing the digits with numpy instead (digit columns by integer division, or one ``%x``
    of a binary-coded decimal per value) gives the same bytes, but its two to three dozen
    calls on arrays of a few hundred values cost about what the formatting they replace does."""
    n = person.quality.shape[0]
    rot = person.rotations
    values = np.empty((n, 16))
    values[:, 0] = person.quality
    values[:, 1:4] = person.positions_m
    values[:, 1:4] *= 1000.0
    values[:, 4:7] = euler_xyz_deg(rot)
    values[:, 7:16] = rot.transpose(0, 2, 1).reshape(n, 9)
    # Round as printed, so that tiny negatives print as 0 rather than -0.
    values *= _SCALE
    np.rint(values, out=values)
    values /= _SCALE
    values += 0.0
    tracked = values[:, 0] >= 0.0
    return tuple(tracked.tolist()), tuple(values[tracked].ravel().tolist())


def _blocks(values: _Values | None, ids: tuple[int, ...], sep: str) -> str:
    """The joint blocks of one slot, joined by ``sep``."""
    if values is None:
        return _template(ids, (False,) * len(ids), sep)
    return _template(ids, values[0], sep) % values[1]


def format_dtrack(pose: PoseFrame, layout: DTrackLayout, *, latency_us: int = 0) -> bytes:
    """The DTrack datagram of ``pose`` (ASCII bytes, CR LF lines; see the module doc)."""
    if pose.timestamp_ns < 0:
        raise ValidationError(f"timestamp_ns: DTrack needs Unix time >= 0, got {pose.timestamp_ns}")
    jm = layout.joint_map
    ids = jm.ids
    n = len(ids)
    sec, rest = divmod(pose.timestamp_ns, NS_PER_S)
    usec = rest // NS_PER_US
    lines = [
        f"fr {pose.frame_number & 0xFFFFFFFF}",
        f"ts {sec % 86_400}.{usec:06d}",
        f"ts2 {sec} {usec} {max(int(latency_us), 0)}",
        f"6dcal {layout.n_cal}",
    ]
    blocks_6d: list[str] = []
    humans: list[str] = []
    for slot in range(layout.n_slots):
        person = pose.person_in(slot)
        values = None if person is None else _values(person)  # once for 6d and 6dj
        base = slot * jm.n_ids
        blocks_6d.append(_blocks(values, tuple(base + i for i in ids), " "))
        if layout.with_6dj:
            if values is None:
                humans.append(f"[{slot} 0]")
            else:
                humans.append(f"[{slot} {n}]" + _blocks(values, ids, ""))
    lines.append(f"6d {n * layout.n_slots} " + " ".join(blocks_6d))
    if layout.with_6dj:
        lines.append(f"6dj {layout.n_slots} {layout.n_slots} " + " ".join(humans))
    data = (EOL.join(lines) + EOL).encode("ascii")
    if len(data) > MAX_DATAGRAM_BYTES:
        raise ExportError(f"DTrack datagram of {len(data)} bytes exceeds {MAX_DATAGRAM_BYTES}")
    return data
