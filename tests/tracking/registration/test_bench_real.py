"""The real-pair benchmark's scoring on the pair whose subject leans sideways while squatting
(the hardest of the shared pairs), and its JSON."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from tests.conftest import shared_data
from tracking.registration.bench_real import bench_registration_real, oracle, pairs_in
from tracking.registration.pipeline import RegistrationConfig


@pytest.fixture(scope="module")
def one_pair(tmp_path_factory: pytest.TempPathFactory) -> Path:
    src = shared_data("azure-kinect-two-view") / "471EF1" / "azure"
    root = tmp_path_factory.mktemp("pairs")
    dst = root / "471EF1" / "azure"
    dst.mkdir(parents=True)
    for side in ("02_master", "02_sub"):
        (dst / side).symlink_to(src / side)
    return root


def test_default_registration_is_at_the_all_joint_oracle(one_pair: Path, tmp_path: Path) -> None:
    out = tmp_path / "real.json"
    doc = bench_registration_real({"default": RegistrationConfig()}, out, data=one_pair)
    assert json.loads(out.read_text()) == json.loads(json.dumps(doc))
    (row,) = doc["pairs"]
    assert row["pair"] == "471EF1/02"
    for key in ("oracle_median_mm", "median_mm", "ratio", "rotation_error_deg",
                "baseline_error_mm", "reported_rotation_sd_deg", "warnings"):  # fmt: skip
        assert key in row
    # README: 27.5 mm over all 32 Azure joints; here the 25 the importer maps.
    assert 20.0 < row["oracle_median_mm"] < 35.0
    assert row["ratio"] <= 1.2 and row["rotation_error_deg"] <= 2.0
    assert row["baseline_error_mm"] <= 50.0 and row["warnings"] == []
    # The error against the least-squares oracle is within the reported 95 % bounds: the
    # bounds hold the robust fit's distance to its least-squares twin, not resampling alone.
    assert row["inside_interval"], row
    assert doc["worst_ratio"] == row["ratio"] and doc["coverage_of_interval"] in (0.0, 1.0)


def test_pairs_are_found_and_the_oracle_reproduces_the_readme() -> None:
    from tracking.sources.azure_csv import read_azure_csv

    pairs = pairs_in(shared_data("azure-kinect-two-view"))
    assert [p[0] for p in pairs] == [
        "1E2DB6/01", "1E2DB6/02", "471EF1/02", "9AE368/01", "AFCD31/01"
    ]  # fmt: skip
    orc = oracle(read_azure_csv([pairs[0][1], pairs[0][2]]))
    import numpy as np

    from tracking.registration.bench_real import rotation_angle_deg

    assert rotation_angle_deg(orc.sub_to_master) == pytest.approx(46.4, abs=1.0)
    assert np.linalg.norm(orc.sub_to_master[:3, 3]) == pytest.approx(1.90, abs=0.05)
