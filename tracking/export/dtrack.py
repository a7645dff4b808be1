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
import numpy.typing as npt

from tracking.conventions import NS_PER_S, NS_PER_US
from tracking.errors import ValidationError
from tracking.export.errors import ExportConfigError, ExportError
from tracking.export.joint_map import JointMap
from tracking.export.pose import MAX_RANGE_M, PersonPose, PoseFrame
from tracking.export.rotations import euler_xyz_deg

FloatArray = npt.NDArray[np.float64]

#: Largest datagram sent: ART's VRPN driver reads 20,000 bytes (protocols.md 1.2).
MAX_DATAGRAM_BYTES = 20_000
EOL = "\r\n"
_EOL = EOL.encode("ascii")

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
#: Decimals of each of the 16 values (the exponents of :data:`_SCALE`).
_DECIMALS = (3,) * 4 + (4,) * 3 + (6,) * 9
#: What precedes each of a joint's 16 values after its first (``[id `` comes before that).
_SEPARATORS = ("][",) + (" ",) * 5 + ("][",) + (" ",) * 8


@functools.lru_cache(maxsize=256)
def _template(ids: tuple[int, ...], tracked: tuple[bool, ...], sep: str) -> str:
    """The ``%`` template of a slot's joint blocks, ids written in, for one tracked mask."""
    return sep.join(
        f"[{i} {_TAIL}" if t else f"[{i} {_UNTRACKED_TAIL}"
        for i, t in zip(ids, tracked, strict=True)
    )


_Values = tuple[tuple[bool, ...], tuple[float, ...]]


def _scaled(person: PersonPose) -> FloatArray:
    """``(J, 16)``: each joint's 16 values in block order, times :data:`_SCALE` and rounded to
    integers (half to even), so that value ``v`` with ``d`` decimals prints as the digits of
    ``|k|`` with a point before the last ``d``. Quality ``< 0`` after rounding: not tracked."""
    n = person.quality.shape[0]
    rot = person.rotations
    values = np.empty((n, 16))
    values[:, 0] = person.quality
    np.multiply(person.positions_m, 1000.0, out=values[:, 1:4])
    euler_xyz_deg(rot, out=values[:, 4:7])
    values[:, 7:16].reshape(n, 3, 3)[...] = rot.transpose(0, 2, 1)  # a view: columns of R
    values *= _SCALE
    np.rint(values, out=values)
    return values


def _values(person: PersonPose) -> _Values:
    """Which joints are tracked, and their 16 values each (block order), rounded as printed:
    the input of the ``%`` formatter (:func:`_blocks`)."""
    values = _scaled(person)
    values /= _SCALE
    values += 0.0  # tiny negatives print as 0 rather than -0
    tracked = values[:, 0] >= 0.0
    return tuple(tracked.tolist()), tuple(values[tracked].ravel().tolist())


def _blocks(values: _Values | None, ids: tuple[int, ...], sep: str) -> str:
    """The joint blocks of one slot, joined by ``sep``, by ``%`` formatting (the reference the
    vectorised :func:`_digit_codes` path is tested against, and its fallback)."""
    if values is None:
        return _template(ids, (False,) * len(ids), sep)
    return _template(ids, values[0], sep) % values[1]


# The vectorised formatter. Each of a slot's J x 16 values gets a fixed-width field of bytes:
# its separator, its sign (or NUL), then its digits and point right-aligned in _WIDTH bytes
# with NULs on the left. One bytes.translate of the whole buffer deletes every NUL (and turns
# the sign's 1 into "-"), leaving exactly what "%.3f" etc. would have written.
#
# Digit j of k is floor(|k| / 10**j) - 10 * floor(|k| / 10**(j + 1)), the second term being
# the column to the left. The point's column repeats the units' divisor, so that the first
# decimal sees the units to its left, and subtracts its left neighbour once instead of ten
# times, so that its own "digit" is 0. Each floor(|k| / 10**j) is computed in float64 as
# floor(|k| * fl(10**-j)): exact for |k| < 10**9, because each fl(10**-j) used is above
# 10**-j or below it by less than 2**-54 relative (an exact multiple never rounds down), and
# the rounding error stays far below the 10**-j a non-multiple keeps from the next integer.
# Each value's first column (10**9) is a guard: not 0 for |k| >= 10**9 or NaN, which then go
# through the "%" path; it becomes the sign. All arithmetic runs on flat float64 arrays.

