"""``docs/benchmarks.md`` generated from the JSON of ``ergotrack bench all --json DIR``.

One short table per benchmark: figure, value (for an accuracy benchmark one column per error
model of the simulator, the median over the evaluation seeds with its min-max), the baseline
measured in the same run, the target and whether it is met. On top: the command, the commit,
the date and the machine's load, from ``DIR/<benchmark>.run.json`` (or ``DIR/run.json``), per
table when the folder holds the JSON of several runs. The history of earlier runs is the git
log of the page, not the page.

What each table shows is :data:`SPECS`: per benchmark a list of :class:`Figure` (a label, how
to read the value and the baseline from the JSON, the target). A figure whose value the JSON
lacks (a benchmark that did not run, or a key it no longer writes) is shown as "-" and its
target as "not measured", never left out silently.
"""

from __future__ import annotations

import json
import math
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final

Getter = Callable[[Mapping[str, Any]], Any]

#: The benchmarks in page order, with the ``ergotrack bench`` command each is.
BENCHMARKS: Final[tuple[str, ...]] = (
    "recording",
    "simulator",
    "registration",
    "registration-real",
    "fusion",
    "services",
    "export",
    "ergonomics",
    "sheets",
    "web",
)


def at(*path: str | int) -> Getter:
    """A getter of ``doc[path[0]][path[1]]...``; ``None`` where the path does not exist."""

    def get(doc: Mapping[str, Any]) -> Any:
        node: Any = doc
        for key in path:
            if isinstance(node, Mapping) and key in node:
                node = node[key]
            elif isinstance(node, list) and isinstance(key, int) and -len(node) <= key < len(node):
                node = node[key]
            else:
                return None
        return node

    return get


def angle_row(angle: float, method: str, key: str) -> Getter:
    """The registration benchmark's ``by_angle`` row of ``angle``, ``method``'s ``key``."""

    def get(doc: Mapping[str, Any]) -> Any:
        for row in doc.get("by_angle") or []:
            if isinstance(row, Mapping) and row.get("angle_deg") == angle:
                return at(method, key)(row)
        return None

    return get


def angle_spread(angle: float, method: str, key: str) -> Getter:
    return angle_row(angle, method, f"{key}_spread")


@dataclass(frozen=True)
class Figure:
    """One row: ``value`` and ``baseline`` read from a benchmark's JSON (one error model's
    document for an accuracy benchmark), ``target`` as ``(op, bound)`` with ``op`` one of
    ``<``, ``<=``, ``>``, ``>=``, ``==`` (``None``: reported, no target). ``spread`` reads the
    figure's per-seed spread (default: the value's path with ``_spread``, where given).
    ``judge="max"`` holds the target against the largest per-seed (or per-run) value instead
    of the median, ``judge="worst"`` against the worst one for the target's direction (the
    largest for ``<``/``<=``, the smallest for ``>``/``>=``)."""

    label: str
    value: Getter
    baseline: Getter | None = None
    target: tuple[str, float] | None = None
    unit: str = ""
    spread: Getter | None = None
    digits: int = 1
    #: Which per-seed figure the target judges: the median over the seeds, or (for counts
    #: of events that must never happen, such as swaps, and for targets every run must
    #: meet) the worst seed or run.
    judge: str = "median"


_OPS: Final[dict[str, Callable[[float, float], bool]]] = {
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
    "==": lambda a, b: a == b,
}


