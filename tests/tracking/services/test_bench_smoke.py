"""``ergotrack bench services`` at a tiny size: its JSON keys and finite figures."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from tests.benchcheck import check_document
from tracking.cli.bench import app


def test_bench_services_smoke(tmp_path: Path) -> None:
    out = tmp_path / "services.json"
    res = CliRunner().invoke(
        app, ["services", "--sensors", "2", "--seconds", "6", "--json", str(out)]
    )
    assert res.exit_code == 0, res.output
    doc = check_document(
        json.loads(out.read_text(encoding="utf-8")),
        ["latency_ms_p99", "frames_lost_share", "cpu_share_fusion", "fused_hz",
         "fault_recovery_s", "json_us_per_frame"],
    )  # fmt: skip
    assert doc["sensors"] == 2 and doc["fused_frames_read"] > 0
    # The series view of the same run: one run of two sensors.
    two = doc["by_sensors"]["2"]
    assert doc["runs_per_count"] == 1 and len(two["runs"]) == 1
    assert two["latency_ms_p99"]["per_seed"] == [doc["latency_ms_p99"]]


def test_bench_services_refuses_a_bad_series() -> None:
    res = CliRunner().invoke(app, ["services", "--sensors", "2", "--runs", "0"])
    assert res.exit_code != 0 and "--runs must be 1 to 10, got 0" in res.output
