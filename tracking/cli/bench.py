"""``ergotrack bench ...``: every benchmark measures its baseline in the same run, prints a
table and writes JSON (``--json FILE``). Each benchmark module is imported only when run."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, Any

import typer

from tracking.cli._console import console
from tracking.cli._errors import cli_errors
from tracking.errors import ValidationError

app = typer.Typer(help="Speed and accuracy benchmarks (tables and JSON).", no_args_is_help=True)

JsonOption = Annotated[Path | None, typer.Option("--json", help="Write the figures as JSON here.")]


@app.command("recording")
@cli_errors
def recording(json_path: JsonOption = None) -> None:
    """Write and read a ten-minute six-sensor recording, against numpy's .npz."""
    from rich.table import Table

    from tracking.recording.bench import run, to_dict

    result = run()
    table = Table(title=f"recording: {result.frames} frames, {result.megabytes:.0f} MB")
    for col in ("format", "write s", "read s"):
        table.add_column(col, justify="left" if col == "format" else "right")
    table.add_row(".etrec", f"{result.write_s:.3f}", f"{result.read_s:.3f}")
    table.add_row("numpy .npz (baseline)", f"{result.npz_write_s:.3f}", f"{result.npz_read_s:.3f}")
    console.print(table)
    if json_path is not None:
        json_path.write_text(json.dumps(to_dict(result), indent=2), encoding="utf-8")
        console.print(f"wrote {json_path}")


@app.command("simulator")
@cli_errors
def simulator(
    json_path: JsonOption = None,
    seconds: Annotated[float, typer.Option(help="Simulated seconds per scenario.")] = 60.0,
    seed: Annotated[int, typer.Option(help="Random seed.")] = 1,
) -> None:
    """The simulator against the real Kinect v2 recordings (jitter, states, bone lengths)."""
    from tracking.sim.cli import bench_simulator

    bench_simulator(json_path, seed=seed, seconds=seconds)


@app.command("ergonomics")
@cli_errors
def ergonomics(json_path: JsonOption = None) -> None:
    """Seconds to analyse one hour of 30 Hz frames with every method, against a per-frame loop."""
    from ergonomics.bench import report, run

    result = run()
    report(result, console)
    if json_path is not None:
        json_path.write_text(json.dumps(result.to_dict(), indent=2), encoding="utf-8")
        console.print(f"wrote {json_path}")


@app.command("registration")
@cli_errors
def registration(
    json_path: JsonOption = None,
    seeds: Annotated[
        str | None,
        typer.Option(help="Comma-separated seeds (default: the evaluation seeds)."),
    ] = None,
    error_model: Annotated[
        list[str] | None,
        typer.Option("--error-model", help="Error model(s) to run (default: every one)."),
    ] = None,
) -> None:
    """The paper's section 5 on the simulator (ours vs plain neck ICP) on estimated clocks,
    both error models, the evaluation seeds; chains; speed."""
    from tracking.evaluation import ERROR_MODELS, EVALUATION_SEEDS
    from tracking.registration.bench import bench_registration

    chosen = parse_seeds(seeds) if seeds is not None else EVALUATION_SEEDS
    models = tuple(error_model) if error_model else ERROR_MODELS
    bad = [m for m in models if m not in ERROR_MODELS]
    if bad:
        raise ValidationError(
            f"--error-model: unknown {bad[0]!r}; known: {', '.join(ERROR_MODELS)}"
        )
    bench_registration(chosen, json_path, error_models=models)


def parse_seeds(text: str) -> tuple[int, ...]:
    """``"9001,9002"`` as seeds; :class:`ValidationError` saying what was wrong."""
    try:
        out = tuple(int(s) for s in text.split(",") if s.strip())
    except ValueError:
        raise ValidationError(f"--seeds: expected comma-separated integers, got {text!r}") from None
    if not out or any(s < 0 for s in out):
        raise ValidationError(f"--seeds: expected non-negative integers, got {text!r}")
    return out