def _registration() -> list[Figure]:
    rows = []
    for angle in (0.0, 45.0, 90.0, 135.0, 180.0):
        a = f"{angle:.0f}°"
        rows += [
            Figure(
                f"ours, {a}: position error, median",
                angle_row(angle, "ours", "pos_err_mm_median"),
                angle_row(angle, "neck_icp", "pos_err_mm_median"),
                ("<", 5.0), "mm", angle_spread(angle, "ours", "pos_err_mm_median"),
            ),
            Figure(
                f"ours, {a}: position error, max",
                angle_row(angle, "ours", "pos_err_mm_max"),
                angle_row(angle, "neck_icp", "pos_err_mm_max"),
                ("<", 15.0), "mm", angle_spread(angle, "ours", "pos_err_mm_max"),
            ),
            Figure(
                f"ours, {a}: pitch error, max",
                angle_row(angle, "ours", "pitch_err_deg_max"),
                angle_row(angle, "neck_icp", "pitch_err_deg_max"),
                ("<", 1.5), "°", angle_spread(angle, "ours", "pitch_err_deg_max"), 2,
            ),
            Figure(
                f"ours on truth clocks (ablation), {a}: position error, median",
                angle_row(angle, "ours_truth_clocks", "pos_err_mm_median"),
                None, None, "mm",
                angle_spread(angle, "ours_truth_clocks", "pos_err_mm_median"),
            ),
            # The ceiling: the best rigid fit of the observations themselves (true clocks,
            # true left/right); a camera's depth-scale error moves it with no rigid fix.
            Figure(
                f"oracle, best rigid fit of all joints, {a}: position error, median",
                angle_row(angle, "oracle_all_joints", "pos_err_mm_median"),
                None, None, "mm",
                angle_spread(angle, "oracle_all_joints", "pos_err_mm_median"),
            ),
        ]  # fmt: skip
    rows.append(
        Figure(
            "share of registrations whose true rotation and camera-origin errors lie inside "
            "the reported 95 % interval",
            at("coverage_of_interval"), None, (">=", 0.9), digits=2,
        )
    )  # fmt: skip
    rows.append(
        Figure(
            "one pairwise registration (median)",
            at("seconds_per_pair_median"),
            None,
            ("<", 1.0),
            "s",
            digits=2,
        )
    )
    return rows


def _ergonomics() -> list[Figure]:
    rows = [
        Figure(
            "all methods on one hour of 30 Hz frames",
            at("seconds_per_hour"),
            at("baseline_seconds_per_hour"),
            ("<", 3.0),
            "s",
            digits=2,
        )
    ]
    for method in ("rula", "reba", "owas"):
        rows.append(
            Figure(
                f"{method.upper()} action level agreement, fused (baseline: best single camera)",
                at("methods", method, "fused", "agreement"),
                at("methods", method, "best_single", "agreement"),
                (">=", 0.97),
                digits=3,
            )
        )
        rows.append(
            Figure(
                f"{method.upper()} agreement, fused, truth with the entered wrist (variant)",
                at("agreement", "methods_entered_wrist", method, "fused", "agreement"),
                None,
                None,
                digits=3,
            )
        )
    return rows


def median_of(*path: str | int) -> Getter:
    """The ``median`` of the per-seed spread at ``path`` (the sheet benchmark's documents hold
    spreads as their leaves)."""
    return at(*path, "median")


def _sheets() -> list[Figure]:
    rows = []
    for label, path, target in (
        ("action level agreement per task", ("action_level_agreement",), (">=", 0.95)),
        ("time share per RULA score, MAE", ("time_share_mae_pp", "rula"), ("<=", 5.0)),
        ("time share per REBA score, MAE", ("time_share_mae_pp", "reba"), ("<=", 5.0)),
        ("critical postures: recall", ("critical_recall",), (">=", 0.95)),
        ("critical postures: precision", ("critical_precision",), (">=", 0.9)),
        ("critical postures: holding-time error", ("holding_time_error_s",), None),
        ("EAWS posture points, absolute error", ("eaws_posture_points_error", "absolute"), None),
        ("frame-level RULA agreement (secondary)", ("frame_agreement", "rula"), None),
        ("frame-level REBA agreement (secondary)", ("frame_agreement", "reba"), None),
        ("share of task time no sensor observed", ("unobserved_share",), None),
    ):
        unit = "pp" if "MAE" in label else ("s" if "time error" in label else "")
        rows.append(
            Figure(
                f"fused: {label} (baseline: best single camera)",
                median_of("fused", *path),
                median_of("best_single", *path),
                target,
                unit,
                at("fused", *path),
                digits=1 if unit else 3,
            )
        )
    for label, key in (
        ("static test: RULA grand score agreement, fused", "rula_grand_agreement"),
        ("static test: RULA kappa, fused", "rula_kappa"),
        ("static test: REBA agreement, fused", "reba_agreement"),
    ):
        rows.append(
            Figure(
                label,
                median_of("static", "fused", key),
                median_of("static", "one_camera", key),
                (">=", 0.97) if key == "rula_grand_agreement" else None,
                spread=at("static", "fused", key),
                digits=3,
            )
        )
    return rows


