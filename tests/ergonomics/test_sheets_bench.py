"""``bench sheets`` and the static test: the sheet comparison, interval matching, task windows,
held postures, the seed rule of the command."""

from __future__ import annotations

import numpy as np
import pytest
from typer.testing import CliRunner

from ergonomics import sheets_bench as sb
from ergonomics import static_bench as st
from ergonomics.agreement import clean_series
from ergonomics.synthetic import synthetic_series
from tracking.cli.bench import app
from tracking.sim import load

runner = CliRunner()


def _sheet(trunk: float, arm: float = 30.0) -> sb.Sheet:
    series = synthetic_series(
        300, trunk_flexion=np.r_[np.full(90, 5.0), np.full(210, trunk)], upper_arm_flexion=arm
    )
    sheet = sb.sheet_of(series, sb.task_station("overhead_reach"))
    assert sheet is not None
    return sheet


def test_a_sheet_agrees_with_itself_and_not_with_a_missing_one() -> None:
    truth = _sheet(70.0)
    same = sb.SheetTally()
    same.add(truth, truth)
    fig = same.figures()
    assert fig["action_level_agreement"] == 1.0
    assert fig["time_share_mae_pp"] == {"rula": 0.0, "reba": 0.0}
    assert fig["eaws_posture_points_error"]["absolute"] == 0.0
    assert fig["critical_recall"] == 1.0 and fig["critical_precision"] == 1.0
    assert fig["holding_time_error_s"] == 0.0
    assert fig["reach_agreement"] == 1.0
    assert fig["frame_agreement"] == {"rula": 1.0, "reba": 1.0, "owas": 1.0}

    missing = sb.SheetTally()
    missing.add(truth, None)
    fig = missing.figures()
    assert fig["action_level_agreement"] == 0.0
    assert fig["time_share_mae_pp"] == {"rula": 100.0, "reba": 100.0}
    assert truth.critical  # ISO 11226 / EN 1005-4: trunk 70° is not recommended
    assert fig["critical_recall"] == 0.0
    assert fig["frame_agreement"]["rula"] == 0.0


def test_a_different_posture_moves_the_level_and_the_time_shares() -> None:
    truth, other = _sheet(70.0), _sheet(10.0)
    tally = sb.SheetTally()
    tally.add(truth, other)
    fig = tally.figures()
    assert fig["action_level_agreement"] < 1.0
    assert fig["time_share_mae_pp"]["rula"] > 5.0


def test_intervals_match_by_method_item_kind_and_overlap() -> None:
    truth = [("rula", "level", "sustained", 0.0, 10.0, 10.0)]
    assert sb.match_intervals(truth, [("rula", "level", "sustained", 2.0, 10.0, 8.0)]) == [(0, 0)]
    # IoU 4/10 < 0.5
    assert sb.match_intervals(truth, [("rula", "level", "sustained", 6.0, 10.0, 4.0)]) == []
    assert sb.match_intervals(truth, [("reba", "level", "sustained", 0.0, 10.0, 10.0)]) == []
    # one source interval matches one truth interval at most
    two = [truth[0], ("rula", "level", "sustained", 1.0, 10.0, 9.0)]
    assert len(sb.match_intervals(two, [("rula", "level", "sustained", 0.0, 10.0, 10.0)])) == 1


def test_task_windows_are_the_scripted_work_bouts() -> None:
    scenario = load(sb.USECASES_SCENARIO)
    wins = sb.task_windows(scenario, scenario.seconds)
    assert [w.activity for w in wins] == ["overhead_reach", "screwing", "lifting"]
    assert all(w.end_s - w.start_s >= sb.MIN_TASK_S for w in wins)
    six = load("workshop-6")
    acts = {w.activity for w in sb.task_windows(six, 60.0)}
    assert "walk" not in acts and "idle" not in acts and "kneeling" in acts


def test_task_station_takes_the_use_case_inputs_and_the_truth_measures_its_wrist() -> None:
    lift = sb.task_station("lifting")
    assert lift.defaults.load_kg == 12.0 and not lift.defaults.wrist_measured
    assert sb.task_station("lifting", wrist_measured=True).defaults.wrist_measured
    assert sb.task_station("roof") is not None
    assert sb.task_station("overhead_reach").targets


def test_usecases_session_truth_oracle_is_perfect_and_fused_is_scored() -> None:
    tallies = sb.session_sheets(sb.USECASES_SCENARIO, 33.0, 3, "view-bias")
    assert set(tallies) == set(sb.ALL_KEYS)
    # Without position error the gaps oracle cannot be less precise than the fused skeleton.
    gaps = tallies["truth_fused_gaps"].figures()
    assert gaps["critical_precision"] >= tallies["fused"].figures()["critical_precision"]
    oracle = tallies["truth_entered_wrist"].figures()
    # The use cases hold a neutral wrist: entering it neutral loses nothing.
    assert oracle["action_level_agreement"] == 1.0
    assert oracle["tasks"] == 3
    fused = tallies["fused"].figures()
    assert 0.0 <= fused["action_level_agreement"] <= 1.0
    assert fused["tasks"] == 3


def test_static_postures_straddle_every_band_edge() -> None:
    postures = st.static_postures()
    assert sum(name.startswith("reference") for name in postures) == 6
    edges = [n for n in postures if not n.startswith("reference")]
    assert len(edges) == 23
    assert any("above (98°)" in n for n in edges) and any("below (82°)" in n for n in edges)


