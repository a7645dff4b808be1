"""The ``analyze`` command: summary, JSON, errors as exit code 2 with a message."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from typer.testing import CliRunner

from ergonomics.bench import run
from ergonomics.cli import app
from ergonomics.synthetic import synthetic_series

runner = CliRunner()


def _recording(tmp_path: Path) -> Path:
    s = synthetic_series(300, trunk_flexion=40.0, upper_arm_flexion=100.0)
    path = tmp_path / "rec.npz"
    np.savez(path, timestamp_ns=s.timestamp_ns, positions=s.positions, states=s.states)
    return path


def test_analyze_writes_json(tmp_path: Path) -> None:
    rec, out = _recording(tmp_path), tmp_path / "out.json"
    station = tmp_path / "st.toml"
    station.write_text(
        '[station]\nname = "bench"\n[[task]]\nname = "t"\nload_kg = 3\n', encoding="utf-8"
    )
    result = runner.invoke(
        app,
        [
            "analyze",
            str(rec),
            "--station",
            str(station),
            "--methods",
            "rula,reba",
            "--json",
            str(out),
        ],
    )
    assert result.exit_code == 0, result.output
    assert "bench" in result.output and "rula" in result.output
    data = json.loads(out.read_text(encoding="utf-8"))
    assert data["methods"] == ["rula", "reba"] and data["station"]["name"] == "bench"


def test_unknown_method_exits_2_with_message(tmp_path: Path) -> None:
    result = runner.invoke(app, ["analyze", str(_recording(tmp_path)), "--methods", "rula,foo"])
    assert result.exit_code == 2 and "'foo'" in result.output


def test_absurd_load_in_station_file(tmp_path: Path) -> None:
    station = tmp_path / "st.toml"
    station.write_text("[[task]]\nload_kg = 5000\n", encoding="utf-8")
    result = runner.invoke(app, ["analyze", str(_recording(tmp_path)), "--station", str(station)])
    assert result.exit_code == 2 and "5000" in result.output


def test_bench_measures_both_figures() -> None:
    res = run(frames=900, baseline_frames=30, scenarios=())
    assert res.seconds > 0 and res.baseline_seconds > 0
    assert res.seconds_per_hour == res.seconds * 108000 / 900


def test_missing_arrays_are_named(tmp_path: Path) -> None:
    path = tmp_path / "bad.npz"
    np.savez(path, timestamp_ns=np.arange(3), positions=np.zeros((3, 25, 3)))
    result = runner.invoke(app, ["analyze", str(path)])
    assert result.exit_code == 2 and "missing array(s) states" in result.output


def test_missing_core_joints_exit_2(tmp_path: Path) -> None:
    s = synthetic_series(30, trunk_flexion=10.0)
    states = np.array(s.states)
    states[:, 0] = 0  # SpineBase NotTracked throughout
    path = tmp_path / "rec.npz"
    np.savez(path, timestamp_ns=s.timestamp_ns, positions=s.positions, states=states)
    result = runner.invoke(app, ["analyze", str(path)])
    assert result.exit_code == 2 and "core joints never tracked (SpineBase)" in result.output


def test_nan_skeleton_exit_2(tmp_path: Path) -> None:
    s = synthetic_series(30, trunk_flexion=10.0)
    pos = np.array(s.positions)
    pos[5:, 4] = np.nan  # ShoulderLeft NaN but still marked Tracked
    path = tmp_path / "rec.npz"
    np.savez(path, timestamp_ns=s.timestamp_ns, positions=pos, states=s.states)
    result = runner.invoke(app, ["analyze", str(path)])
    assert result.exit_code == 2
    assert "NaN at joints marked Tracked/Inferred (ShoulderLeft) in 25 frame(s)" in result.output


def test_bad_window_and_posture_task(tmp_path: Path) -> None:
    rec = _recording(tmp_path)
    result = runner.invoke(app, ["analyze", str(rec), "--start", "5", "--end", "2"])
    assert result.exit_code == 2 and "--start 5.0 must be before --end 2.0" in result.output
    result = runner.invoke(app, ["analyze", str(rec), "--start", "50"])
    assert result.exit_code == 2 and "no frames between 50.0 and None s" in result.output
    station = tmp_path / "st.toml"
    station.write_text('[[posture]]\nname = "p"\ntask = "nope"\n', encoding="utf-8")
    result = runner.invoke(app, ["analyze", str(rec), "--station", str(station)])
    assert result.exit_code == 2 and "no [[task]] named 'nope'" in result.output


def test_absurd_lift_weight_and_negative_load(tmp_path: Path) -> None:
    rec, station = _recording(tmp_path), tmp_path / "st.toml"
    station.write_text("[[lift]]\nweight_kg = 2000\n", encoding="utf-8")
    result = runner.invoke(app, ["analyze", str(rec), "--station", str(station)])
    assert result.exit_code == 2 and "2000" in result.output and "0..1000 kg" in result.output
    station.write_text("[[task]]\nload_kg = -3\n", encoding="utf-8")
    result = runner.invoke(app, ["analyze", str(rec), "--station", str(station)])
    assert result.exit_code == 2 and "-3" in result.output


def test_station_files_shipped_with_the_package_load() -> None:
    from importlib.resources import files

    from ergonomics.inputs import load_station

    folder = files("ergonomics") / "stations"
    names = sorted(p.name for p in folder.iterdir() if p.name.endswith(".toml"))
    assert names == ["battery-assembly.toml", "roof-antenna.toml", "screwing.toml"]
    roof = load_station(str(folder / "roof-antenna.toml"))
    assert roof.cycle_time_s == 60.0 and 1.4 <= roof.targets[0].position_m[1] <= 1.5
    battery = load_station(str(folder / "battery-assembly.toml"))
    assert battery.lifts[0].weight_kg == 12.0


def test_analyze_says_which_vertical_it_used_and_warns_when_it_is_upside_down(
    tmp_path: Path,
) -> None:
    from tests.conftest import shared_data
    from tracking.recording import write_recording
    from tracking.sources.azure_csv import read_azure_csv

    # A real Azure Kinect camera (no floor estimate): up from the skeleton, said so.
    csv = shared_data("azure-kinect-two-view") / "1E2DB6/azure/01_master/positions_3d.csv"
    path = tmp_path / "azure.etrec"
    write_recording(path, read_azure_csv([csv]))
    result = runner.invoke(app, ["analyze", str(path), "--methods", "rula", "--json",
                                 str(tmp_path / "a.json")])  # fmt: skip
    assert result.exit_code == 0, result.output
    text = " ".join(result.output.split())
    assert "vertical: camera space of master (no floor plane: up from the skeleton's" in text
    assert "stands on its head" not in text
    vertical = json.loads((tmp_path / "a.json").read_text(encoding="utf-8"))["vertical"]
    assert vertical["source"].startswith("camera space of master (no floor plane")
    assert vertical["warnings"] == []

    # A world-frame series upside down: scored, but the output says the scores are meaningless.
    s = synthetic_series(300, trunk_flexion=10.0)
    flipped = tmp_path / "flipped.npz"
    np.savez(flipped, timestamp_ns=s.timestamp_ns, positions=s.positions * [1.0, -1.0, 1.0],
             states=s.states)  # fmt: skip
    result = runner.invoke(app, ["analyze", str(flipped), "--methods", "rula"])
    assert result.exit_code == 0, result.output
    text = " ".join(result.output.split())
    assert "vertical: world (+y up, floor y = 0)" in text
    assert "warning: the skeleton stands on its head" in text