@app.command("registration-real")
@cli_errors
def registration_real(
    json_path: JsonOption = None,
    data: Annotated[
        Path | None,
        typer.Option(help="Folder of the real pairs (default: the shared azure-kinect-two-view)."),
    ] = None,
) -> None:
    """Registration on every real two-view pair against the all-joint rigid oracle: the
    default against the previous default (no step selection, no all-joint fit)."""
    from dataclasses import replace

    from tracking.registration.bench_real import DEFAULT_DATA, bench_registration_real
    from tracking.registration.pipeline import RegistrationConfig

    default = RegistrationConfig()
    configs = {
        "default": default,
        "previous default (baseline)": replace(
            default, select=False, all_joints=False, uncertainty=False
        ),
    }
    bench_registration_real(configs, json_path, data=data or DEFAULT_DATA)


@app.command("fusion")
@cli_errors
def fusion(
    json_path: JsonOption = None,
    seconds: Annotated[
        float, typer.Option(help="Simulated seconds (the benchmark's figures: 60).")
    ] = 60.0,
    seeds: Annotated[
        str | None,
        typer.Option(
            help="Comma-separated development seeds (0-99) for a quick run; the benchmark's "
            "figures use the evaluation seeds (the default)."
        ),
    ] = None,
    error_model: Annotated[
        str | None,
        typer.Option(help="Run one error model only (default: every one)."),
    ] = None,
) -> None:
    """Every fusion method against ground truth on workshop-6 (offline and causal ours),
    evaluation seeds and error models, offline seconds per hour and tick times."""
    from tracking.fusion.bench import bench_fusion

    if not seconds > 0:
        raise ValidationError(f"--seconds must be positive, got {seconds}")
    chosen: tuple[int, ...] | None = None
    if seeds is not None:
        try:
            chosen = tuple(int(x) for x in seeds.split(",") if x.strip())
        except ValueError:
            raise ValidationError(
                f"--seeds: expected comma-separated integers, got {seeds!r}"
            ) from None
    try:
        bench_fusion(
            json_path,
            seconds=seconds,
            seeds=chosen,
            error_models=None if error_model is None else (error_model,),
        )
    except ValueError as exc:
        raise ValidationError(str(exc)) from exc


@app.command("export")
@cli_errors
def export(
    json_path: JsonOption = None,
    fused: Annotated[
        Path | None,
        typer.Option(
            "--fused",
            help="Fused recording for the BVH round trip (default: the documented "
            "pipeline's, made in a temporary folder).",
        ),
    ] = None,
    bvh: Annotated[bool, typer.Option("--bvh/--no-bvh", help="Measure the BVH round trip.")] = True,
) -> None:
    """DTrack formatting (µs per 20-joint frame, against a per-joint formatter) and the BVH
    round trip (mm, PyPI bvh reader) on the documented pipeline's recording."""
    from tracking.export.bench import bench_export

    bench_export(json_path, bvh=bvh, fused=fused)


@app.command("services")
@cli_errors
def services(
    json_path: JsonOption = None,
    sensors: Annotated[
        list[int] | None,
        typer.Option(
            help="Simulated sensor services to start (default 6); repeat for a series, "
            "e.g. --sensors 6 --sensors 10."
        ),
    ] = None,
    seconds: Annotated[
        float, typer.Option(help="Seconds measured (half before the fault).")
    ] = 20.0,
    fusion_step: Annotated[
        str,
        typer.Option(help="Where the fusion service fuses: 'loop' (default) or 'thread'."),
    ] = "loop",
    runs: Annotated[
        int,
        typer.Option(
            help="Runs per sensor count, interleaved across the counts; a target holds when "
            "every run meets it."
        ),
    ] = 1,
) -> None:
    """Sensor and fusion services as processes: latency, lost frames, CPU, recovery."""
    from rich.table import Table

    from tracking.services.bench import series

    counts = sensors or [6]
    doc = series(counts, runs, seconds=seconds, fusion_step=fusion_step)
    table = Table(
        title=f"services: {', '.join(map(str, counts))} simulated sensors + fusion "
        f"({fusion_step}), {seconds:g} s, {runs} run{'s' if runs > 1 else ''} each"
    )
    table.add_column("figure")
    columns = [
        (f"{n} sensors" + (f", run {i + 1}" if runs > 1 else ""), run_doc)
        for n in counts
        for i, run_doc in enumerate(doc["by_sensors"][str(n)]["runs"])
    ]
    for title, _ in columns:
        table.add_column(title, justify="right")
    for key in doc["by_sensors"][str(counts[0])]["runs"][0]:
        cells = []
        for _, run_doc in columns:
            value = run_doc.get(key)
            cells.append(
                "did not recover"
                if value is None and key == "fault_recovery_s"
                else "-"
                if value is None
                else (f"{value:.4g}" if isinstance(value, float) else str(value))
            )
        table.add_row(key, *cells)
    console.print(table)
    if json_path is not None:
        json_path.write_text(json.dumps(doc, indent=2), encoding="utf-8")
        console.print(f"wrote {json_path}")