def _fusion() -> list[Figure]:
    rows = []
    for method in ("ours", "ours_causal", "paper", "average"):
        rows.append(
            Figure(
                f"{method}: MPJPE, one worker (baseline: best fixed camera)",
                at("methods", method, "mpjpe_mm"),
                at("methods", "best_fixed", "mpjpe_mm"),
                None,
                "mm",
            )
        )
    rows += [
        Figure("ours: MPJPE / best fixed camera, one worker",
               lambda d: _ratio(at("methods", "ours", "mpjpe_mm")(d),
                                at("methods", "best_fixed", "mpjpe_mm")(d)),
               None, ("<=", 0.7), digits=2),
        Figure("ours: body coverage (21 joints within 100 mm), one worker",
               at("methods", "ours", "coverage_body"),
               at("methods", "ours_causal", "coverage_body"), (">=", 0.95), digits=3),
        Figure("ours: body coverage where every body joint is in some view, one worker",
               at("methods", "ours", "coverage_body_seen"),
               at("methods", "ours_causal", "coverage_body_seen"), (">=", 0.95), digits=3),
        Figure("oracle: body coverage, the smoother's gaps bridged from the truth at their "
               "ends, one worker (baseline: ours without bridging)",
               at("methods", "oracle_bridge_truth", "coverage_body"),
               at("methods", "ours_unbridged", "coverage_body"), None, digits=3),
        Figure("oracle: body coverage, the smoother's gaps at their truth (the ceiling of "
               "bridging), one worker (baseline: ours without bridging)",
               at("methods", "oracle_fill_truth", "coverage_body"),
               at("methods", "ours_unbridged", "coverage_body"), None, digits=3),
        Figure("ours: coverage (all 25 joints), one worker", at("methods", "ours", "coverage"),
               at("methods", "ours_causal", "coverage"), None, digits=3),
        Figure("ours: left/right swaps, two workers (every seed)",
               at("two_workers", "ours", "lr_swaps"), None, ("==", 0.0), digits=0,
               judge="max"),
        Figure("ours: id switches, two workers (every seed)",
               at("two_workers", "ours", "id_switches"), None, ("==", 0.0), digits=0,
               judge="max"),
        *(Figure(f"ours: bone-length SD within a person, largest bone, {who.replace('_', ' ')} "
                 "(every seed; baseline: ours_causal)",
                 at("bone_sd_mm_max", who, "ours"), at("bone_sd_mm_max", who, "ours_causal"),
                 ("<", 5.0), "mm", judge="max")
          for who in ("one_worker", "two_workers")),
        Figure("offline fusion, 6 sensors x 1 person (CPU s per hour; baseline tick by tick)",
               at("offline_seconds_per_hour", "6_sensors_1_person"),
               at("offline_seconds_per_hour", "tick_by_tick", "6_sensors_1_person"),
               ("<", 60.0), "s", digits=0),
        Figure("offline fusion, 6 sensors x 2 persons (CPU s per hour; baseline tick by tick)",
               at("offline_seconds_per_hour", "6_sensors_2_persons"),
               at("offline_seconds_per_hour", "tick_by_tick", "6_sensors_2_persons"),
               ("<", 60.0), "s", digits=0),
        Figure("tick, 6 sensors x 1 person (CPU, median)",
               at("timing", "us_per_tick_median", "6_sensors_1_person"), None,
               ("<", 1000.0), "µs", digits=0),
        Figure("tick, 10 sensors x 6 persons (CPU, median)",
               at("timing", "us_per_tick_median", "10_sensors_6_persons"), None,
               ("<", 5000.0), "µs", digits=0),
    ]  # fmt: skip
    return rows


def _ratio(a: Any, b: Any) -> float | None:
    x, y = _number(a), _number(b)
    return x / y if x is not None and y is not None and y > 0 else None


def _worst(rows: Any, key: str) -> float | None:
    """The largest ``key`` over a list of per-pair rows (``None`` when any lacks it)."""
    if not isinstance(rows, list) or not rows:
        return None
    xs = [_number(r.get(key)) if isinstance(r, Mapping) else None for r in rows]
    return None if any(x is None for x in xs) else max(x for x in xs if x is not None)


def _simulator_within(doc: Mapping[str, Any]) -> Any:
    rows = doc.get("rows")
    if not rows:
        return None
    return sum(1 for r in rows if r.get("within_1.5x")) / len(rows)


