"""``ergotrack bench registration`` at a tiny size: its JSON keys and finite figures."""

from __future__ import annotations

from pathlib import Path

from tests.benchcheck import check_document
from tracking.evaluation import DEVELOPMENT_SEEDS, ERROR_MODELS
from tracking.registration.bench import bench_registration


def test_bench_registration_smoke(tmp_path: Path) -> None:
    seed = DEVELOPMENT_SEEDS[1]
    out = tmp_path / "registration.json"
    bench_registration(
        (seed,), out, angles=(90.0,), methods=("ours", "ours_truth_clocks"),
        old_walk=False, chain_scenarios=(),
    )  # fmt: skip
    doc = check_document(
        out,
        ["by_angle", "seeds", "error_models", "by_error_model.view-field.by_angle", "clock"],
    )
    assert doc["seeds"] == [seed] and doc["error_models"] == list(ERROR_MODELS)
    assert doc["clock"] == "estimate"
    for model in ERROR_MODELS:
        row = doc["by_error_model"][model]["by_angle"][0]
        for method in ("ours", "ours_truth_clocks"):
            assert row[method]["failed"] == 0
            assert row[method]["pos_err_mm_median_spread"]["per_seed"] == [
                row[method]["pos_err_mm_median"]
            ]
    assert doc["by_angle"] == doc["by_error_model"]["view-bias"]["by_angle"]
    for model in ERROR_MODELS:
        d = doc["by_error_model"][model]
        # The ceiling rows: a rigid fit of the observations on the true clocks.
        for oracle in ("oracle_all_joints", "oracle_neck"):
            assert d["by_angle"][0][oracle]["failed"] == 0
        (run,) = d["intervals"]
        assert run["rotation_ci95_deg"] > 0 and run["translation_ci95_mm"] > 0
        assert d["coverage_of_interval"] == float(run["inside"])
        assert doc["coverage_of_interval"][model] == d["coverage_of_interval"]
