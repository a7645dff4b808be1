"""A sensor frame as ARVIDA-style RDF (``text/turtle``), and back.

One document per frame::

    <base/frames/812> a et:BodyFrame ;
        et:sensor <base/> ; et:frameNumber 812 ;
        spatial:timestamp [ vom:quantityValue [ vom:numericalValue "27066666400"^^xsd:unsignedLong ;
                                               vom:unit vom:NanoSecond ] ] ;
        et:floorPlane [ maths:x a ; maths:y b ; maths:z c ; et:offset d ] ;
        skel:skeleton <base/bodies/72057594037931648> .
    <base/bodies/72057594037931648> a skel:Skeleton ; et:trackingId "..."^^xsd:unsignedLong ;
        et:handLeft "Open" ; et:handRight "Unknown" ; skel:skeletonRoot <.../joints/SpineBase> ;
        skel:skeletonJoint <.../joints/SpineBase>, ... .
    <.../joints/ElbowLeft> a skel:Joint, spatial:SpatialRelationship ;
        et:jointIndex 5 ; et:trackingState 2 ; et:confidence 1.0 ;
        spatial:sourceCoordinateSystem <base/coordinateSystems/camera> ;
        spatial:targetCoordinateSystem <.../joints/ElbowLeft#cs> ;
        spatial:translation [ a spatial:Translation3D ; vom:quantityKind vom:Length ;
            vom:quantityValue [ a maths:Vector3D ; maths:x .. ; maths:y .. ; maths:z .. ] ] ;
        spatial:rotation [ a spatial:Rotation3D ; vom:quantityKind vom:Angle ;
            vom:quantityValue [ a maths:Quaternion ; maths:x .. ; maths:y .. ; maths:w .. ] ] .

Translations in metres; a joint with no position or orientation simply lacks that triple.
The numbers are the same as the JSON representation's (:mod:`tracking.services.json_repr`).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from rdflib import RDF, XSD, BNode, Graph, Literal, URIRef
from rdflib.term import Node

from tracking.body import JOINT_NAMES, N_JOINTS, Body, HandState, Joint, SensorFrame
from tracking.errors import ValidationError
from tracking.services.json_repr import significant
from tracking.services.vocab import ET, MATHS, PREFIXES, SKEL, SPATIAL, VOM

#: Literals every frame repeats, made once (an rdflib term costs microseconds to make).
_INDEX = [Literal(j, datatype=XSD.integer) for j in range(max(N_JOINTS, 8))]
_STATE = {v: Literal(v, datatype=XSD.integer) for v in range(3)}


def _joint_nodes(base: str, tracking_id: int) -> list[tuple[URIRef, URIRef]]:
    """Each joint's node and coordinate system node of one body (kept for the next frames)."""
    key = (base, tracking_id)
    nodes = _JOINTS.get(key)
    if nodes is None:
        if len(_JOINTS) > 256:
            _JOINTS.clear()
        root = f"{base}bodies/{tracking_id}/joints/"
        nodes = [(URIRef(root + n), URIRef(f"{root}{n}#cs")) for n in JOINT_NAMES]
        _JOINTS[key] = nodes
    return nodes


_JOINTS: dict[tuple[str, int], list[tuple[URIRef, URIRef]]] = {}


class _Blanks:
    """Blank nodes named by frame and count: unique within a response that joins several
    frames' documents, and without a random UUID per node."""

    def __init__(self, frame_number: int) -> None:
        self.prefix = f"f{frame_number}b"
        self.count = 0

    def __call__(self) -> BNode:
        self.count += 1
        return BNode(f"{self.prefix}{self.count}")


def _vector(
    g: Graph, new: _Blanks, kind: URIRef, quantity: URIRef, values: dict[str, float]
) -> BNode:
    outer, inner = new(), new()
    g.add((outer, RDF.type, kind))
    g.add((outer, VOM.quantityKind, quantity))
    g.add((outer, VOM.quantityValue, inner))
    g.add((inner, RDF.type, MATHS.Vector3D if len(values) == 3 else MATHS.Quaternion))
    for axis, v in values.items():
        g.add((inner, MATHS[axis], Literal(float(v), datatype=XSD.double)))
    return outer


