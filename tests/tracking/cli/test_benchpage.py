"""``ergotrack bench page``: docs/benchmarks.md as tables from the JSON of ``bench all``."""

from __future__ import annotations

import json
from pathlib import Path

from typer.testing import CliRunner

from tracking.cli.bench import app
from tracking.cli.benchpage import render
from tracking.evaluation import evaluation_document


def _registration(pos_medians: dict[str, list[float]]) -> dict[str, object]:
    """A registration document with one angle (90°) whose ``ours`` median position error
    is each seed's value of ``pos_medians[model]``."""

    def doc(values: list[float]) -> dict[str, object]:
        row = {
            "angle_deg": 90.0,
            "ours": {"pos_err_mm_median": sorted(values)[len(values) // 2],
                     "pos_err_mm_max": max(values), "pitch_err_deg_max": 0.2},
            "neck_icp": {"pos_err_mm_median": 9.0, "pos_err_mm_max": 20.0,
                         "pitch_err_deg_max": 0.4},
        }  # fmt: skip
        return {"by_angle": [row], "seconds_per_pair_median": 0.4}

    pooled = {m: doc(v) for m, v in pos_medians.items()}
    per = {m: [doc([x]) for x in v] for m, v in pos_medians.items()}
    return evaluation_document(pooled, per, (9001, 9002, 9003))


def test_the_page_shows_values_spread_baseline_target_and_verdict(tmp_path: Path) -> None:
    (tmp_path / "registration.json").write_text(
        json.dumps(_registration({"view-bias": [2.0, 3.0, 4.0], "view-field": [4.0, 6.0, 7.0]})),
        encoding="utf-8",
    )
    (tmp_path / "export.json").write_text(
        json.dumps({"format_dtrack_us": 120.0, "naive_baseline_us": 900.0}), encoding="utf-8"
    )
    run = {"command": "ergotrack bench all --json out", "commit": "abc1234",
           "date": "2026-12-19 20:00 UTC", "machine": "x86_64, 2 cores", "load_before": 0.4,
           "load_after": 0.9, "failed": {"web": "exit status 2"}}  # fmt: skip
    (tmp_path / "run.json").write_text(json.dumps(run), encoding="utf-8")
    page = render(tmp_path)
    lines = page.splitlines()
    assert "* commit: abc1234" in lines and "* load (1 min) before / after: 0.4 / 0.9" in lines
    row = next(x for x in lines if x.startswith("| ours, 90°: position error, median"))
    # view-bias 3.0 [2.0-4.0] meets < 5, view-field 6.0 [4.0-7.0] does not: not met.
    assert "| 3.0 mm [2.0-4.0] | 6.0 mm [4.0-7.0] | 9.0 mm | < 5 mm | **not met** |" in row
    assert "| figure | view-bias | view-field | baseline (same run) | target | met |" in lines
    pair = next(x for x in lines if x.startswith("| one pairwise registration"))
    assert pair.endswith("| 0.40 s | 0.40 s |  | < 1 s | **met** |")
    dtrack = next(x for x in lines if x.startswith("| format one 20-joint DTrack frame"))
    assert dtrack == (
        "| format one 20-joint DTrack frame | 120.0 µs | 900.0 µs | < 100 µs | **not met** |"
    )
    # The first table lists, per benchmark, the targets met and by name those missed.
    glance = lines.index("## Targets at a glance")
    export = next(x for x in lines[glance:] if x.startswith("| export |"))
    assert export == "| export | 0 of 3 | format one 20-joint DTrack frame | 2 |"
    reg = next(x for x in lines[glance:] if x.startswith("| registration |"))
    assert "ours, 90°: position error, median" in reg and "| recording |" in page
    # A benchmark without JSON says so; a failed one says why.
    assert "## Recording (`ergotrack bench recording`)" in lines
    assert lines[lines.index("## Recording (`ergotrack bench recording`)") + 2] == (
        "Not run: no JSON in this run."
    )
    assert "The run failed: exit status 2" in lines
    # A figure the JSON lacks is "-" and its target "not measured", never met.
    truth = next(x for x in lines if x.startswith("| ours, 0°: position error, median"))
    assert truth.endswith("| - | - | - | < 5 mm | not measured |")


def test_page_and_all_refuse_what_they_cannot_use(tmp_path: Path) -> None:
    runner = CliRunner()
    missing = runner.invoke(app, ["page", "--json", str(tmp_path / "nope"), "-o", "x.md"])
    assert missing.exit_code == 2 and "is not a folder" in missing.output
    bad = runner.invoke(app, ["all", "--json", str(tmp_path), "--only", "registration,dance"])
    assert bad.exit_code == 2 and "--only: unknown 'dance'" in bad.output
    seeds = runner.invoke(app, ["registration", "--seeds", "9001,x"])
    assert seeds.exit_code == 2 and "--seeds: expected comma-separated integers" in seeds.output
    model = runner.invoke(app, ["registration", "--error-model", "wobble"])
    assert model.exit_code == 2 and "--error-model: unknown 'wobble'" in model.output
    out = tmp_path / "page.md"
    ok = runner.invoke(app, ["page", "--json", str(tmp_path), "-o", str(out)])
    assert ok.exit_code == 0 and out.read_text(encoding="utf-8").startswith("# Benchmarks")


def test_bench_all_runs_the_chosen_benchmarks_and_records_the_run(tmp_path: Path) -> None:
    res = CliRunner().invoke(app, ["all", "--json", str(tmp_path), "--only", "export"])
    assert res.exit_code == 0, res.output
    run = json.loads((tmp_path / "run.json").read_text(encoding="utf-8"))
    assert run["failed"] == {} and set(run["wall_s"]) == {"export"}
    assert run["command"].endswith("--only export") and run["commit"]
    assert isinstance(run["load_before"], float)
    assert "format_dtrack_us" in json.loads((tmp_path / "export.json").read_text("utf-8"))
    page = render(tmp_path)
    assert "| format one 20-joint DTrack frame |" in page


def test_a_folder_filled_by_several_runs_says_where_each_table_came_from(
    tmp_path: Path,
) -> None:
    runs = {
        "export": {"command": "ergotrack bench all --json out --only export",
                   "commit": "abc1234", "date": "2026-12-19 20:00 UTC", "machine": "m",
                   "load_before": 0.2, "load_after": 0.3, "wall_s": 4.0},
        "registration": {"command": "ergotrack bench all --json out --only registration",
                         "commit": "def5678", "date": "2026-12-19 23:00 UTC", "machine": "m",
                         "load_before": 6.0, "load_after": 7.5, "wall_s": 900.0},
    }  # fmt: skip
    for name, facts in runs.items():
        (tmp_path / f"{name}.run.json").write_text(json.dumps(facts), encoding="utf-8")
    (tmp_path / "export.json").write_text(
        json.dumps({"format_dtrack_us": 80.0, "naive_baseline_us": 900.0}), encoding="utf-8"
    )
    (tmp_path / "registration.json").write_text(
        json.dumps(_registration({"view-bias": [2.0, 3.0, 4.0], "view-field": [4.0, 4.5, 4.8]})),
        encoding="utf-8",
    )
    lines = render(tmp_path).splitlines()
    assert not any(x.startswith("* commit:") for x in lines[:8])
    export = lines.index("## Export (`ergotrack bench export`)")
    registration = lines.index("## Registration (`ergotrack bench registration`)")
    assert lines[export + 2 : export + 4] == [
        "* command: `ergotrack bench all --json DIR --only export`",
        "* commit: abc1234",
    ]
    assert "* commit: def5678" in lines[registration : registration + 8]
    assert "* load (1 min) before / after: 6.0 / 7.5" in lines[registration : registration + 8]


def test_bench_all_writes_each_benchmarks_own_run_facts(tmp_path: Path) -> None:
    res = CliRunner().invoke(app, ["all", "--json", str(tmp_path), "--only", "export"])
    assert res.exit_code == 0, res.output
    own = json.loads((tmp_path / "export.run.json").read_text(encoding="utf-8"))
    assert own["command"].endswith("--only export") and own["commit"]
    assert own["wall_s"] >= 0 and "failed" not in own
    assert isinstance(own["load_before"], float) and isinstance(own["load_after"], float)


def test_a_count_that_must_stay_zero_is_judged_on_its_worst_seed(tmp_path: Path) -> None:
    from tracking.evaluation import spread

    # bench fusion writes each figure as its spread over the seeds.
    two = {"ours": {"lr_swaps": spread([0.0, 14.0, 0.0]), "id_switches": spread([0.0] * 3)}}
    fusion = {
        "seeds": [9001, 9002, 9003],
        "error_models": ["view-bias"],
        "by_error_model": {"view-bias": {"two_workers": two}},
        "two_workers": two,
    }
    (tmp_path / "fusion.json").write_text(json.dumps(fusion), encoding="utf-8")
    lines = render(tmp_path).splitlines()
    swaps = next(x for x in lines if x.startswith("| ours: left/right swaps"))
    # The median seed has none, one seed has 14: not met.
    assert swaps.endswith("| 0 [0-14] |  | == 0 | **not met** |"), swaps
    switches = next(x for x in lines if x.startswith("| ours: id switches"))
    assert switches.endswith("| == 0 | **met** |"), switches


def test_a_part_with_its_own_error_models_fills_each_models_column(tmp_path: Path) -> None:
    from tracking.evaluation import spread

    def static(agreement: list[float]) -> dict[str, object]:
        return {"fused": {"rula_grand_agreement": spread(agreement)},
                "one_camera": {"rula_grand_agreement": spread([0.8, 0.8])}}  # fmt: skip

    sheets = {
        "seeds": [9001, 9002],
        "error_models": ["view-bias", "view-field"],
        "by_error_model": {"view-bias": {}, "view-field": {}},
        "static": {"rula_grand_agreement": 0.9, "by_error_model": {
            "view-bias": static([0.9, 1.0]), "view-field": static([1.0, 1.0])}},
    }  # fmt: skip
    (tmp_path / "sheets.json").write_text(json.dumps(sheets), encoding="utf-8")
    row = next(
        x for x in render(tmp_path).splitlines() if x.startswith("| static test: RULA grand")
    )
    assert row.endswith(
        "| 0.950 [0.900-1.000] | 1.000 [1.000-1.000] | 0.800 | >= 0.97 | **not met** |"
    )


def test_a_services_series_is_judged_on_its_worst_run(tmp_path: Path) -> None:
    from tracking.services.bench import summarise

    def one(p99: float, recovery: float | None, hz: float = 29.9) -> dict[str, object]:
        return {"sensors": 6, "latency_ms_p99": p99, "sensor_latency_ms_p99": 9.0,
                "frames_lost_share": 0.0, "fault_recovery_s": recovery,
                "cpu_share_fusion": 0.3, "fused_hz": hz, "machine_steal_share": 0.02,
                "fusion_step": "loop"}  # fmt: skip

    by = summarise({
        6: [one(44.0, 0.1), one(48.0, 0.2), one(52.0, 0.1)],
        10: [one(50.0, 0.1), one(55.0, None), one(58.0, 0.1, hz=29.0)],
    })  # fmt: skip
    assert by["6"]["latency_ms_p99"]["per_seed"] == [44.0, 48.0, 52.0]
    assert by["10"]["not_recovered"] == 1 and by["6"]["not_recovered"] == 0
    assert "fusion_step" not in by["6"] and len(by["10"]["runs"]) == 3
    doc = {**by["6"]["runs"][0], "runs_per_count": 3, "by_sensors": by}
    (tmp_path / "services.json").write_text(json.dumps(doc), encoding="utf-8")
    lines = render(tmp_path).splitlines()

    def row(label: str) -> str:
        return next(x for x in lines if x.startswith(f"| {label}"))

    # The median run of six sensors meets < 50 ms, the worst (52) does not.
    assert row("fused latency p99, 6 sensors").endswith(
        "| 48.0 ms [44.0-52.0] | 9.0 ms | < 50 ms | **not met** |"
    )
    assert row("fused latency p99, 10 sensors").endswith("| < 60 ms | **met** |")
    assert row("runs in which the fusion service did not recover").endswith("| **not met** |")
    # >= is judged on the smallest run.
    assert row("fused rate, 6 sensors").endswith("| >= 29.5 Hz | **met** |")


def test_a_single_services_run_fills_the_six_sensor_rows(tmp_path: Path) -> None:
    doc = {"sensors": 6, "latency_ms_p99": 47.0, "sensor_latency_ms_p99": 9.0,
           "frames_lost_share": 0.0, "fault_recovery_s": 0.2, "cpu_share_fusion": 0.3,
           "fused_hz": 29.9}  # fmt: skip
    (tmp_path / "services.json").write_text(json.dumps(doc), encoding="utf-8")
    lines = render(tmp_path).splitlines()
    six = next(x for x in lines if x.startswith("| fused latency p99, 6 sensors"))
    assert six.endswith("| 47.0 ms | 9.0 ms | < 50 ms | **met** |"), six
    ten = next(x for x in lines if x.startswith("| fused latency p99, 10 sensors"))
    assert ten.endswith("| not measured |"), ten