#: What each benchmark's table shows (module docstring).
def _services() -> list[Figure]:
    """A series of runs (``--sensors 6 --sensors 10 --runs 3``): each figure's median over the
    runs with its min-max, the target held by the worst run; a single run's JSON (no
    ``by_sensors``) fills the 6-sensor rows from its top level."""

    def per_count(n: int, key: str) -> Getter:
        def get(doc: Mapping[str, Any]) -> Any:
            runs = at("by_sensors", str(n), key)(doc)
            if runs is not None:
                return runs
            return doc.get(key) if n == 6 and "by_sensors" not in doc else None

        return get

    rows = []
    for n, bound in ((6, 50.0), (10, 60.0)):
        rows += [
            Figure(
                f"fused latency p99, {n} sensors (every run)",
                per_count(n, "latency_ms_p99"),
                per_count(n, "sensor_latency_ms_p99"),
                ("<", bound),
                "ms",
                judge="worst",
            ),
            Figure(
                f"frames lost, {n} sensors (every run)",
                per_count(n, "frames_lost_share"),
                None,
                ("<=", 0.001),
                digits=4,
                judge="worst",
            ),
        ]
    rows += [
        Figure(
            "recovery after a sensor fault, 6 sensors (every run)",
            per_count(6, "fault_recovery_s"),
            None,
            ("<", 1.0),
            "s",
            digits=2,
            judge="worst",
        ),
        Figure(
            "runs in which the fusion service did not recover from the fault",
            lambda d: (
                sum(at("by_sensors", str(n), "not_recovered")(d) or 0 for n in (6, 10))
                if "by_sensors" in d
                else int(d.get("fault_recovery_s", 0) is None)
            ),
            None,
            ("==", 0),
            digits=0,
        ),
        Figure(
            "fusion service CPU (share of a core), 6 sensors (every run)",
            per_count(6, "cpu_share_fusion"),
            None,
            ("<", 0.5),
            digits=2,
            judge="worst",
        ),
        Figure(
            "fused rate, 6 sensors (every run)",
            per_count(6, "fused_hz"),
            None,
            (">=", 29.5),
            "Hz",
            judge="worst",
        ),
        Figure(
            "machine: CPU time stolen by other virtual machines, 6 sensors",
            per_count(6, "machine_steal_share"),
            None,
            digits=3,
        ),
        Figure(
            "machine: CPU time stolen by other virtual machines, 10 sensors",
            per_count(10, "machine_steal_share"),
            None,
            digits=3,
        ),
    ]
    return rows  # fmt: skip


SPECS: Final[dict[str, list[Figure]]] = {
    "recording": [
        Figure("read a ten-minute six-sensor recording", at("read_s"), at("npz_read_s"),
               ("<", 2.0), "s", digits=3),
        Figure("write it", at("write_s"), at("npz_write_s"), None, "s", digits=3),
    ],
    "simulator": [
        Figure("share of realism figures within 1.5x of the real recordings",
               _simulator_within, None, None, digits=2),
    ],
    "registration": _registration(),
    "registration-real": [
        Figure("worst joint residual / all-joint oracle over the real pairs",
               at("worst_ratio"), at("configs", "previous default (baseline)", "worst_ratio"),
               ("<=", 1.2), digits=2),
        Figure("worst rotation error against the oracle",
               lambda d: _worst(at("pairs")(d), "rotation_error_deg"),
               lambda d: _worst(at("configs", "previous default (baseline)", "pairs")(d),
                                "rotation_error_deg"),
               ("<=", 2.0), "°", digits=2),
        Figure("worst camera-origin error against the oracle",
               at("configs", "default", "worst_baseline_error_mm"),
               at("configs", "previous default (baseline)", "worst_baseline_error_mm"),
               ("<=", 50.0), "mm", digits=0),
        Figure("share of pairs whose oracle lies inside the reported 95 % interval",
               at("coverage_of_interval"), None, (">=", 0.9), digits=2),
    ],
    "fusion": _fusion(),
    "services": _services(),
    "export": [
        Figure("format one 20-joint DTrack frame", at("format_dtrack_us"),
               at("naive_baseline_us"), ("<", 100.0), "µs"),
        Figure("BVH round trip, Tracked joints: median (baseline: the 25-joint file, one "
               "rotation per joint)", at("bvh_round_trip", "tracked", "median_mm"),
               at("bvh_round_trip", "baseline_kinect_joints_tracked", "median_mm"),
               ("<", 5.0), "mm", digits=3),
        Figure("BVH round trip, Tracked joints: p95",
               at("bvh_round_trip", "tracked", "p95_mm"),
               at("bvh_round_trip", "baseline_kinect_joints_tracked", "p95_mm"),
               ("<", 15.0), "mm", digits=3),
    ],
    "ergonomics": _ergonomics(),
    "sheets": _sheets(),
    "web": [
        Figure("page p95, 10,000 sessions", at("page_ms_p95"), at("baseline", "page_ms_p95"),
               ("<", 100.0), "ms"),
        Figure("API p95, 10,000 sessions", at("api_ms_p95"), at("baseline", "api_ms_p95"),
               ("<", 100.0), "ms"),
        Figure("PDF sheet", at("pdf_seconds"), at("baseline", "pdf_seconds"), ("<", 3.0), "s",
               digits=2),
    ],
}  # fmt: skip


