from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from tests.tracking.registration.synthetic import pose_about, rig
from tracking.errors import ValidationError
from tracking.registration.chains import Edge, PairGraph, consistency_mm, cross_validate, optimise
from tracking.registration.monitor import MovedCameraMonitor
from tracking.registration.pipeline import RegistrationConfig, register
from tracking.registration.rigid import apply, as_transform, invert


def test_four_sensors_chains_and_pose_graph_agree_with_truth() -> None:
    poses = {f"s{k}": pose_about(a) for k, a in enumerate((0, 80, 170, 260))}
    reg = register(rig(poses, noise_m=0.008, seed=9), RegistrationConfig())
    assert reg.pose_graph is not None and reg.winner in ("best_chain", "pose_graph")
    assert set(reg.consistency_mm) == {"best_chain", "pose_graph"}
    m = reg.extrinsics.master
    for sid, chain in reg.chains.items():
        truth = invert(poses[m]) @ poses[sid]
        assert np.linalg.norm(chain.cam_to_master[:3, 3] - truth[:3, 3]) < 0.03
        assert np.linalg.norm(reg.pose_graph[sid][:3, 3] - truth[:3, 3]) < 0.03
        if sid != m:
            assert chain.alternatives >= 1 and chain.spread_mm < 40


def exact_edge(a: str, b: str, poses: dict[str, np.ndarray], error: float) -> Edge:
    pts = np.random.default_rng(0).uniform(-1, 1, (50, 3))
    b_to_a = invert(poses[a]) @ poses[b]
    return Edge(a, b, b_to_a, error, apply(b_to_a, pts), pts, 0.01)


def test_best_chain_follows_the_smallest_summed_error_metric() -> None:
    poses = {s: as_transform(np.eye(3), np.array([k, 0.0, 0.0])) for k, s in enumerate("mxy")}
    wrong = exact_edge("m", "y", poses, 0.5)
    wrong = Edge("m", "y", as_transform(np.eye(3), np.array([3.0, 0, 0])), 0.5,
                 wrong.neck_a, wrong.neck_b, 0.01)  # fmt: skip
    graph = PairGraph(
        list(poses), [exact_edge("m", "x", poses, 0.01), exact_edge("x", "y", poses, 0.01), wrong]
    )
    chains = cross_validate(graph, "m", graph.best_chains("m"))
    assert chains["y"].path == ("y", "x", "m")
    np.testing.assert_allclose(chains["y"].cam_to_master[:3, 3], [2, 0, 0], atol=1e-12)
    assert chains["y"].spread_mm == pytest.approx(1000.0)  # the direct link disagrees by 1 m
    poses_pg = optimise(graph, "m", chains)
    assert consistency_mm(graph, poses_pg) >= 0


def walk_necks(t: float, shift: float = 0.0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(int(t * 100))
    p = np.array([np.sin(t), 1.5, np.cos(t)])
    return {s: p + rng.normal(0, 0.01, 3) + (shift if s == "c" else 0.0) for s in "abc"}


def test_monitor_names_the_camera_that_moved() -> None:
    mon = MovedCameraMonitor(["a", "b", "c"], window_s=10)
    alerts = []
    for k in range(600):  # 20 s steady, then c moves by 10 cm
        t = k / 30
        alerts += mon.feed(int(t * 1e9), walk_necks(t, shift=0.1 if t > 20 else 0.0))
    assert not [a for a in alerts if a.t_ns < 20e9]
    for k in range(600, 1200):
        t = k / 30
        alerts += mon.feed(int(t * 1e9), walk_necks(t, shift=0.1))
    assert alerts and alerts[-1].sensors == ("c",) and alerts[-1].median_mm > 60
    assert "register again" in alerts[-1].message


def test_monitor_stays_quiet_when_nothing_moves_and_validates_input() -> None:
    mon = MovedCameraMonitor(["a", "b", "c"], window_s=5)
    alerts = [a for k in range(900) for a in mon.feed(int(k / 30 * 1e9), walk_necks(k / 30))]
    assert alerts == [] and set(mon.baseline_mm()) == {"a", "b", "c"}
    with pytest.raises(ValidationError):
        MovedCameraMonitor(["a"])


@st.composite
def _rigs(draw: st.DrawFn) -> tuple[dict[str, np.ndarray], list[tuple[str, str]]]:
    """3-6 sensors at random poses (any rotation) and a connected random set of pairs, each
    pair in a random order (which one is ``a``)."""
    n = draw(st.integers(3, 6))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    names = [f"s{k}" for k in range(n)]
    poses = {
        s: as_transform(Rotation.random(random_state=rng).as_matrix(), rng.uniform(-5, 5, 3))
        for s in names
    }
    edges = set()
    for k in range(1, n):  # a random spanning tree, then extra links
        edges.add((names[k], names[int(rng.integers(0, k))]))
    for _ in range(draw(st.integers(0, n))):
        i, j = rng.choice(n, 2, replace=False)
        edges.add((names[i], names[j]))
    ordered = [(a, b) if rng.random() < 0.5 else (b, a) for a, b in sorted(edges)]
    return poses, ordered


@given(_rigs())
@settings(max_examples=40, deadline=None)
def test_chains_and_pose_graph_compose_exact_pairs_into_the_true_poses(
    rig_: tuple[dict[str, np.ndarray], list[tuple[str, str]]],
) -> None:
    """Composition property: with exact pairwise ``b_to_a`` (either order), every sensor's
    best chain, every alternative simple path and the pose graph give ``cam_to_master`` =
    ``master^-1 @ cam`` (frames composed in the right order and direction), and the
    benchmark's scorer reads no error from them."""
    from tracking.registration.bench import pose_errors

    poses, pairs = rig_
    master = "s0"
    graph = PairGraph(list(poses), [exact_edge(a, b, poses, 0.01) for a, b in pairs])
    chains = cross_validate(graph, master, graph.best_chains(master))
    graph_poses = optimise(graph, master, chains)
    for sid, chain in chains.items():
        truth = invert(poses[master]) @ poses[sid]
        np.testing.assert_allclose(chain.cam_to_master, truth, atol=1e-9)
        assert chain.path[0] == sid and chain.path[-1] == master
        assert chain.spread_mm < 1e-6 and chain.spread_deg < 1e-4
        for alt in graph.simple_paths(sid, master, 4):
            np.testing.assert_allclose(alt.cam_to_master, truth, atol=1e-9)
        np.testing.assert_allclose(graph_poses[sid], truth, atol=1e-6)
        pos, pitch, yaw = pose_errors(chain.cam_to_master, poses[master], poses[sid])
        assert pos < 1e-6 and pitch < 1e-6 and yaw < 1e-6
