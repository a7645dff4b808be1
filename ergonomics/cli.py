"""``ergotrack analyze REC [--station FILE] [--methods rula,reba,...] [--json FILE]
[--sensor ID] [--person ID | --truth-person NAME] [--start S] [--end S] [--postures DIR]``.

The command is a thin shell around :func:`ergonomics.analysis.analyze_series`: it loads the
skeleton series (:func:`load_series`), the station file, runs the analysis, prints a rich
summary and writes everything as JSON. The root CLI registers :data:`app`.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from tracking.body import JointSeries
from tracking.conventions import NS_PER_S
from tracking.errors import ErgotrackError, ValidationError

# The analysis (scipy) loads when a command runs, not for ``ergotrack --help``.
if TYPE_CHECKING:
    from ergonomics.analysis import Analysis
    from tracking.recording import Recording, SensorStream
#: Sensor id of a fused recording (world frame), as ``tracking.fusion`` writes it.
FUSION_SENSOR_ID = "fusion"

app = typer.Typer(help="Ergonomic assessment of tracked skeletons.", no_args_is_help=True)


@dataclass(frozen=True)
class LoadedSeries:
    """The series to analyse and its vertical: ``up`` (unit vector) and ``floor_offset_m`` so
    that a point's height above the floor is ``p @ up + floor_offset_m``; ``frame`` says
    where they came from."""

    series: JointSeries
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    floor_offset_m: float = 0.0
    frame: str = "world (+y up, floor y = 0)"


def _camera_floor(
    stream: SensorStream, path: Path
) -> tuple[tuple[float, float, float], float] | None:
    """The median floor clip plane of a camera-space stream, normalised (``None``: none)."""
    planes = stream.floor_plane[np.isfinite(stream.floor_plane).all(axis=1)]
    if planes.shape[0] == 0:
        return None
    plane = np.median(planes, axis=0)
    norm = float(np.linalg.norm(plane[:3]))
    if not norm > 0:
        raise ValidationError(f"{path}: sensor {stream.sensor_id!r}: degenerate floor plane")
    a, b, c, d = (plane / norm).tolist()
    return (a, b, c), d


def _truth_person(
    rec: Recording,
    person: str,
    path: Path,
    sensor: str | None,
    start_s: float | None,
    end_s: float | None,
) -> LoadedSeries:
    """The ground truth of ``person`` (asked for by ``--truth-person``, scoring only)."""
    if rec.truth is None or person not in rec.truth.persons:
        known = ", ".join(rec.truth.persons) if rec.truth is not None else "none"
        raise ValidationError(
            f"{path}: --truth-person {person!r} is not a ground-truth person of the recording "
            f"(known: {known})"
        )
    truth = rec.truth.persons[person]
    first = [int(s.timestamp_ns[0]) for s in rec.streams.values() if s.n_frames]
    t0 = min(first) if sensor is None and first else int(truth.timestamp_ns[0])
    return LoadedSeries(_window(truth, t0, start_s, end_s, path), frame="world (ground truth)")


def load_series(
    path: Path,
    *,
    sensor: str | None = None,
    person: str | None = None,
    truth_person: str | None = None,
    start_s: float | None = None,
    end_s: float | None = None,
) -> LoadedSeries:
    """The skeleton series to analyse from ``path`` and its vertical.

    ``.npz`` files hold ``timestamp_ns``, ``positions``, ``states`` (and optionally
    ``orientations``) arrays in the world frame (+y up). Anything else is read with
    ``tracking.recording.read_recording``: the body of ``sensor`` (default: the only sensor, or
    every sensor) with tracking id ``person`` (a number; default: the longest track), or, for
    scoring against the simulator, the ground truth of ``truth_person``. The fused sensor
    ``fusion`` and ground truth are in the world frame; a camera's stream uses its floor clip
    plane.
    ``start_s``/``end_s`` cut a window, in seconds from the recording's first frame.
    """
    if path.suffix == ".npz":
        with np.load(path) as data:
            missing = {"timestamp_ns", "positions", "states"} - set(data.files)
            if missing:
                raise ValidationError(f"{path}: missing array(s) {', '.join(sorted(missing))}")
            series = JointSeries.from_positions(
                data["timestamp_ns"],
                data["positions"],
                data["states"],
                data["orientations"] if "orientations" in data.files else None,
            )
        return LoadedSeries(_window(series, int(series.timestamp_ns[0]), start_s, end_s, path))
    from tracking.recording import read_recording

    rec = read_recording(path)
    if sensor is not None and sensor not in rec.streams:
        raise ValidationError(f"{path}: no sensor {sensor!r}; sensors: {', '.join(rec.streams)}")
    if truth_person is not None:
        if person is not None:
            raise ValidationError("give --person (a tracking id) or --truth-person, not both")
        return _truth_person(rec, truth_person, path, sensor, start_s, end_s)
    if person is not None and not person.isdigit():
        raise ValidationError(
            f"{path}: --person {person!r} is not a tracking id (a number); a simulated "
            f"person's ground truth is --truth-person {person}"
        )
    streams = [rec.streams[sensor]] if sensor is not None else list(rec.streams.values())
    candidates = [
        (stream, tid, track)
        for stream in streams
        for tid, track in stream.tracks().items()
        if person is None or tid == int(person)
    ]
    if not candidates:
        what = f"no body with tracking id {person}" if person is not None else "no skeleton tracks"
        raise ValidationError(f"{path}: {what} in the recording")
    stream, _, track = max(candidates, key=lambda c: len(c[2]))
    series = _window(track, int(stream.timestamp_ns[0]), start_s, end_s, path)
    if stream.sensor_id == FUSION_SENSOR_ID:
        return LoadedSeries(series, frame="world (fused)")
    floor = _camera_floor(stream, path)
    if floor is not None:
        up, d = floor
        return LoadedSeries(series, up, d, f"camera space of {stream.sensor_id} (floor clip plane)")
    from ergonomics.angles.body import masked_positions  # scipy: loaded when it runs
    from ergonomics.angles.vertical import estimate_up

    est = estimate_up(masked_positions(series))
    if isinstance(est, str):
        raise ValidationError(
            f"{path}: sensor {stream.sensor_id!r} is in camera space with no floor plane, and "
            f"the skeleton gives no vertical ({est}); fuse the recording (ergotrack fuse) or "
            "analyse a sensor with a floor plane"
        )
    ux, uy, uz = (float(v) for v in est.up)
    return LoadedSeries(
        series, (ux, uy, uz), est.floor_offset_m,
        f"camera space of {stream.sensor_id} (no floor plane: up from the skeleton's standing "
        f"frames, +-{est.ci95_deg:.1f} deg)",
    )  # fmt: skip


def _window(
    series: JointSeries, t0_ns: int, start_s: float | None, end_s: float | None, path: Path
) -> JointSeries:
    """Frames of ``series`` in ``[start_s, end_s)`` seconds after ``t0_ns``."""
    if start_s is None and end_s is None:
        return series
    t = (series.timestamp_ns - t0_ns) / NS_PER_S
    lo = -np.inf if start_s is None else start_s
    hi = np.inf if end_s is None else end_s
    if not lo < hi:
        raise ValidationError(f"--start {start_s} must be before --end {end_s}")
    keep = np.flatnonzero((t >= lo) & (t < hi))
    if keep.size == 0:
        raise ValidationError(
            f"{path}: no frames between {start_s} and {end_s} s; the track covers "
            f"{t[0]:.2f} to {t[-1]:.2f} s"
        )
    return series.slice(int(keep[0]), int(keep[-1]) + 1)


def print_summary(result: Analysis, console: Console) -> None:
    """Per-task shares of the worst action levels, EAWS, lifts, reach and critical intervals."""
    table = Table(
        title=f"{result.station.name}: {len(result.angles)} frames, {result.duration_s:.1f} s"
    )
    table.add_column("task")
    table.add_column("method")
    table.add_column("time per level")
    table.add_column("worst sustained")
    for summary in result.summaries:
        for name, m in summary.methods.items():
            shares = ", ".join(f"{k.split(':')[0]}: {v:.0%}" for k, v in m.share_by_level.items())
            worst = m.worst_sustained
            w = f"{worst.level:g} at {worst.start_s:.1f}-{worst.end_s:.1f} s" if worst else "-"
            table.add_row(summary.task.name, name, shares or "no data", w)
    console.print(table)
    if result.eaws is not None:
        e = result.eaws
        console.print(
            f"EAWS whole body {e.whole_body:.1f}, upper limbs {e.upper_limbs.value:.1f}: "
            f"[bold]{e.colour}[/bold]"
        )
    for lift in result.lifts:
        li = lift.rnle.li if lift.rnle is not None else None
        console.print(
            f"lift {lift.name}: LI {li if li is None else f'{li:.2f}'}, "
            f"EAWS load points {lift.eaws_load_points.value:.1f} ({lift.note})"
        )
    for r in result.reach:
        who = ", ".join(p.label for p in r.population if not p.reached) or "none"
        console.print(
            f"target {r.target}: {'reached' if r.reached else 'NOT reached'} "
            f"(closest {r.closest_m:.3f} m at {r.time_s:.1f} s); would not reach: {who}"
        )
    for p in result.postures:
        sc = ", ".join(f"{k} {v:g}" for k, v in p.scores.items() if np.isfinite(v))
        console.print(
            f"posture {p.name} (frame {p.source['frame']}, {p.source['time_s']:.1f} s): "
            f"{p.description}; scores: {sc}"
        )
    if result.vertical is not None:
        v = result.vertical
        check = (
            f"the skeleton's standing vertical is {v.angle_deg:.1f} deg from it"
            if v.angle_deg is not None
            else f"not checked against the skeleton: {v.reason}"
        )
        console.print(f"vertical: {v.source}; {check}")
        for w in v.warnings:
            console.print(f"[bold red]warning:[/] {w}")
    console.print(f"{len(result.critical)} critical interval(s)")
    for c in result.critical[:10]:
        console.print(
            f"  {c.method} {c.item}: {c.start_s:.1f}-{c.end_s:.1f} s "
            f"(limit {c.limit:g} {c.limit_unit}, key frame {c.key_frame})"
        )


def analyze(
    rec: Path,
    station: Path | None = None,
    methods: str = "all",
    json_out: Path | None = None,
    *,
    sensor: str | None = None,
    person: str | None = None,
    truth_person: str | None = None,
    start_s: float | None = None,
    end_s: float | None = None,
    postures_dir: Path | None = None,
    console: Console | None = None,
) -> Analysis:
    """Load, analyse, print and (optionally) write JSON and the captured reference postures;
    the function behind the command."""
    from ergonomics.analysis import analyze_series
    from ergonomics.inputs import StationInput, load_station
    from ergonomics.scoring import check_methods

    names = check_methods([m for m in methods.split(",")])
    st = load_station(station) if station is not None else StationInput()
    loaded = load_series(
        rec, sensor=sensor, person=person, truth_person=truth_person, start_s=start_s,
        end_s=end_s,
    )  # fmt: skip
    result = analyze_series(
        loaded.series, st, methods=names, up=loaded.up, floor_offset_m=loaded.floor_offset_m,
        up_source=loaded.frame,
    )  # fmt: skip
    out = console or Console()
    out.print(f"skeleton: {len(loaded.series)} frames, {loaded.frame}")
    print_summary(result, out)
    if json_out is not None:
        json_out.write_text(json.dumps(result.to_dict(), allow_nan=False), encoding="utf-8")
    if postures_dir is not None:
        postures_dir.mkdir(parents=True, exist_ok=True)
        for p in result.postures:
            name = "".join(c if c.isalnum() or c in "-_" else "-" for c in p.name)
            (postures_dir / f"{name}.json").write_text(p.to_json(), encoding="utf-8")
    return result


@app.command("analyze")
def analyze_command(
    rec: Path = typer.Argument(
        ..., help="Recording, or an .npz with timestamp_ns/positions/states."
    ),
    station: Path | None = typer.Option(None, "--station", help="Station/task data (TOML)."),
    methods: str = typer.Option(
        "all", "--methods", help="Comma-separated: rula,reba,owas,eaws,iso11226,en1005_4,niosh."
    ),
    json_out: Path | None = typer.Option(None, "--json", help="Write every result as JSON here."),
    sensor: str | None = typer.Option(
        None, "--sensor", help="Sensor of the recording (e.g. fusion, kinect-1)."
    ),
    person: str | None = typer.Option(
        None, "--person", help="Tracking id (the fused person id; default: the longest track)."
    ),
    truth_person: str | None = typer.Option(
        None,
        "--truth-person",
        help="Analyse a simulated recording's ground truth of this person (for scoring).",
    ),
    start_s: float | None = typer.Option(
        None, "--start", help="Window start, s from the recording's first frame."
    ),
    end_s: float | None = typer.Option(
        None, "--end", help="Window end, s from the recording's first frame."
    ),
    postures_dir: Path | None = typer.Option(
        None, "--postures", help="Write each captured [[posture]] as NAME.json here."
    ),
) -> None:
    """Analyse a recording with the ergonomics methods and print a summary."""
    try:
        analyze(
            rec,
            station,
            methods,
            json_out,
            sensor=sensor,
            person=person,
            truth_person=truth_person,
            start_s=start_s,
            end_s=end_s,
            postures_dir=postures_dir,
        )
    except ErgotrackError as exc:
        typer.echo(f"error: {exc}", err=True)
        raise typer.Exit(code=2) from exc


@app.callback()
def main() -> None:
    """Ergonomics commands."""