#: Bytes for a value's digits and point (9 digits: up to 999999.999 mm).
_WIDTH = 10
#: Deletes the NULs of the field buffer and writes its sign bytes (1) as "-".
_SIGN_TABLE = bytes.maketrans(b"\1", b"-")
#: Larger than any character code: marks what is shown.
_SHOWN = 1000.0


def _inverse_power(j: int) -> float:
    return 1.0 / 10.0**j


@dataclass(frozen=True, eq=False)
class _DigitTables:
    """Flat tables over joint, value and column (the guard, then the ``_WIDTH`` columns of the
    number), ``(J * 16 * (_WIDTH + 1),)``: ``inverse``, the factor ``fl(10**-j)`` of the digit
    there; ``left``, the factor of the left neighbour (-10; -1 at the point, 0 at the guard);
    ``code``, the character code added to the digit (48, ``"0"``; 46, ``"."``; 0 at the guard);
    ``lead`` and ``always``: a column shows ``min(floor * lead + always, digit + code)``, so a
    leading zero (floor 0) of a column that may be blank (``lead`` 1000) is NUL, and a column
    always shown (``always`` 1000: the decimals, the point, the units digit; only the units
    digit for the bare ``0`` of an untracked joint) always shows its digit."""

    inverse: FloatArray
    left: FloatArray
    code: FloatArray
    lead: FloatArray
    always: FloatArray


def _layout_of(tracked: bool, c: int) -> tuple[bool, int]:
    """Whether value ``c`` of a joint has a point, and its decimals: an untracked joint sends
    ``-1.000`` for its quality and a bare ``0`` for the 15 others."""
    point = tracked or c == 0
    return point, (_DECIMALS[c] if point else 0)


@functools.lru_cache(maxsize=256)
def _digit_tables(tracked: bytes) -> _DigitTables:
    shape = (len(tracked), 16, _WIDTH + 1)
    inverse = np.zeros(shape)
    left = np.full(shape, -10.0)
    code = np.full(shape, 48.0)
    lead = np.full(shape, _SHOWN)
    always = np.zeros(shape)
    for k in range(len(tracked)):
        for c in range(16):
            point, d = _layout_of(bool(tracked[k]), c)
            for col in range(_WIDTH + 1):
                r = _WIDTH - col  # position from the right; r == _WIDTH is the guard
                # The point (r == d) repeats the units' divisor 10**d.
                inverse[k, c, col] = _inverse_power(r - 1 if point and r > d else r)
                if (r <= d + 1) if point else r == 0:
                    lead[k, c, col] = 0.0
                    always[k, c, col] = _SHOWN
            if point:
                left[k, c, -1 - d] = -1.0
                code[k, c, -1 - d] = 46.0
    for table in (left, code, lead):
        table[..., 0] = 0.0
    return _DigitTables(*(t.reshape(-1) for t in (inverse, left, code, lead, always)))


@functools.lru_cache(maxsize=256)
def _prefixes(ids: tuple[int, ...], sep: str) -> tuple[npt.NDArray[np.uint8], int]:
    """The field buffer of a slot's joint blocks without their numbers
    (``(J, 16, width + 1 + _WIDTH)`` bytes: each value's separator left-aligned, NUL
    elsewhere) and the separators' width ``width``."""
    texts = [[(f"[{i} " if k == 0 else f"]{sep}[{i} "), *_SEPARATORS] for k, i in enumerate(ids)]
    width = max(len(t) for row in texts for t in row)
    out = np.zeros((len(ids), 16, width + 1 + _WIDTH), dtype=np.uint8)
    for k, row in enumerate(texts):
        for c, text in enumerate(row):
            out[k, c, : len(text)] = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
    return out, width


_Codes = tuple[FloatArray, npt.NDArray[np.bool_]]


