from __future__ import annotations

import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rdflib import Graph

from tracking.body import Body, HandState, Joint, SensorFrame
from tracking.errors import ValidationError
from tracking.services import frame_from_json, frame_from_turtle, frame_to_json, frame_to_turtle
from tracking.services.json_repr import frame_arrays_from_json

BASE = "http://127.0.0.1:8101/"


def make_frame(seed: int, n_bodies: int = 2) -> SensorFrame:
    rng = np.random.default_rng(seed)
    bodies = []
    for k in range(n_bodies):
        pos = rng.uniform(-3, 3, size=(25, 3))
        states = rng.integers(0, 3, size=25)
        pos[states == 0] = np.nan
        quats = rng.normal(size=(25, 4))
        quats /= np.linalg.norm(quats, axis=1, keepdims=True)
        quats[[Joint.Head, Joint.FootLeft]] = np.nan
        bodies.append(
            Body(
                tracking_id=72057594037931648 + k,
                positions=pos,
                states=states,
                orientations=quats,
                hand_left=HandState.Open,
                hand_right=HandState.Lasso,
                confidence=rng.uniform(0, 1, 25).round(4),
            )
        )
    return SensorFrame(
        sensor_id="k1",
        frame_number=812 + seed,
        timestamp_ns=27_066_666_400 + seed,
        bodies=tuple(bodies),
        floor_plane=np.array([0.0, 0.99, 0.1, 1.2]) if seed % 2 else np.full(4, np.nan),
    )


def assert_same(a: SensorFrame, b: SensorFrame, exact: bool = True) -> None:
    assert (a.sensor_id, a.frame_number, a.timestamp_ns) == (
        b.sensor_id,
        b.frame_number,
        b.timestamp_ns,
    )
    same = np.testing.assert_array_equal if exact else _close
    same(a.floor_plane, b.floor_plane)
    assert [x.tracking_id for x in a.bodies] == [x.tracking_id for x in b.bodies]
    for x, y in zip(a.bodies, b.bodies, strict=True):
        same(x.positions, y.positions)
        same(x.orientations, y.orientations)
        np.testing.assert_array_equal(x.states, y.states)
        np.testing.assert_array_equal(x.confidence, y.confidence)
        assert (x.hand_left, x.hand_right) == (y.hand_left, y.hand_right)


def _close(a: np.ndarray, b: np.ndarray) -> None:
    np.testing.assert_allclose(a, b, rtol=1e-6, atol=0)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 3))
def test_json_and_turtle_carry_the_same_numbers(seed: int, n_bodies: int) -> None:
    frame = make_frame(seed, n_bodies)
    via_json = frame_from_json(json.loads(json.dumps(frame_to_json(frame))))
    via_turtle = frame_from_turtle(frame_to_turtle(frame, BASE))
    # Both carry the same numbers to the bit; both are the original to 7 significant digits.
    assert_same(via_json, via_turtle)
    assert_same(frame, via_json, exact=False)


def test_turtle_uses_arvida_terms() -> None:
    text = frame_to_turtle(make_frame(1, 1), BASE)
    g = Graph().parse(data=text, format="turtle")
    assert "spatial:SpatialRelationship" in text and "maths:Quaternion" in text
    assert "skel:Skeleton" in text and "vom:NanoSecond" in text
    # 25 joints, each a spatial relationship with a source coordinate system.
    q = """SELECT (COUNT(?j) AS ?n) WHERE { ?j a spatial:SpatialRelationship ;
           spatial:sourceCoordinateSystem ?cs }"""
    (row,) = g.query(q, initNs={"spatial": "http://vocab.arvida.de/2014/03/spatial/vocab#"})
    assert int(row[0]) == 25


