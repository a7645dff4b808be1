"""The VRPN tracker server on loopback: golden messages, TCP and connect-back clients."""

from __future__ import annotations

import socket
import threading
from collections.abc import Iterator

import numpy as np
import pytest

from tests.tracking.export.synthetic import fused_frames
from tests.tracking.export.vrpn_client import COOKIE, Client
from tests.waiting import PATIENCE_S, REQUEST_S
from tracking.body import TrackingState
from tracking.export.errors import ExportConfigError, ExportError, VrpnProtocolError
from tracking.export.exporters import VrpnExporter
from tracking.export.joint_map import default_joint_map
from tracking.export.pose import Poser
from tracking.export.room import RoomFrame
from tracking.export.vrpn import protocol as p
from tracking.export.vrpn.server import VrpnTrackerServer

GOLDEN_POS_QUAT = bytes.fromhex(
    "000000586553f1000003d09000000000000000000000000000000003000000033fb999999999999a"
    "3ff0000000000000bfe0000000000000000000000000000000000000000000003fe3333333333333"
    "3fe999999999999a"
)
GOLDEN_TYPE_DESCRIPTION = bytes.fromhex(
    "00000032000000010000000200000000fffffffe00000000000000167672706e5f547261636b65722050"
    "6f735f5175617400000000000000"
)


def test_golden_messages() -> None:
    assert p.cookie() == COOKIE and len(COOKIE) == 24
    payload = p.pos_quat_payload(3, (0.1, 1.0, -0.5), (0.0, 0.0, 0.6, 0.8))
    assert p.encode_message(0, 0, payload, sec=1_700_000_000, usec=250_000) == GOLDEN_POS_QUAT
    assert p.description(p.TYPE_DESCRIPTION, 0, p.POS_QUAT, sec=1, usec=2) == (
        GOLDEN_TYPE_DESCRIPTION
    )
    msgs = p.MessageReader().feed(GOLDEN_POS_QUAT[:50])
    assert msgs == []
    reader = p.MessageReader()
    (msg,) = reader.feed(GOLDEN_TYPE_DESCRIPTION + GOLDEN_POS_QUAT[:30])
    assert p.decode_description(msg.payload) == p.POS_QUAT
    (msg,) = reader.feed(GOLDEN_POS_QUAT[30:])
    assert p.decode_pos_quat(msg.payload) == (3, (0.1, 1.0, -0.5), (0.0, 0.0, 0.6, 0.8))


def test_cookie_check() -> None:
    p.check_cookie(b"vrpn: ver. 07.35  0".ljust(24, b"\0"))  # minor versions may differ
    with pytest.raises(VrpnProtocolError, match="not a VRPN peer"):
        p.check_cookie(b"vrpn: ver. 08.00  0".ljust(24, b"\0"))
    with pytest.raises(VrpnProtocolError, match="log mode"):
        p.check_cookie(b"vrpn: ver. 07.38  x".ljust(24, b"\0"))


@pytest.fixture
def server() -> Iterator[VrpnTrackerServer]:
    with VrpnTrackerServer(host="127.0.0.1", port=0) as srv:
        yield srv


def _check_session(client: Client, server: VrpnTrackerServer) -> None:
    assert client.handshake() == COOKIE
    while len(client.types) < 3 or not client.senders:
        client.read_message()
    assert client.senders == {0: "Tracker0"}
    assert set(client.types.values()) == {p.POS_QUAT, p.PING, p.PONG}
    client.ping()
    pong = client.read_until(p.PONG)
    assert pong[1] == 0 and pong[4] == b""
    assert server.wait_for_clients(1, timeout=PATIENCE_S)
    room = RoomFrame(up="z")
    jm = default_joint_map()
    exporter = VrpnExporter(server, Poser(joint_map=jm, room=room))
    frame = fused_frames(4)[3]
    exporter.publish(frame)
    body = frame.bodies[0]
    tracked = [
        bid
        for bid, j in zip(jm.ids, jm.joints, strict=True)
        if body.states[j] != TrackingState.NotTracked
    ]
    got = {}
    for _ in tracked:
        _, sender, sec, usec, payload = client.read_until(p.POS_QUAT)
        assert sender == 0
        assert sec * 10**9 + usec * 1000 == frame.timestamp_ns // 1000 * 1000
        sensor, pos, quat = client.pos_quat(payload)
        got[sensor] = (pos, quat)
    assert sorted(got) == tracked  # KneeLeft (13) is NotTracked in frame 3: no report
    for bid, joint in zip(jm.ids, jm.joints, strict=True):
        if bid in got:
            np.testing.assert_allclose(got[bid][0], room.points(body.positions[joint]), atol=1e-6)
            assert np.linalg.norm(got[bid][1]) == pytest.approx(1.0)


