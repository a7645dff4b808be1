"""``ergotrack fuse`` end to end on a small synthetic recording."""

from __future__ import annotations

from pathlib import Path

from typer.testing import CliRunner

from tracking.fusion.cli import app
from tracking.fusion.synthetic import scene
from tracking.recording import read_recording, write_recording


def test_fuse_writes_a_fused_recording(tmp_path: Path) -> None:
    src = tmp_path / "in.etrec"
    write_recording(src, scene(2.0, n_sensors=3, n_persons=1, seed=4))
    out = tmp_path / "fused.etrec"
    runner = CliRunner()
    res = runner.invoke(app, [str(src), "-o", str(out), "--truth-registration"])
    assert res.exit_code == 0, res.output
    fused = read_recording(out)
    assert list(fused.streams) == ["fusion"] and fused.truth is not None
    assert fused.streams["fusion"].n_bodies > 40
    again = runner.invoke(app, [str(src), "-o", str(out), "--truth-registration"])
    assert again.exit_code == 2 and "exists" in again.output
    none = runner.invoke(app, [str(src), "-o", str(tmp_path / "x.etrec")])
    assert none.exit_code == 2 and "--extrinsics" in none.output


def test_bench_fusion_refuses_a_run_without_time() -> None:
    from tracking.cli.bench import app as bench_app

    res = CliRunner().invoke(bench_app, ["fusion", "--seconds", "0"])
    assert res.exit_code != 0 and "--seconds must be positive" in res.output
