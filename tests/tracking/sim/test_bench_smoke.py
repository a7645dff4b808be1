"""``ergotrack bench simulator`` at a tiny size: its JSON keys and finite figures (the real
recordings' side only where ``../shared/data`` holds them)."""

from __future__ import annotations

from tests.benchcheck import check_document
from tests.conftest import CI, SHARED_DATA
from tracking.sim import realism


def test_bench_simulator_smoke() -> None:
    # The shared folder the tests use (ERGOTRACK_TEST_SHARED for a checkout kept elsewhere).
    report = realism.run(seed=1, seconds=3, shared=SHARED_DATA)
    # A ratio against a real figure of 0 is infinite (a short run may see what the real
    # recording never does); every other figure must be finite.
    doc = check_document(
        report.to_dict(), ["stats", "rows", "commands", "missing"], allow_nan=(".ratio",)
    )
    labels = [s["label"] for s in doc["stats"]]
    assert "sim bench-standing" in labels and "sim bench-walking" in labels
    if report.missing:
        assert not CI, f"shared data missing in CI: {report.missing}"
        assert doc["rows"] == []
    else:
        assert doc["rows"] and all("ratio" in r for r in doc["rows"])