def test_direct_tcp_client(server: VrpnTrackerServer) -> None:
    with socket.create_connection(("127.0.0.1", server.port)) as sock:
        _check_session(Client(sock), server)
    assert server.pings == 1


def test_udp_request_with_connect_back(server: VrpnTrackerServer) -> None:
    listener = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    listener.bind(("127.0.0.1", 0))
    listener.listen(1)
    listener.settimeout(REQUEST_S)
    with listener, socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as lob:
        lob.sendto(f"127.0.0.1 {listener.getsockname()[1]}\0".encode(), ("127.0.0.1", server.port))
        conn, _ = listener.accept()
        with conn:
            _check_session(Client(conn), server)


def test_bad_peer_is_dropped_and_malformed_request_ignored(server: VrpnTrackerServer) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as lob:
        lob.sendto(b"127.0.0.1 80\0", ("127.0.0.1", server.port))  # port < 1024: ignored
    with socket.create_connection(("127.0.0.1", server.port)) as sock:
        sock.settimeout(REQUEST_S)
        sock.sendall(b"HTTP/1.0 GET /\r\n\r\n".ljust(24, b" "))
        data = b""
        while chunk := sock.recv(4096):
            data += chunk
        assert data == COOKIE  # the server sent its cookie, then closed the connection
    assert server.n_clients == 0


def test_port_in_use_and_bad_settings() -> None:
    with VrpnTrackerServer(host="127.0.0.1", port=0) as first:
        with pytest.raises(ExportError, match=f"VRPN port {first.port} .* is in use"):
            VrpnTrackerServer(host="127.0.0.1", port=first.port).start()
    with pytest.raises(ExportConfigError, match="device"):
        VrpnTrackerServer(device="Tracker0@host")
    with pytest.raises(ExportConfigError, match=r"port must be in 0\.\.65535"):
        VrpnTrackerServer(port=70000)


def test_close_sends_every_queued_report_first() -> None:
    """Reports queued just before ``close()`` reach the client before the end of the stream."""
    frames, per_frame = 300, 20
    with VrpnTrackerServer(host="127.0.0.1", port=0) as srv:
        sock = socket.create_connection(("127.0.0.1", srv.port))
        client = Client(sock)
        client.handshake()
        assert srv.wait_for_clients(1, timeout=PATIENCE_S)
        received: list[int] = []
        done = threading.Event()

        def read_to_the_end() -> None:
            try:
                while True:
                    msg = client.read_message()
                    if msg[0] >= 0 and client.types.get(msg[0]) == p.POS_QUAT:
                        received.append(client.pos_quat(msg[4])[0])
            except ConnectionError:
                pass  # the server's orderly end of stream
            finally:
                done.set()

        reader = threading.Thread(target=read_to_the_end, daemon=True)
        reader.start()
        for k in range(frames):
            reports = [(s, (0.001 * k, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0)) for s in range(per_frame)]
            srv.send_reports(1_700_000_000_000_000_000 + k * 33_333_333, reports)
        # At once: much of the ~0.5 MB is still queued here. The flush waits for a client that
        # reads, however slowly a loaded machine lets it (the default gives up after 5 s).
        srv.close(flush_timeout_s=120.0)
        assert done.wait(120.0)
        sock.close()
    assert len(received) == frames * per_frame
    assert received[-per_frame:] == list(range(per_frame))