def _is_spread(v: Any) -> bool:
    return isinstance(v, Mapping) and "median" in v and "per_seed" in v


def _number(v: Any) -> float | None:
    if _is_spread(v):  # a per-seed spread stands for its median
        v = v["median"]
    if isinstance(v, bool):
        return float(v)
    if isinstance(v, int | float) and math.isfinite(v):
        return float(v)
    return None


def _fmt(v: Any, f: Figure) -> str:
    x = _number(v)
    if x is None:
        return "-"
    return f"{x:.{f.digits}f}" + (f" {f.unit}" if f.unit else "")


def _with_spread(doc: Mapping[str, Any], f: Figure) -> str:
    value = f.value(doc)
    shown = _fmt(value, f)
    s = f.spread(doc) if f.spread is not None else (value if _is_spread(value) else None)
    if isinstance(s, Mapping):
        lo, hi = _number(s.get("min")), _number(s.get("max"))
        per = s.get("per_seed")
        if lo is not None and hi is not None and isinstance(per, list) and len(per) > 1:
            shown += f" [{lo:.{f.digits}f}-{hi:.{f.digits}f}]"
    return shown


def _met(values: Sequence[Any], f: Figure) -> str:
    if f.target is None:
        return ""
    op, bound = f.target
    if f.judge in ("max", "worst"):
        end = "min" if f.judge == "worst" and op in (">", ">=") else "max"
        values = [v[end] if _is_spread(v) else v for v in values]
    xs = [_number(v) for v in values]
    if not xs or any(x is None for x in xs):
        return "not measured"
    ok = all(_OPS[op](x, bound) for x in xs if x is not None)
    return "**met**" if ok else "**not met**"


class _ChainMap(dict[str, Any]):
    """One error model's document, with the run's top-level keys it lacks."""

    def __init__(self, first: Mapping[str, Any], rest: Mapping[str, Any]) -> None:
        super().__init__({**rest, **first})


def _model_docs(doc: Mapping[str, Any]) -> dict[str, Mapping[str, Any]]:
    """One document per error model (``{"value": doc}`` for a benchmark without models)."""
    models = doc.get("error_models")
    by_model = doc.get("by_error_model")
    if isinstance(models, list) and isinstance(by_model, Mapping):
        # A figure measured once for the run (a timing) stands at the top level only: each
        # error model's column falls back to it.
        out: dict[str, Mapping[str, Any]] = {}
        for m in models:
            if m not in by_model:
                continue
            # A part of the run with its own per-model documents (the sheet benchmark's
            # static test) gives each model's column its own part, not the pooled one.
            own = {
                k: v["by_error_model"][m]
                for k, v in doc.items()
                if isinstance(v, Mapping)
                and isinstance(v.get("by_error_model"), Mapping)
                and m in v["by_error_model"]
            }
            out[str(m)] = _ChainMap({**by_model[m], **own}, doc)
        return out
    return {"value": doc}


def verdicts(name: str, doc: Mapping[str, Any] | None) -> list[tuple[str, str]]:
    """``(label, verdict)`` of every figure of ``name`` with a target: "**met**",
    "**not met**" or "not measured"."""
    if doc is None:
        return [(f.label, "not measured") for f in SPECS.get(name, []) if f.target]
    docs = _model_docs(doc)
    return [
        (f.label, _met([f.value(d) for d in docs.values()], f))
        for f in SPECS.get(name, [])
        if f.target
    ]


def summary(docs: Mapping[str, Mapping[str, Any] | None]) -> list[str]:
    """The page's first table: per benchmark, how many targets are met, and which are not."""
    lines = [
        "## Targets at a glance",
        "",
        "| benchmark | met | not met | not measured |",
        "|---|---|---|---|",
    ]
    for name in BENCHMARKS:
        v = verdicts(name, docs.get(name))
        if not v:
            continue
        met = sum(1 for _, x in v if x == "**met**")
        missed = [label for label, x in v if x == "**not met**"]
        unmeasured = sum(1 for _, x in v if x == "not measured")
        lines.append(
            f"| {name} | {met} of {len(v)} | {'; '.join(missed) if missed else '-'} "
            f"| {unmeasured or '-'} |"
        )
    return [*lines, ""]