def frame_graph(frame: SensorFrame, base_url: str) -> Graph:
    """The RDF graph of one frame; ``base_url`` is the service's root (ending in ``/``)."""
    base = base_url if base_url.endswith("/") else base_url + "/"
    # The plain triple store: a frame is one small graph, written once and never queried, so
    # the default store's per-context indices only cost time (about half of the building).
    g = Graph(store="SimpleMemory")
    new = _Blanks(frame.frame_number)
    for prefix, ns in PREFIXES.items():
        g.bind(prefix, ns)
    node = URIRef(f"{base}frames/{frame.frame_number}")
    g.add((node, RDF.type, ET.BodyFrame))
    g.add((node, ET.sensor, URIRef(base)))
    g.add((node, ET.sensorId, Literal(frame.sensor_id)))
    g.add((node, ET.frameNumber, Literal(frame.frame_number, datatype=XSD.long)))
    stamp, value = new(), new()
    g.add((node, SPATIAL.timestamp, stamp))
    g.add((stamp, VOM.quantityValue, value))
    g.add((value, VOM.numericalValue, Literal(frame.timestamp_ns, datatype=XSD.long)))
    g.add((value, VOM.unit, VOM.NanoSecond))
    if not np.isnan(frame.floor_plane).any():
        plane = new()
        g.add((node, ET.floorPlane, plane))
        a, b, c, d = significant(frame.floor_plane).tolist()
        for pred, v in ((MATHS.x, a), (MATHS.y, b), (MATHS.z, c), (ET.offset, d)):
            g.add((plane, pred, Literal(v, datatype=XSD.double)))
    camera = URIRef(f"{base}coordinateSystems/camera")
    for index, body in enumerate(frame.bodies):
        skel = URIRef(f"{base}bodies/{body.tracking_id}")
        g.add((node, SKEL.skeleton, skel))
        g.add((skel, RDF.type, SKEL.Skeleton))
        g.add((skel, ET.bodyIndex, _INDEX[index]))
        g.add((skel, ET.trackingId, Literal(body.tracking_id, datatype=XSD.unsignedLong)))
        g.add((skel, ET.handLeft, Literal(body.hand_left.name)))
        g.add((skel, ET.handRight, Literal(body.hand_right.name)))
        conf = np.asarray(body.confidence)
        positions = significant(body.positions)
        orientations = significant(body.orientations)
        joints = _joint_nodes(base, body.tracking_id)
        states = body.states.tolist()
        for j in range(N_JOINTS):
            joint, joint_cs = joints[j]
            g.add((skel, SKEL.skeletonRoot if j == Joint.SpineBase else SKEL.skeletonJoint, joint))
            if j == Joint.SpineBase:
                g.add((skel, SKEL.skeletonJoint, joint))
            g.add((joint, RDF.type, SKEL.Joint))
            g.add((joint, RDF.type, SPATIAL.SpatialRelationship))
            g.add((joint, ET.jointIndex, _INDEX[j]))
            g.add((joint, ET.trackingState, _STATE[states[j]]))
            g.add((joint, ET.confidence, Literal(round(float(conf[j]), 4), datatype=XSD.double)))
            g.add((joint, SPATIAL.sourceCoordinateSystem, camera))
            g.add((joint, SPATIAL.targetCoordinateSystem, joint_cs))
            p = positions[j]
            if not np.isnan(p).any():
                xyz = dict(zip("xyz", p.tolist(), strict=True))
                g.add(
                    (
                        joint,
                        SPATIAL.translation,
                        _vector(g, new, SPATIAL.Translation3D, VOM.Length, xyz),
                    )
                )
            q = orientations[j]
            if not np.isnan(q).any():
                xyzw = dict(zip("xyzw", q.tolist(), strict=True))
                g.add(
                    (joint, SPATIAL.rotation, _vector(g, new, SPATIAL.Rotation3D, VOM.Angle, xyzw))
                )
    return g


def frame_to_turtle(frame: SensorFrame, base_url: str) -> str:
    """One frame as a Turtle document."""
    return frame_graph(frame, base_url).serialize(format="turtle")


