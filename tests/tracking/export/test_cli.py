"""The ``export`` commands end to end: real files, real sockets on loopback, clear errors."""

from __future__ import annotations

import json
import socket
from pathlib import Path

import pytest
import typer
from rich.text import Text
from typer.testing import CliRunner

from tests.tracking.export.dtrack_parser import parse_datagram
from tests.tracking.export.synthetic import fused_recording
from tests.waiting import REQUEST_S
from tracking.export.bench import bench_export
from tracking.export.cli import app
from tracking.recording import write_recording

runner = CliRunner()


@pytest.fixture
def fused(tmp_path: Path) -> Path:
    path = tmp_path / "fused.etrec"
    write_recording(path, fused_recording(6))
    return path


def test_dtrack_replays_a_fused_recording(fused: Path, tmp_path: Path) -> None:
    (tmp_path / "joints.toml").write_text("[joints]\nSpineBase = 0\nHead = 1\nHandRight = 2\n")
    (tmp_path / "station.toml").write_text('[room]\nup = "z"\norigin_m = [0.0, 0.0, 1.0]\n')
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as rx:
        rx.bind(("127.0.0.1", 0))
        rx.settimeout(REQUEST_S)
        args = ["dtrack", "--from", str(fused), "--to", f"127.0.0.1:{rx.getsockname()[1]}"]
        args += [
            "--joints",
            str(tmp_path / "joints.toml"),
            "--room",
            str(tmp_path / "station.toml"),
        ]
        result = runner.invoke(app, [*args, "--up", "y", "--6dj"])
        assert result.exit_code == 0, result.output
        assert "sent 6 frames" in result.output
        datagrams = [parse_datagram(rx.recvfrom(65536)[0]) for _ in range(6)]
    assert [d.fr for d in datagrams] == list(range(6))
    assert all(d.ncal == 3 and len(d.bodies) == 3 for d in datagrams)
    # --up y overrides the file: heights are the second coordinate (SpineBase at 1 m)
    assert datagrams[0].bodies[0].loc[1] == pytest.approx(1000.0, abs=0.01)
    assert datagrams[0].bodies[0].loc[2] == pytest.approx(-1000.0, abs=0.01)


def test_bvh_command(fused: Path, tmp_path: Path) -> None:
    out = tmp_path / "worker.bvh"
    result = runner.invoke(app, ["bvh", str(fused), "-o", str(out)])
    assert result.exit_code == 0, result.output
    assert "person 7, 6 frames" in result.output
    text = out.read_text()
    assert text.startswith("HIERARCHY\nROOT SpineBase\n") and "JOINT ClavicleLeft\n" in text
    kinect = tmp_path / "kinect.bvh"
    result = runner.invoke(app, ["bvh", str(fused), "-o", str(kinect), "--hierarchy", "kinect"])
    assert result.exit_code == 0, result.output
    assert text.count("JOINT ") == 30 and kinect.read_text().count("JOINT ") == 24
    result = runner.invoke(app, ["bvh", str(fused), "-o", str(kinect), "--hierarchy", "cmu"])
    assert result.exit_code == 2
    assert "--hierarchy: expected 'branches' or 'kinect', got 'cmu'" in result.output


@pytest.mark.parametrize(
    ("joints", "extra", "message"),
    [
        ("[joints]\nSpineBase = 0\nElbo = 1\n", [], "unknown joint 'Elbo'; Kinect v2 joints are:"),
        ("[joints]\nSpineBase = 0\nHead = 0\n", [], "ids [0] are used by more than one joint"),
        ("[joints]\nSpineBase = -1\n", [], "must be an integer >= 0"),
        ("joints = 3\n", [], "expected a table named 'joints'"),
        ("[joints\n", [], "not valid TOML"),
        (None, ["--up", "x"], "--up: expected 'z' or 'y'"),
        (None, ["--to", "255.255.255.255:5000"], "cannot send to 255.255.255.255:5000"),
        (None, ["--to", "localhost"], "--to: expected HOST:PORT"),
        (None, ["--rate", "0"], "--rate: expected 0.1 to 1000 Hz"),
        (None, ["--persons", "3", "--6dj"], "the limit is 20000"),
    ],
)
def test_dtrack_configuration_errors(
    fused: Path, tmp_path: Path, joints: str | None, extra: list[str], message: str
) -> None:
    args = ["dtrack", "--from", str(fused), "--to", "127.0.0.1:5000"]
    if joints is not None:
        (tmp_path / "j.toml").write_text(joints)
        args += ["--joints", str(tmp_path / "j.toml")]
    result = runner.invoke(app, [*args, *extra])
    assert result.exit_code == 2, result.output
    assert "error:" in result.output and message in " ".join(result.output.split())


def test_url_source_and_missing_file(tmp_path: Path) -> None:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        closed_port = s.getsockname()[1]
    url = f"http://127.0.0.1:{closed_port}/"
    result = runner.invoke(app, ["dtrack", "--from", url, "--to", "127.0.0.1:1"])
    assert result.exit_code == 2 and "cannot reach a tracking service" in result.output
    result = runner.invoke(app, ["dtrack", "--from", "tcp://x:1", "--to", "127.0.0.1:1"])
    assert result.exit_code == 2 and "only http:// and https://" in result.output
    result = runner.invoke(app, ["bvh", str(tmp_path / "none.etrec"), "-o", "x.bvh"])
    assert result.exit_code == 2 and "error:" in result.output


def test_vrpn_port_in_use(fused: Path) -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen(1)
        port = busy.getsockname()[1]
        args = ["vrpn", "--from", str(fused), "--host", "127.0.0.1", "--port", str(port)]
        result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert f"VRPN port {port} on 127.0.0.1 is in use" in " ".join(result.output.split())


def test_vrpn_serves_a_recording(fused: Path) -> None:
    result = runner.invoke(
        app, ["vrpn", "--from", str(fused), "--host", "127.0.0.1", "--port", "0"]
    )
    assert result.exit_code == 0, result.output
    assert "sent 6 frames" in result.output


def test_bench_writes_json(tmp_path: Path, pipeline_fused: Path) -> None:
    out = tmp_path / "bench.json"
    results = bench_export(out, n=200, fused=pipeline_fused)
    saved = json.loads(out.read_text())
    assert saved["baseline_output_identical"] is True
    assert saved["format_dtrack_us"] == results["format_dtrack_us"] > 0
    assert saved["naive_baseline_us"] > saved["format_dtrack_us"]
    trip = saved["bvh_round_trip"]
    assert trip["frames"] == trip["present_frames"] + trip["held_frames"]
    assert trip["tracked"]["n"] > 1000 and trip["tracked"]["median_mm"] > 0
    assert trip["baseline_fused_directions_tracked"]["median_mm"] > trip["tracked"]["median_mm"]


@pytest.mark.parametrize("command", ["dtrack", "vrpn", "bvh"])
def test_help_shows_every_option_text_literally(command: str) -> None:
    """Rich markup must not eat words: ``[joints]`` and ``[room]`` appear as written."""
    result = runner.invoke(app, [command, "--help"], env={"COLUMNS": "250", "NO_COLOR": "1"})
    assert result.exit_code == 0, result.output
    shown = " ".join(result.output.split())
    click_command = typer.main.get_command(app).commands[command]  # type: ignore[attr-defined]
    for param in click_command.params:
        text = getattr(param, "help", None)
        if text:
            literal = " ".join(Text.from_markup(text).plain.split())
            assert literal in shown, f"{param.name}: {literal!r} not in the help"
    if command != "bvh":
        assert "Joint map TOML ([joints] Name = id)" in shown
        assert "Station TOML with a [room] table" in shown