def table(name: str, doc: Mapping[str, Any] | None) -> list[str]:
    """The markdown lines of one benchmark's section."""
    lines = [f"## {name.capitalize()} (`ergotrack bench {name}`)", ""]
    if doc is None:
        return [*lines, "Not run: no JSON in this run.", ""]
    docs = _model_docs(doc)
    if len(docs) > 1 or "value" not in docs:
        seeds = ", ".join(str(s) for s in doc.get("seeds", []))
        lines += [
            f"Seeds {seeds}; each value the median over the seeds [min-max]; one column per "
            "error model of the simulator; a target is met when every model meets it.",
            "",
        ]
    head = ["figure", *docs, "baseline (same run)", "target", "met"]
    lines += ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for f in SPECS.get(name, []):
        values = [f.value(d) for d in docs.values()]
        first = next(iter(docs.values()))
        base = _fmt(f.baseline(first), f) if f.baseline is not None else ""
        target = f"{f.target[0]} {f.target[1]:g}{f.unit and ' ' + f.unit}" if f.target else ""
        cells = [f.label, *(_with_spread(d, f) for d in docs.values()), base, target]
        lines.append("| " + " | ".join([*cells, _met(values, f)]) + " |")
    return [*lines, ""]


_RUN_KEYS: Final[tuple[str, ...]] = ("command", "commit", "date", "machine")


def _run_lines(run: Mapping[str, Any]) -> list[str]:
    """The bullet lines that say where figures came from."""
    # The folder is the runner's own path: the page shows the command any user can type.
    command = re.sub(r"--json \S+", "--json DIR", str(run.get("command", "ergotrack bench all")))
    return [
        f"* command: `{command}`",
        f"* commit: {run.get('commit', 'unknown')}",
        f"* date: {run.get('date', 'unknown')}",
        f"* machine: {run.get('machine', 'unknown')}",
        f"* load (1 min) before / after: {run.get('load_before', '?')} / "
        f"{run.get('load_after', '?')}",
    ]


def _read(path: Path) -> Any:
    return json.loads(path.read_text(encoding="utf-8")) if path.exists() else None


def render(json_dir: Path) -> str:
    """The page from ``json_dir``: ``<benchmark>.json``, each with its run's facts in
    ``<benchmark>.run.json``, and ``run.json`` (the facts of the folder's last run, used for a
    benchmark without its own).

    When every table comes from one run, the run's facts head the page; otherwise each table
    says which command, commit, date and load it came from."""
    run = _read(json_dir / "run.json") or {}
    docs = {name: _read(json_dir / f"{name}.json") for name in BENCHMARKS}
    runs: dict[str, Mapping[str, Any]] = {}
    for name, doc in docs.items():
        own = _read(json_dir / f"{name}.run.json")
        if own is None:
            own = dict(run)
            if name in (run.get("failed") or {}):
                own["failed"] = run["failed"][name]
            elif "failed" in own:
                del own["failed"]
        if doc is not None or "failed" in own:
            runs[name] = own
    distinct = {tuple(str(r.get(k)) for k in _RUN_KEYS) for r in runs.values()}
    one_run = len(distinct) <= 1
    lines = [
        "# Benchmarks",
        "",
        "Generated by `ergotrack bench page` from the JSON of `ergotrack bench all`;",
        "do not edit by hand (earlier runs: `git log -p docs/benchmarks.md`). Definitions:",
        "each benchmark's module docstring.",
        "",
    ]
    if one_run:
        lines += [*_run_lines(next(iter(runs.values()), run)), ""]
    else:
        lines += [
            "The tables come from several runs of that command (each table says which); a "
            "timing is only comparable with the baseline beside it.",
            "",
        ]
    lines += summary(docs)
    for name in BENCHMARKS:
        doc = docs[name]
        section = table(name, doc)
        own = runs.get(name)
        if own is not None and not one_run:
            section[2:2] = [*_run_lines(own), ""]
        lines += section
        if own is not None and "failed" in own:
            lines += [f"The run failed: {own['failed']}", ""]
    return "\n".join(lines).rstrip() + "\n"