def test_json_64_bit_ids_survive_as_integers_and_strings() -> None:
    data = frame_to_json(make_frame(3, 1))
    assert data["bodies"][0]["tracking_id"] == 72057594037931648
    data["bodies"][0]["tracking_id"] = data["bodies"][0]["tracking_id_str"]
    assert frame_from_json(data).bodies[0].tracking_id == 72057594037931648


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.pop("timestamp_ns"), "lacks the field 'timestamp_ns'"),
        (
            lambda d: d["bodies"][0].update(positions=[[0, 0, 0]] * 24),
            r"positions: expected a list of 25",
        ),
        (lambda d: d["bodies"][0].update(hand_left="Waving"), r"hand_left: expected one of"),
        (lambda d: d["bodies"][0]["states"].__setitem__(0, 7), "tracking states are 0, 1 or 2"),
        (lambda d: d.update(bodies=[d["bodies"][0]] * 2), "distinct"),
        (lambda d: d["bodies"][0].update(positions="nope"), "expected a list of 25"),
    ],
)
def test_bad_json_says_what_is_wrong(mutate, message: str) -> None:  # type: ignore[no-untyped-def]
    data = json.loads(json.dumps(frame_to_json(make_frame(5, 1))))
    mutate(data)
    with pytest.raises(ValidationError, match=message):
        frame_from_json(data)
    with pytest.raises(ValidationError, match="must be a JSON object"):
        frame_from_json([])  # type: ignore[arg-type]


def test_bad_turtle_says_what_is_wrong() -> None:
    with pytest.raises(ValidationError, match="not valid Turtle"):
        frame_from_turtle("this is { not turtle")
    with pytest.raises(ValidationError, match="expected one et:BodyFrame"):
        frame_from_turtle("@prefix a: <urn:x#> . a:b a:c a:d .")
    text = frame_to_turtle(make_frame(2, 1), BASE)
    broken = "\n".join(line for line in text.splitlines() if "et:jointIndex 7 " not in line)
    with pytest.raises(ValidationError):
        frame_from_turtle(broken)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.integers(0, 3))
def test_json_straight_to_arrays_reads_the_same_frame(seed: int, n_bodies: int) -> None:
    data = json.loads(json.dumps(frame_to_json(make_frame(seed, n_bodies))))
    arrays = frame_arrays_from_json(data)
    assert arrays.positions.shape == (n_bodies, 25, 3)
    assert arrays.states.dtype == np.uint8 and arrays.tracking_id.dtype == np.uint64
    assert_same(arrays.to_sensor_frame(), frame_from_json(data))


@pytest.mark.parametrize(
    ("mutate", "message"),
    [
        (lambda d: d.pop("timestamp_ns"), "lacks the field 'timestamp_ns'"),
        (
            lambda d: d["bodies"][0].update(positions=[[0, 0, 0]] * 24),
            r"positions: expected a list of 25",
        ),
        (
            lambda d: d["bodies"][0]["positions"].__setitem__(3, [0, 0]),
            r"positions: expected 25 rows of 3 numbers",
        ),
        (
            lambda d: d["bodies"][0]["orientations"].__setitem__(3, ["a", 0, 0, 1]),
            r"orientations: expected 25 rows of 4 numbers",
        ),
        (lambda d: d["bodies"][0].update(hand_left="Waving"), r"hand_left: expected one of"),
        (lambda d: d["bodies"][0]["states"].__setitem__(0, 7), "tracking states are 0, 1 or 2"),
        (lambda d: d["bodies"][0]["states"].__setitem__(0, 1.5), "tracking states are 0, 1 or 2"),
        (lambda d: d["bodies"][0]["confidence"].__setitem__(0, 2.0), r"lie in \[0, 1\]"),
        (lambda d: d.update(bodies=[d["bodies"][0]] * 2), "distinct"),
        (lambda d: d.update(bodies=[d["bodies"][0]] * 7), "at most 6"),
        (lambda d: d["bodies"][0].update(positions="nope"), "expected a list of 25"),
        (lambda d: d.update(frame_number="812"), "frame_number: expected an integer"),
        (lambda d: d.update(sensor_id=""), "sensor_id: expected a non-empty string"),
    ],
)
def test_bad_json_to_arrays_says_what_is_wrong(mutate, message: str) -> None:  # type: ignore[no-untyped-def]
    data = json.loads(json.dumps(frame_to_json(make_frame(5, 1))))
    mutate(data)
    with pytest.raises(ValidationError, match=message):
        frame_arrays_from_json(data)
    with pytest.raises(ValidationError, match="must be a JSON object"):
        frame_arrays_from_json([])
