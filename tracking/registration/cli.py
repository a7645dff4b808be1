"""``ergotrack register``: register a rig from one person's walk, live.

The recording is replayed second by second; a live table says, per pair of sensors, how many
instants both saw the person, how wide the walk was there and what is still missing. Then every
pair is registered, the chains and the pose graph are built, the result and its quality are
shown and the extrinsics file is written (:mod:`tracking.registration.extrinsics`).
"""

from __future__ import annotations

from enum import StrEnum
from itertools import combinations
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import numpy as np
import numpy.typing as npt
import typer
from rich.live import Live
from rich.table import Table

from tracking.cli._console import console, err_console
from tracking.cli._errors import cli_errors
from tracking.conventions import NS_PER_S
from tracking.recording import Recording, read_recording
from tracking.registration.capture import capture
from tracking.registration.clocks import synchronised
from tracking.registration.errors import RegistrationError
from tracking.registration.extrinsics import save_extrinsics
from tracking.registration.pairing import ClockMode, align_clocks, pair
from tracking.registration.planes import MIN_PLANE_EXTENT_M

if TYPE_CHECKING:  # the pipeline (open3d, scipy): imported when a registration runs
    from tracking.registration.pipeline import Registration

FloatArray = npt.NDArray[np.float64]

app = typer.Typer(add_completion=False, no_args_is_help=True)


class ClockChoice(StrEnum):
    auto = "auto"
    shared = "shared"
    estimate = "estimate"


class MethodChoice(StrEnum):
    ours = "ours"
    neck_icp = "neck_icp"


def resolve_clock(
    choice: ClockChoice, recording: Recording, *, truth_clocks: bool = False
) -> tuple[ClockMode, str]:
    """The clock mode and why. ``auto``: ``shared`` where the recording says its sensors share
    a time base (:func:`~tracking.registration.clocks.synchronised`), else ``estimate`` (each
    sensor's offset from the walk). Ground truth only with ``truth_clocks``."""
    if truth_clocks:
        return ClockMode.truth, "ground-truth clocks of the simulation (--truth-clocks)"
    if choice is ClockChoice.shared:
        return ClockMode.shared, "shared time base (--clock shared)"
    if choice is ClockChoice.estimate:
        return ClockMode.estimate, "offsets estimated from the walk (--clock estimate)"
    why = synchronised(recording)
    if why is not None:
        return ClockMode.shared, f"shared time base: {why}"
    return ClockMode.estimate, "no shared time base stated: offsets estimated from the walk"


def clock_table(reg: Registration) -> Table:
    """Each sensor's clock relative to the master: offset and its uncertainty."""
    ext = reg.extrinsics
    table = Table(title=f"clocks (reference: {ext.master})", title_justify="left")
    for col in ("sensor", "base", "offset ms", "± ms (1 sd)"):
        table.add_column(col, justify="left" if col in ("sensor", "base") else "right")
    for sid, s in ext.sensors.items():
        c = s.clock
        if c is None:
            table.add_row(sid, "unknown", "-", "-")
            continue
        sd = "-" if c.sd_ns is None else f"{c.sd_ns / 1e6:.1f}"
        table.add_row(sid, c.base, f"{c.offset_ns / 1e6:+.1f}", sd)
    return table


def direction_coverage(t_ns: npt.NDArray[np.int64], neck: FloatArray) -> tuple[int, bool]:
    """``(walking directions covered of 8, turned both ways)`` of a neck walk ``(N, 3)`` (a
    frame with ``+y`` about up): what the figure of eight of ``docs/registration.md`` gives
    (every direction, both loops), so that view-dependent joint errors average out."""
    if len(t_ns) < 10:
        return 0, False
    v = np.gradient(neck[:, [0, 2]], t_ns.astype(np.float64) / 1e9, axis=0)
    kernel = np.ones(15) / 15  # 0.5 s: the gait's sway and the noise out, the loops kept
    v = np.stack([np.convolve(v[:, k], kernel, mode="same") for k in range(2)], axis=1)
    moving = np.hypot(v[:, 0], v[:, 1]) > 0.3
    if moving.sum() < 10:
        return 0, False
    heading = np.arctan2(v[moving, 0], v[moving, 1])
    counts = np.histogram(heading, bins=8, range=(-np.pi, np.pi))[0]
    # Net turning over 1 s windows (30 samples): the gait's sway cancels, loops do not.
    step = (np.diff(heading) + np.pi) % (2 * np.pi) - np.pi
    cum = np.r_[0.0, np.cumsum(step)]
    net = cum[30:] - cum[:-30]
    both = bool((net > 0.5).sum() >= 15 and (net < -0.5).sum() >= 15)
    return int((counts >= 0.03 * moving.sum()).sum()), both