def _one(g: Graph, s: Node, p: URIRef, what: str) -> Any:
    values = list(g.objects(s, p))
    if len(values) != 1:
        raise ValidationError(
            f"{what}: expected one {p.n3(g.namespace_manager)}, got {len(values)}"
        )
    return values[0]


def _number(g: Graph, s: Node, p: URIRef, what: str) -> Any:
    value = _one(g, s, p, what)
    if not isinstance(value, Literal):
        raise ValidationError(f"{what}: {p.n3(g.namespace_manager)} is not a literal")
    return value.toPython()


def _components(g: Graph, s: Node, p: URIRef, axes: str, what: str) -> list[float] | None:
    holders = list(g.objects(s, p))
    if not holders:
        return None
    inner = _one(g, holders[0], VOM.quantityValue, what)
    return [float(_number(g, inner, MATHS[a], f"{what}.{a}")) for a in axes]


def frame_from_turtle(text: str) -> SensorFrame:
    """Parse a frame document written by :func:`frame_to_turtle`."""
    g = Graph()
    try:
        g.parse(data=text, format="turtle")
    except Exception as exc:  # rdflib raises many unrelated types for bad syntax
        raise ValidationError(f"not valid Turtle ({type(exc).__name__}: {exc})") from None
    frames = list(g.subjects(RDF.type, ET.BodyFrame))
    if len(frames) != 1:
        raise ValidationError(f"expected one et:BodyFrame in the document, found {len(frames)}")
    node = frames[0]
    stamp = _one(g, node, SPATIAL.timestamp, "timestamp")
    value = _one(g, stamp, VOM.quantityValue, "timestamp")
    floor = np.full(4, np.nan)
    planes = list(g.objects(node, ET.floorPlane))
    if planes:
        floor = np.array(
            [
                float(_number(g, planes[0], p, "floor"))
                for p in (MATHS.x, MATHS.y, MATHS.z, ET.offset)
            ]
        )
    bodies = []
    skeletons = list(g.objects(node, SKEL.skeleton))
    order = {s: int(_number(g, s, ET.bodyIndex, f"body {s}")) for s in skeletons}
    for skel in sorted(skeletons, key=order.__getitem__):
        what = f"body {skel}"
        positions = np.full((N_JOINTS, 3), np.nan)
        orientations = np.full((N_JOINTS, 4), np.nan)
        states = np.zeros(N_JOINTS, dtype=np.uint8)
        confidence = np.zeros(N_JOINTS)
        seen = set()
        for joint in g.objects(skel, SKEL.skeletonJoint):
            j = int(_number(g, joint, ET.jointIndex, what))
            if not 0 <= j < N_JOINTS or j in seen:
                raise ValidationError(f"{what}: joint index {j} is out of range or repeated")
            seen.add(j)
            states[j] = int(_number(g, joint, ET.trackingState, what))
            confidence[j] = float(_number(g, joint, ET.confidence, what))
            p = _components(g, joint, SPATIAL.translation, "xyz", what)
            if p is not None:
                positions[j] = p
            q = _components(g, joint, SPATIAL.rotation, "xyzw", what)
            if q is not None:
                orientations[j] = q
        if len(seen) != N_JOINTS:
            raise ValidationError(f"{what}: has {len(seen)} joints, expected {N_JOINTS}")
        hands = []
        for pred in (ET.handLeft, ET.handRight):
            name = str(_one(g, skel, pred, what))
            if name not in HandState.__members__:
                raise ValidationError(f"{what}: unknown hand state {name!r}")
            hands.append(HandState[name])
        bodies.append(
            Body(
                tracking_id=int(_number(g, skel, ET.trackingId, what)),
                positions=positions,
                states=states,
                orientations=orientations,
                hand_left=hands[0],
                hand_right=hands[1],
                confidence=confidence,
            )
        )
    return SensorFrame(
        sensor_id=str(_one(g, node, ET.sensorId, "frame")),
        frame_number=int(_number(g, node, ET.frameNumber, "frame")),
        timestamp_ns=int(_number(g, value, VOM.numericalValue, "timestamp")),
        bodies=tuple(bodies),
        floor_plane=floor,
    )