@pytest.mark.parametrize("name", [n for n in st.static_postures() if not n.startswith("reference")])
def test_each_edge_posture_measures_what_its_name_says(name: str) -> None:
    # "trunk 60° below (52°)": the pipeline measures 52° trunk flexion on the truth skeleton,
    # never nearer to another band edge of the part than to the one it straddles.
    pose = st.static_postures()[name]
    part = name.split(" ")[0] if not name.startswith("upper arm") else "upper arm"
    target = float(name.rsplit("(", 1)[1].rstrip("°)"))
    held = {k: v + st._STAND.get(k, 0.0) for k, v in pose.items()}
    assert st.measured_angle(held, part) == pytest.approx(target, abs=0.1)
    # Every other part mid-band: at least 4° from each RULA/REBA edge of its measured angle.
    edges = {
        "upper arm": (-20.0, 20.0, 45.0, 90.0),
        "elbow": (60.0, 100.0),
        "neck": (0.0, 10.0, 20.0),
        "trunk": (-5.0, 5.0, 20.0, 60.0),
        "knee": (30.0, 60.0),
    }
    for other, lines in edges.items():
        if other != part:
            value = st.measured_angle(held, other)
            assert min(abs(value - e) for e in lines) >= 4.0, (other, value)


def test_held_scenario_holds_each_posture_still() -> None:
    from ergonomics.angles.body import compute_angles
    from tracking.fusion.metrics import truth_at
    from tracking.sim import simulate

    postures = {"bent": {"trunk_flexion": 40.0}}
    scenario = st.held_scenario(postures, "view-bias")
    rec = simulate(scenario, seconds=scenario.seconds, seed=3)
    assert rec.truth is not None
    ts = np.arange(int(1.5e9), int(5.5e9), int(1e9 / 30), dtype=np.int64)
    truth = truth_at(rec.truth.persons, ts)["worker-1"]
    a = compute_angles(clean_series(ts, truth))
    assert np.ptp(a.trunk_flexion_deg) < 0.5  # held: no motion
    # The articulation bends the spine joints; the measured trunk angle (SpineBase to
    # SpineShoulder) is somewhat smaller than the articulation angle.
    assert 25.0 < float(np.median(a.trunk_flexion_deg)) < 45.0


def test_cli_refuses_evaluation_seeds_as_development_seeds() -> None:
    result = runner.invoke(app, ["sheets", "--dev-seeds", "9001"])
    assert result.exit_code == 2
    assert "9001" in result.output


@pytest.mark.parametrize("bad", ["hold-still", "view"])
def test_cli_refuses_an_unknown_error_model(bad: str) -> None:
    result = runner.invoke(app, ["sheets", "--dev-seeds", "3", "--error-model", bad])
    assert result.exit_code == 2
    assert bad in result.output


def test_split_error_parts_add_up_to_the_source_and_keep_its_gaps() -> None:
    rng = np.random.default_rng(0)
    truth = rng.normal(0.0, 0.3, (40, 25, 3))
    offset = rng.normal(0.0, 0.02, (25, 3))
    jitter = rng.normal(0.0, 0.005, (40, 25, 3))
    source = truth + offset + jitter
    source[5:9, 3] = np.nan  # a joint the source misses
    observed = np.ones(40, dtype=bool)
    observed[30:] = False  # frames no sensor saw: not counted in the bias
    source[30:] += 1.0
    bias_only, noise_only = sb.split_error(truth, source, observed)
    # The bias is the constant offset of the observed frames (the median of the error).
    assert np.allclose(bias_only[0] - truth[0], offset, atol=0.005)
    assert np.nanmax(np.abs((bias_only - truth)[0] - (bias_only - truth)[20])) < 1e-12
    # Truth + bias + noise is the source again, and the noise carries no offset.
    both = bias_only + noise_only - truth
    assert np.allclose(both[np.isfinite(source)], source[np.isfinite(source)])
    assert abs(float(np.nanmedian((noise_only - truth)[:30]))) < 0.002
    # Missing where the source is missing, nowhere else.
    assert np.isnan(bias_only[5:9, 3]).all() and np.isnan(noise_only[5:9, 3]).all()
    assert np.isfinite(bias_only[:5]).all()


def test_worker_offset_is_removed_in_the_body_frame_as_the_worker_turns() -> None:
    rng = np.random.default_rng(1)
    n = 60
    base = rng.normal(0.0, 0.3, (25, 3))
    base[:, 1] += 1.0
    yaw = np.linspace(0.0, 2.0 * np.pi, n)  # the worker turns round once
    c, s = np.cos(yaw), np.sin(yaw)
    # Rotations about +y (up), frame by frame: the truth turns, and so does a body-fixed offset.
    rot = np.zeros((n, 3, 3))
    rot[:, 0, 0], rot[:, 0, 2], rot[:, 1, 1], rot[:, 2, 0], rot[:, 2, 2] = c, s, 1.0, -s, c
    truth = np.einsum("tab,jb->tja", rot, base)
    offset_body = rng.normal(0.0, 0.03, (25, 3))
    jitter = rng.normal(0.0, 0.002, (n, 25, 3))
    source = truth + np.einsum("tab,jb->tja", rot, offset_body) + jitter
    source[10:14, 7] = np.nan
    observed = np.ones(n, dtype=bool)
    observed[50:] = False
    source[50:] += 0.5  # frames no sensor saw do not enter the offset
    out = sb.remove_worker_offset(truth, source, observed)
    # The constant body-frame offset is gone in every frame, the jitter is kept.
    seen = np.isfinite(source[:50])
    assert np.allclose((out - truth)[:50][seen], jitter[:50][seen], atol=0.004)
    assert np.isnan(out[10:14, 7]).all()
    assert np.isfinite(out[:10]).all()
    # A world-frame median would not do: the offset turns with the worker.
    world = np.nanmedian(source[:50] - truth[:50], axis=0)
    assert np.nanmax(np.abs(source[:50] - world - truth[:50])) > 0.02