def _digit_codes(scaled: FloatArray) -> _Codes | None:
    """A slot's numbers from :func:`_scaled` values, as character codes: ``(J, 16, 1 +
    _WIDTH)``, the guard (0) then digits and point (0 for none), and the negative values
    ``(J, 16)``. ``None`` when a tracked value is too large or not finite for this path."""
    tracked = scaled[:, 0] >= 0.0
    tables = _digit_tables(tracked.tobytes())
    if np.count_nonzero(tracked) < tracked.shape[0]:
        scaled = np.where(tracked[:, None], scaled, 0.0)
        scaled[~tracked, 0] = -1000.0
    floors = np.repeat(np.abs(scaled).reshape(-1), _WIDTH + 1)
    floors *= tables.inverse
    np.floor(floors, out=floors)
    if np.count_nonzero(floors[:: _WIDTH + 1]):
        return None
    codes = np.empty_like(floors)
    codes[0] = 0.0
    np.multiply(floors[:-1], tables.left[1:], out=codes[1:])
    codes += floors
    codes += tables.code
    floors *= tables.lead
    floors += tables.always
    np.minimum(floors, codes, out=codes)
    return codes.reshape(*scaled.shape, _WIDTH + 1), scaled < 0.0


def _digit_blocks(codes: _Codes, ids: tuple[int, ...], sep: str) -> bytes:
    """The joint blocks of one slot from :func:`_digit_codes`, joined by ``sep``."""
    prefixes, width = _prefixes(ids, sep)
    buf = prefixes.copy()
    buf[..., width:] = codes[0]
    buf[..., width] = codes[1]
    return buf.tobytes().translate(_SIGN_TABLE, b"\0") + b"]"


@functools.lru_cache(maxsize=64)
def _slot_ids(ids: tuple[int, ...], base: int) -> tuple[int, ...]:
    return tuple(base + i for i in ids)


def _slot_blocks(person: PersonPose | None, layout: DTrackLayout, slot: int) -> tuple[bytes, bytes]:
    """One slot's ``6d`` blocks and (with ``layout.with_6dj``) its ``6dj`` human."""
    jm = layout.joint_map
    ids = jm.ids
    ids_6d = _slot_ids(ids, slot * jm.n_ids)
    if person is None:
        empty = _blocks(None, ids_6d, " ").encode("ascii")
        return empty, f"[{slot} 0]".encode("ascii")
    scaled = _scaled(person)
    codes = _digit_codes(scaled)  # once for 6d and 6dj
    human = f"[{slot} {len(ids)}]".encode("ascii")
    if codes is not None:
        blocks_6d = _digit_blocks(codes, ids_6d, " ")
        if layout.with_6dj:
            human += _digit_blocks(codes, ids, "")
        return blocks_6d, human
    values = _values(person)
    blocks_6d = _blocks(values, ids_6d, " ").encode("ascii")
    if layout.with_6dj:
        human += _blocks(values, ids, "").encode("ascii")
    return blocks_6d, human


def format_dtrack(pose: PoseFrame, layout: DTrackLayout, *, latency_us: int = 0) -> bytes:
    """The DTrack datagram of ``pose`` (ASCII bytes, CR LF lines; see the module doc)."""
    if pose.timestamp_ns < 0:
        raise ValidationError(f"timestamp_ns: DTrack needs Unix time >= 0, got {pose.timestamp_ns}")
    n = len(layout.joint_map.ids)
    sec, rest = divmod(pose.timestamp_ns, NS_PER_S)
    usec = rest // NS_PER_US
    head = (
        f"fr {pose.frame_number & 0xFFFFFFFF}{EOL}"
        f"ts {sec % 86_400}.{usec:06d}{EOL}"
        f"ts2 {sec} {usec} {max(int(latency_us), 0)}{EOL}"
        f"6dcal {layout.n_cal}{EOL}"
        f"6d {n * layout.n_slots} "
    ).encode("ascii")
    slots = [_slot_blocks(pose.person_in(s), layout, s) for s in range(layout.n_slots)]
    data = head + b" ".join(b for b, _ in slots) + _EOL
    if layout.with_6dj:
        data += f"6dj {layout.n_slots} {layout.n_slots} ".encode("ascii")
        data += b" ".join(h for _, h in slots) + _EOL
    if len(data) > MAX_DATAGRAM_BYTES:
        raise ExportError(f"DTrack datagram of {len(data)} bytes exceeds {MAX_DATAGRAM_BYTES}")
    return data