@app.command("web")
@cli_errors
def web(
    json_path: JsonOption = None,
    workers: Annotated[
        int,
        typer.Option(min=1, max=32, help="Server processes the app runs as (serve --workers)."),
    ] = 2,  # web.bench.WORKERS, as `python -m web bench` (not imported here: it loads the app)
) -> None:
    """Page and API latency with 10,000 sessions in the database, and PDF render time."""
    from web.bench import bench_web

    bench_web(json_path, console=console, workers=workers)


@app.command("sheets")
@cli_errors
def sheets(
    json_path: JsonOption = None,
    dev_seeds: Annotated[
        str | None,
        typer.Option(
            "--dev-seeds",
            help="Comma-separated development seeds (looking, tuning); default: the "
            "evaluation seeds, reported only.",
        ),
    ] = None,
    error_model: Annotated[
        str | None, typer.Option(help="Run only this error model (default: every one).")
    ] = None,
    static: Annotated[bool, typer.Option(help="Run the static test too.")] = True,
) -> None:
    """The sheet of every simulated task from the fused skeleton and the best single camera
    against the truth's sheet, per evaluation seed and error model; the static test."""
    from ergonomics import sheets_bench, static_bench
    from tracking.evaluation import ERROR_MODELS, EVALUATION_SEEDS, check_seeds

    if dev_seeds is not None:
        try:
            seeds = check_seeds(
                [int(s) for s in dev_seeds.split(",") if s.strip()], evaluation=False
            )
        except ValueError as exc:
            raise ValidationError(f"--dev-seeds: {exc}") from exc
    else:
        seeds = EVALUATION_SEEDS
    if error_model is not None and error_model not in ERROR_MODELS:
        raise ValidationError(
            f"--error-model: unknown {error_model!r}; known: {', '.join(ERROR_MODELS)}"
        )
    models = (error_model,) if error_model else ERROR_MODELS
    result = sheets_bench.run(seeds, models, static=static_bench.run if static else None)
    sheets_bench.report(result, console)
    if json_path is not None:
        from ergonomics.serialize import to_jsonable

        json_path.write_text(json.dumps(to_jsonable(result), indent=2), encoding="utf-8")
        console.print(f"wrote {json_path}")