def coverage_table(recording: Recording, clock: ClockMode, until_s: float, min_pairs: int) -> Table:
    """What the walk has gathered after ``until_s`` seconds: per sensor and per pair."""
    tracks = align_clocks(capture(recording, stop_s=until_s), recording, clock)
    table = Table(title=f"registration walk: {until_s:.0f} s", title_justify="left")
    for col in ("pair", "both see the person", "walk width", "still missing"):
        table.add_column(col)
    for sa, sb in combinations(tracks, 2):
        a, b = tracks[sa], tracks[sb]
        if clock is ClockMode.estimate:
            n = min(len(a), len(b))
            width = float("nan")
        else:
            p = pair(a, b)
            n = len(p)
            width = float(np.sqrt(np.linalg.eigvalsh(np.cov(p.neck_a.T))[1])) if n > 3 else 0.0
        if len(a) == 0 or len(b) == 0:
            todo = f"[red]walk into the view of {sa if len(a) == 0 else sb}[/]"
        elif n < min_pairs:
            todo = f"[yellow]walk where {sa} and {sb} both see you ({n}/{min_pairs})[/]"
        elif np.isfinite(width) and width < MIN_PLANE_EXTENT_M:
            todo = f"[yellow]walk a wider loop between {sa} and {sb}[/]"
        elif clock is not ClockMode.estimate and direction_coverage(p.t_ns, p.neck_a) != (8, True):
            todo = f"[yellow]walk a figure of eight between {sa} and {sb} (both loops)[/]"
        else:
            todo = "[green]enough[/]"
        table.add_row(
            f"{sa} - {sb}",
            f"{n / 30.0:.1f} s",
            "-" if not np.isfinite(width) else f"{width:.2f} m",
            todo,
        )
    return table


def result_table(reg: Registration) -> Table:
    """The registered poses and their quality, one row per sensor."""
    ext = reg.extrinsics
    table = Table(
        title=f"extrinsics (master {ext.master}, {reg.winner.replace('_', ' ')})",
        title_justify="left",
    )
    for col in ("sensor", "position m", "chain", "rms mm", "error metric mm", "chain spread"):
        table.add_column(col, justify="left" if col in ("sensor", "chain") else "right")
    table.add_column("warnings")
    for sid, s in ext.sensors.items():
        q = s.quality
        pos = s.cam_to_world[:3, 3]
        table.add_row(
            sid,
            " ".join(f"{v:+.3f}" for v in pos),
            " > ".join(q["chain"]),
            f"{q['rms_mm']:.1f}",
            f"{q['error_metric_mm']:.1f}",
            f"{q['chain_spread_mm']:.0f} mm / {q['chain_spread_deg']:.1f} deg"
            if q["alternatives"]
            else "-",
            "; ".join(q["unconstrained"]) or "",
        )
    return table


def pair_warnings(reg: Registration) -> list[str]:
    from tracking.registration.pipeline import PairRegistration

    out = []
    for r in reg.pairs:
        if isinstance(r, PairRegistration):
            out += [f"{r.sensor_a}-{r.sensor_b}: {w}" for w in r.quality.warnings]
        else:
            what = "refused" if r.refused else "not registered"
            out.append(f"{r.sensor_a}-{r.sensor_b}: {what}: {r.reason}")
    return out


