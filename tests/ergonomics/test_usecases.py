"""The paper's three workshop use cases end to end from the CLI: simulate the six-Kinect demo
rig (tests/ergonomics/data/usecases.toml: roof antenna 0-9 s, screwing 10.5-19.5 s, battery
lift 20.8-31.8 s), fuse with the true registration (``ergotrack fuse --truth-registration``),
analyse each task window with its station file (``ergotrack analyze``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from typer.testing import CliRunner

import ergonomics
from tracking.cli.app import app
from tracking.recording import read_recording, write_recording
from tracking.sim import load, simulate

runner = CliRunner()
SCENARIO = Path(__file__).parent / "data" / "usecases.toml"
STATIONS = Path(ergonomics.__file__).parent / "stations"


@pytest.fixture(scope="module")
def fused(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("usecases")
    sim, out = folder / "sim.etrec", folder / "fused.etrec"
    write_recording(sim, simulate(load(SCENARIO)))
    result = runner.invoke(app, ["fuse", str(sim), "--truth-registration", "-o", str(out)])
    assert result.exit_code == 0, result.output
    return out


def analyse(fused: Path, station: str, start: float, end: float, *extra: str) -> dict[str, Any]:
    out = fused.parent / f"{station}.json"
    args = ["analyze", str(fused), "--station", str(STATIONS / f"{station}.toml")]
    args += ["--sensor", "fusion", "--start", str(start), "--end", str(end), "--json", str(out)]
    result = runner.invoke(app, [*args, *extra])
    assert result.exit_code == 0, result.output
    data: dict[str, Any] = json.loads(out.read_text(encoding="utf-8"))
    data["_output"] = result.output
    return data


def test_roof_reach_is_flagged(fused: Path) -> None:
    data = analyse(fused, "roof-antenna", 0.0, 9.0)
    (reach,) = data["reach"]
    # The simulated worker works with the hands above the head (about 2.05 m), not on the roof
    # edge at 1.45 m: the mount point is reported as not reached by the tracked hands, while
    # every body size could reach it from the shoulder.
    assert reach["target"] == "antenna mount" and not reach["reached"]
    assert 0.10 < reach["closest_m"] < 1.0
    assert all(p["reached"] for p in reach["population"])
    assert "NOT reached" in data["_output"]
    # the critical upper-arm posture: RULA upper arm > 90 deg (score 4) most of the task, and
    # ISO 11226 upper-arm elevation "not recommended" held beyond its limit
    upper_arm = data["per_frame"]["scores"]["rula"]["upper_arm"]
    assert sum(1 for v in upper_arm if v is not None and v >= 4) > 0.6 * len(upper_arm)
    items = {(c["method"], c["item"]) for c in data["critical"]}
    assert ("iso11226", "upper arm elevation (not recommended)") in items


def test_screwing_posture_is_defined(fused: Path, tmp_path: Path) -> None:
    data = analyse(fused, "screwing", 10.5, 19.5, "--postures", str(tmp_path))
    (posture,) = data["postures"]
    assert posture["name"] == "screwing posture"
    trunk = posture["angles"]["trunk_flexion_deg"]
    assert 25.0 < trunk < 60.0  # the simulator's 48 deg bent-forward posture (hips flexed too)
    assert {"rula", "reba", "owas"} <= set(posture["scores"])
    assert posture["scores"]["rula"] >= 5  # RULA action level 3: investigate and change soon
    saved = json.loads((tmp_path / "screwing-posture.json").read_text(encoding="utf-8"))
    assert (
        saved["format"] == "ergotrack.reference-posture/1" and saved["angles"] == posture["angles"]
    )


def test_battery_lift_is_screened(fused: Path) -> None:
    data = analyse(fused, "battery-assembly", 20.8, 31.8)
    (lift,) = data["lifts"]
    assert lift["name"] == "battery module" and lift["events"], lift["note"]
    assert lift["rnle"]["li"] > 1.0  # 12 kg from the floor: above the recommended limit
    assert lift["eaws_load_points"]["value"] > 0
    assert data["eaws"]["loads"]["value"] == lift["eaws_load_points"]["value"]


def test_camera_space_and_ground_truth_sources(fused: Path) -> None:
    sim = fused.parent / "sim.etrec"
    streams = read_recording(sim).streams
    best = max(streams, key=lambda s: streams[s].n_bodies)  # the camera that sees most
    result = runner.invoke(app, ["analyze", str(sim), "--sensor", best, "--methods", "rula"])
    assert result.exit_code == 0, result.output
    assert f"camera space of {best} (floor clip plane)" in result.output
    result = runner.invoke(
        app,
        ["analyze", str(fused), "--truth-person", "worker-1", "--end", "9", "--methods", "owas"],
    )
    assert result.exit_code == 0 and "world (ground truth)" in result.output
    # The ground truth only when a flag named for it asks: a name is not a tracking id.
    result = runner.invoke(app, ["analyze", str(fused), "--person", "worker-1"])
    assert result.exit_code == 2 and "--truth-person worker-1" in result.output
    result = runner.invoke(app, ["analyze", str(fused), "--truth-person", "nobody"])
    assert result.exit_code == 2 and "not a ground-truth person" in result.output