def _run_all(out: Path, names: tuple[str, ...]) -> dict[str, Any]:
    """Every benchmark of ``names`` at its documented size, JSON into ``out``; returns the
    run's facts (written as ``run.json``)."""
    import os
    import platform
    import subprocess
    import time
    from datetime import UTC, datetime

    commands = {
        "recording": lambda p: recording(json_path=p),
        "simulator": lambda p: simulator(json_path=p),
        "registration": lambda p: registration(json_path=p),
        "registration-real": lambda p: registration_real(json_path=p),
        "fusion": lambda p: fusion(json_path=p),
        "services": lambda p: services(json_path=p, sensors=[6, 10], runs=3),
        "export": lambda p: export(json_path=p),
        "ergonomics": lambda p: ergonomics(json_path=p),
        "sheets": lambda p: sheets(json_path=p),
        "web": lambda p: web(json_path=p),
    }
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True,
            cwd=here,
        ).stdout.strip()  # fmt: skip
        # Figures from uncommitted code are not the commit's: say so.
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
            text=True, check=True, cwd=here,
        ).stdout.strip()  # fmt: skip
        if dirty:
            commit += " (with uncommitted changes)"
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown (not a git checkout)"
    facts: dict[str, Any] = {
        "command": "ergotrack bench all --json "
        + str(out)
        + (f" --only {','.join(names)}" if names != tuple(commands) else ""),
        "commit": commit,
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "machine": f"{platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}",
        "load_before": round(os.getloadavg()[0], 2),
        "wall_s": {},
        "failed": {},
    }
    for name in names:
        console.rule(f"bench {name}")
        start = time.perf_counter()
        own: dict[str, Any] = {
            **{k: facts[k] for k in ("command", "commit", "machine")},
            "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
            "load_before": round(os.getloadavg()[0], 2),
        }
        try:
            commands[name](out / f"{name}.json")
        except typer.Exit as exc:  # the benchmark's own error, already printed
            facts["failed"][name] = f"exit status {exc.exit_code}"
        except Exception as exc:  # one broken benchmark must not cost the others' figures
            facts["failed"][name] = f"{type(exc).__name__}: {exc}"
            console.print(f"[red]bench {name} failed:[/] {exc}")
        facts["wall_s"][name] = round(time.perf_counter() - start, 1)
        own |= {"load_after": round(os.getloadavg()[0], 2), "wall_s": facts["wall_s"][name]}
        if name in facts["failed"]:
            own["failed"] = facts["failed"][name]
        # Each benchmark's own facts beside its JSON: a folder filled by several runs (one
        # benchmark rerun, or benchmarks run on several machines) still says where each
        # table came from.
        (out / f"{name}.run.json").write_text(json.dumps(own, indent=2) + "\n", encoding="utf-8")
    facts["load_after"] = round(os.getloadavg()[0], 2)
    (out / "run.json").write_text(json.dumps(facts, indent=2) + "\n", encoding="utf-8")
    return facts


@app.command("all")
@cli_errors
def all_benchmarks(
    json_dir: Annotated[
        Path, typer.Option("--json", help="Folder for <benchmark>.json and run.json.")
    ],
    only: Annotated[
        str | None, typer.Option(help="Comma-separated benchmarks (default: every one).")
    ] = None,
) -> None:
    """Every benchmark at its documented size; then `ergotrack bench page` writes the page."""
    from tracking.cli.benchpage import BENCHMARKS

    names = BENCHMARKS
    if only is not None:
        names = tuple(n.strip() for n in only.split(",") if n.strip())
        bad = [n for n in names if n not in BENCHMARKS]
        if bad or not names:
            raise ValidationError(
                f"--only: unknown {bad[0] if bad else only!r}; known: {', '.join(BENCHMARKS)}"
            )
    json_dir.mkdir(parents=True, exist_ok=True)
    facts = _run_all(json_dir, names)
    console.print(
        f"wrote {len(names) - len(facts['failed'])} of {len(names)} benchmarks to {json_dir}"
        + (f"; failed: {', '.join(facts['failed'])}" if facts["failed"] else "")
    )
    if facts["failed"]:
        raise typer.Exit(1)


@app.command("page")
@cli_errors
def page(
    json_dir: Annotated[
        Path, typer.Option("--json", help="The folder `ergotrack bench all` wrote.")
    ],
    output: Annotated[Path, typer.Option("-o", "--output", help="The page to write.")] = Path(
        "docs/benchmarks.md"
    ),
) -> None:
    """docs/benchmarks.md as short tables from the JSON of `ergotrack bench all`."""
    from tracking.cli.benchpage import render

    if not json_dir.is_dir():
        raise ValidationError(f"--json: {json_dir} is not a folder (run `ergotrack bench all`)")
    output.write_text(render(json_dir), encoding="utf-8")
    console.print(f"wrote {output}")