@app.command("register")
@cli_errors
def register_command(
    recording: Annotated[Path, typer.Argument(help="The registration walk (.etrec).", exists=True)],
    output: Annotated[Path, typer.Option("-o", "--output", help="Extrinsics file to write.")],
    master: Annotated[
        str | None, typer.Option(help="Sensor whose floor frame is the world (default: first).")
    ] = None,
    clock: Annotated[
        ClockChoice,
        typer.Option(
            help="auto: the timestamps where the recording says its sensors are synchronised "
            "(Azure Kinect pair, a live rig on NTP), else each sensor's offset estimated from "
            "the walk."
        ),
    ] = ClockChoice.auto,
    truth_clocks: Annotated[
        bool,
        typer.Option(
            "--truth-clocks",
            help="Use a simulated recording's ground-truth clocks (an ablation; no real rig "
            "has them).",
        ),
    ] = False,
    method: Annotated[MethodChoice, typer.Option(help="ours or the paper's neck_icp.")] = (
        MethodChoice.ours
    ),
    floor: Annotated[bool, typer.Option(help="Use the floor estimates.")] = True,
    plane: Annotated[bool, typer.Option(help="Use the regression plane.")] = True,
    icp: Annotated[bool, typer.Option(help="Refine by ICP.")] = False,
    time_refine: Annotated[bool, typer.Option(help="Refine the clock offsets.")] = True,
    balance: Annotated[bool, typer.Option(help="Balance the walking directions.")] = True,
    view_bias: Annotated[
        bool, typer.Option(help="Fit the SDK's view-dependent joint bias with the pose.")
    ] = True,
    spine: Annotated[
        bool, typer.Option(help="Use the centre-axis joints besides the Neck.")
    ] = True,
    all_joints: Annotated[
        bool | None,
        typer.Option(
            "--all-joints/--no-all-joints",
            help="Fit every joint's correspondences (default: offered to the selection when "
            "the neck path cannot constrain the pose).",
            show_default=False,
        ),
    ] = None,
    select: Annotated[
        bool, typer.Option(help="Keep each optional step only where held-out data agree.")
    ] = True,
    seconds: Annotated[
        float | None, typer.Option(help="Use only the first SECONDS of the walk.")
    ] = None,
    live: Annotated[bool, typer.Option(help="Show the live progress of the walk.")] = True,
    force: Annotated[bool, typer.Option("--force", help="Replace OUTPUT if it exists.")] = False,
) -> None:
    """Register every sensor from one person's walk and write the extrinsics file."""
    if output.exists() and not force:
        raise RegistrationError(f"{output} exists; pass --force to replace it")
    from tracking.registration.pipeline import RegistrationConfig, register
    from tracking.registration.viewbias import CENTRE_JOINTS

    rec = read_recording(recording)
    mode, clock_reason = resolve_clock(clock, rec, truth_clocks=truth_clocks)
    console.print(f"clocks: {clock_reason}", highlight=False)
    config = RegistrationConfig(
        method=method.value,
        floor=floor,
        plane=plane,
        icp=icp,
        time_refine=time_refine,
        balance=balance,
        view_bias=view_bias,
        joints=CENTRE_JOINTS if spine else ("Neck",),
        clock=mode,
        master=master,
        all_joints=all_joints,
        select=select,
    )
    durations = [
        (s.timestamp_ns[-1] - s.timestamp_ns[0]) / NS_PER_S
        for s in rec.streams.values()
        if s.n_frames
    ]
    total = min(max(durations, default=0.0), seconds or np.inf)
    if live and len(rec.sensors) >= 2 and total > 0:
        with Live(console=console, refresh_per_second=8, transient=False) as view:
            for t in np.arange(1.0, total + 1.0, 1.0):
                view.update(coverage_table(rec, mode, float(min(t, total)), config.min_pairs))
    with console.status("registering ..."):
        reg = register(
            rec,
            config,
            source={
                "recording": str(recording),
                "clock": mode.value,
                "clock_reason": clock_reason,
            },
            stop_s=seconds,
        )
    console.print(result_table(reg))
    console.print(clock_table(reg))
    for w in pair_warnings(reg):
        err_console.print(f"[yellow]warning:[/] {w}", highlight=False, soft_wrap=True)
    save_extrinsics(output, reg.extrinsics)
    console.print(f"extrinsics written to {output}", highlight=False)
