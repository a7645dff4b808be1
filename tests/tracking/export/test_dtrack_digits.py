"""The vectorised DTrack number formatting writes exactly the bytes of the ``%`` formatting it
replaces (kept in the module as the fallback for values it cannot write), on random frames."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from tracking.body import Joint
from tracking.export import dtrack
from tracking.export.dtrack import MAX_DATAGRAM_BYTES, DTrackLayout, format_dtrack
from tracking.export.errors import ExportError
from tracking.export.joint_map import JointMap, default_joint_map
from tracking.export.pose import PersonPose, PoseFrame


def percent_format(pose: PoseFrame, layout: DTrackLayout, *, latency_us: int = 0) -> bytes:
    """The datagram as the ``%`` templates write it (the formatter before vectorising)."""
    jm = layout.joint_map
    sec, rest = divmod(pose.timestamp_ns, 10**9)
    usec = rest // 1000
    lines = [
        f"fr {pose.frame_number & 0xFFFFFFFF}",
        f"ts {sec % 86_400}.{usec:06d}",
        f"ts2 {sec} {usec} {max(int(latency_us), 0)}",
        f"6dcal {layout.n_cal}",
    ]
    blocks, humans = [], []
    for slot in range(layout.n_slots):
        person = pose.person_in(slot)
        values = None if person is None else dtrack._values(person)
        blocks.append(dtrack._blocks(values, tuple(slot * jm.n_ids + i for i in jm.ids), " "))
        if values is None:
            humans.append(f"[{slot} 0]")
        else:
            humans.append(f"[{slot} {len(jm.ids)}]" + dtrack._blocks(values, jm.ids, ""))
    lines.append(f"6d {len(jm.ids) * layout.n_slots} " + " ".join(blocks))
    if layout.with_6dj:
        lines.append(f"6dj {layout.n_slots} {layout.n_slots} " + " ".join(humans))
    return ("\r\n".join(lines) + "\r\n").encode("ascii")


def _finite(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


#: Values next to a rounding boundary of ``decimals`` (``x.xxx5`` and its neighbours), zero,
#: tiny negatives, and plain random ones.
def _near_boundaries(lo: float, hi: float, decimals: int) -> st.SearchStrategy[float]:
    step = 10.0**-decimals
    boundary = st.builds(
        lambda k, eps: (k + 0.5) * step + eps,
        st.integers(int(lo / step), int(hi / step) - 1),
        st.sampled_from([0.0, 1e-12, -1e-12, 5e-17, -5e-17]),
    )
    special = st.sampled_from([0.0, -0.0, -step / 3, step / 3, lo, hi])
    return st.one_of(_finite(lo, hi), boundary, special)


@st.composite
def persons(draw: st.DrawFn, n: int, slot: int, *, far: bool = False) -> PersonPose:
    span = 1.2e6 if far else 999.0  # metres; 1.2e6 m makes some values take the "%" path
    positions = np.array(
        draw(st.lists(_near_boundaries(-span, span, 6), min_size=3 * n, max_size=3 * n))
    ).reshape(n, 3)
    matrix = np.array(
        draw(st.lists(_near_boundaries(-1.0, 1.0, 6), min_size=9 * n, max_size=9 * n))
    ).reshape(n, 3, 3)
    quality = np.array(
        draw(
            st.lists(
                st.one_of(
                    _near_boundaries(0.0, 1.0, 3),
                    st.sampled_from([-1.0, -0.0004, -0.0005, -0.0006, 0.0005]),
                ),
                min_size=n,
                max_size=n,
            )
        )
    )
    if draw(st.booleans()):  # an untracked joint may carry anything, NaN included
        lost = draw(st.integers(0, n - 1))
        quality[lost] = -1.0
        positions[lost] = np.nan
    return PersonPose(
        person_id=slot + 1,
        slot=slot,
        positions_m=positions,
        rotations=matrix,
        quaternions=np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)),
        quality=quality,
    )


@st.composite
def frames(draw: st.DrawFn, *, far: bool = False) -> tuple[PoseFrame, DTrackLayout]:
    if draw(st.booleans()):
        jm = default_joint_map()
    else:  # ids with gaps and several digits
        ids = draw(st.lists(st.integers(0, 150), min_size=1, max_size=6, unique=True))
        jm = JointMap(tuple(Joint(k) for k in range(len(ids))), tuple(ids))
    n_slots = draw(st.integers(1, 2))
    filled = [s for s in range(n_slots) if draw(st.booleans())]
    people = tuple(draw(persons(len(jm.ids), s, far=far)) for s in filled)
    pose = PoseFrame(
        draw(st.integers(0, 2**33)), draw(st.integers(0, 4 * 10**18)), jm, n_slots, people
    )
    return pose, DTrackLayout(jm, n_slots=n_slots, with_6dj=draw(st.booleans()))


def _same_bytes(pose: PoseFrame, layout: DTrackLayout, latency_us: int = 0) -> None:
    expected = percent_format(pose, layout, latency_us=latency_us)
    if len(expected) > MAX_DATAGRAM_BYTES:
        with pytest.raises(ExportError, match="exceeds"):
            format_dtrack(pose, layout, latency_us=latency_us)
    else:
        assert format_dtrack(pose, layout, latency_us=latency_us) == expected


@settings(max_examples=300)
@given(frames(), st.integers(-5, 10**6))
def test_vectorised_formatting_equals_percent_formatting(
    frame: tuple[PoseFrame, DTrackLayout], latency_us: int
) -> None:
    _same_bytes(frame[0], frame[1], latency_us)


@settings(max_examples=100)
@given(frames(far=True))
def test_values_beyond_the_digit_columns_take_the_percent_path_and_agree(
    frame: tuple[PoseFrame, DTrackLayout],
) -> None:
    _same_bytes(frame[0], frame[1])


def test_in_range_values_are_written_by_the_vectorised_path() -> None:
    n = 3
    person = PersonPose(
        1, 0, np.full((n, 3), -998.9999996), np.full((n, 3, 3), -0.9999996),
        np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), np.array([1.0, 0.0, -1.0]),
    )  # fmt: skip
    assert dtrack._digit_codes(dtrack._scaled(person)) is not None
    far = PersonPose(1, 0, np.full((n, 3), 1000.0), person.rotations, person.quaternions,
                     person.quality)  # fmt: skip
    assert dtrack._digit_codes(dtrack._scaled(far)) is None
    lost = PersonPose(1, 0, np.full((n, 3), np.nan), person.rotations, person.quaternions,
                      person.quality)  # fmt: skip
    assert dtrack._digit_codes(dtrack._scaled(lost)) is None


@pytest.mark.parametrize("j", range(11))
def test_digit_factors_never_round_an_exact_multiple_down(j: int) -> None:
    """floor(k * fl(10**-j)) equals k // 10**j for every k < 10**9 when fl(10**-j) is at or
    above 10**-j, or below by less than 2**-54 relative (then m * fl(10**-j), m an integer,
    still rounds to m); the rounding of the other products stays far from the next integer."""
    factor = dtrack._inverse_power(j)
    rel = Fraction(factor) * 10**j - 1
    assert rel >= 0 or -rel < Fraction(1, 2**54)
    for m in [1, 2, 3, 7, 2**20, 2**29, 999_999, 10 ** max(9 - j, 0) - 1]:
        k = m * 10**j
        if k < 10**9:
            assert np.floor(np.float64(k) * factor) == m
            assert np.floor(np.float64(k - 1) * factor) == m - 1


def test_many_three_decimal_positions() -> None:
    """Every multiple of 0.001 mm in [-3, 3] mm and a prime stride over [-999 m, 999 m]."""
    k = np.arange(-999 * 10**6, 999 * 10**6 + 1, 104_729_9, dtype=np.float64)
    k = np.concatenate([k, np.arange(-3_000, 3_001, dtype=np.float64)])
    n = len(k) // 3
    pos = (k[: 3 * n] / 1e6).reshape(n, 3)  # metres; printed with 3 decimals in mm
    person = PersonPose(1, 0, pos, np.tile(np.eye(3), (n, 1, 1)),
                        np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)), np.ones(n))  # fmt: skip
    ids = tuple(range(n))
    values = dtrack._values(person)
    codes = dtrack._digit_codes(dtrack._scaled(person))
    assert codes is not None
    assert dtrack._digit_blocks(codes, ids, " ") == dtrack._blocks(values, ids, " ").encode()
