"""``ergotrack export dtrack | vrpn | bvh``: stream or write the fused skeleton."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Literal, cast

import typer
from rich.markup import escape

from tracking.cli._console import console
from tracking.cli._errors import cli_errors
from tracking.export.errors import ExportConfigError
from tracking.export.vrpn.protocol import DEFAULT_PORT
from tracking.recording import read_recording

# The exporters (scipy, httpx) load when a command runs, not for ``--help``.
if TYPE_CHECKING:
    from tracking.export.options import ExportOptions

app = typer.Typer(
    help="Stream the fused skeleton to VR and digital-human tools (DTrack, VRPN) or write BVH.",
    no_args_is_help=True,
    add_completion=False,
)

FromOpt = Annotated[
    str,
    typer.Option(
        "--from",
        help="A fused recording (.etrec) to replay in real time, or the fusion service's URL "
        "(http://HOST:PORT/).",
    ),
]
RateOpt = Annotated[
    float | None,
    typer.Option("--rate", help="Send rate in Hz (default: every fused frame as it comes)."),
]
JointsOpt = Annotated[
    Path | None,
    typer.Option(
        "--joints",
        help=escape("Joint map TOML ([joints] Name = id); default: 20 RTID joints."),
    ),
]
UpOpt = Annotated[
    str | None, typer.Option("--up", help="Receiver's up axis: z (DTrack normal) or y (powerwall).")
]
RoomOpt = Annotated[
    Path | None,
    typer.Option(
        "--room",
        help=escape("Station TOML with a [room] table (up, origin_m, yaw_deg)."),
    ),
]
PersonsOpt = Annotated[int, typer.Option("--persons", help="Persons to send (1 to 6).")]
LoopOpt = Annotated[bool, typer.Option("--loop", help="Replay the recording over and over.")]


def _up(up: str | None) -> Literal["z", "y"] | None:
    if up is not None and up not in ("z", "y"):
        raise ExportConfigError(f"--up: expected 'z' or 'y', got {up!r}")
    return cast(Literal["z", "y"] | None, up)


def _export(spec: str, rate: float | None, loop: bool, options: ExportOptions, what: str) -> None:
    """Open the source (``--from``), then the exporters, and stream until the source ends."""
    from tracking.export.exporters import run_export
    from tracking.export.options import open_exporters
    from tracking.export.sources import FrameSource, at_rate, check_rate, open_source
    from tracking.services.keys import read_token

    # A closed fusion service is read with its token (never given on the command line).
    token = read_token(None, "ERGOTRACK_FUSION_TOKEN")
    source: FrameSource = open_source(spec, loop=loop, token=token)
    if rate is not None:
        source = at_rate(source, check_rate(rate))
    exporters = open_exporters(options)
    console.print(f"{what} (Ctrl-C stops)", highlight=False)
    try:
        sent = run_export(source, exporters)
    except KeyboardInterrupt:
        console.print("stopped")
        return
    console.print(f"sent {sent} frames")


@app.command("dtrack")
@cli_errors
def dtrack(
    source: FromOpt,
    to: Annotated[
        str | None, typer.Option("--to", help="HOST:PORT of the receiver (uni- or multicast).")
    ] = None,
    rate: RateOpt = None,
    joints: JointsOpt = None,
    up: UpOpt = None,
    room: RoomOpt = None,
    persons: PersonsOpt = 1,
    with_6dj: Annotated[bool, typer.Option("--6dj/--no-6dj", help="Also send a 6dj line.")] = False,
    ttl: Annotated[int, typer.Option("--ttl", help="Multicast time-to-live.")] = 1,
    loop: LoopOpt = False,
    check: Annotated[
        bool,
        typer.Option(
            "--check",
            help="Send nothing: check every joint frame of the recording against the axis "
            "rules (no adjacent-joint flips); exit status 1 on a violation.",
        ),
    ] = False,
) -> None:
    """Send the fused skeleton as A.R.T. DTrack UDP datagrams, one 6d body per joint."""
    from tracking.export.options import ExportOptions

    if check:
        _check(source, persons)
        return
    if to is None:
        raise ExportConfigError("--to HOST:PORT is required (or --check to only check)")

    options = ExportOptions(
        dtrack_to=to, joints=joints, room=room, up=_up(up), persons=persons, with_6dj=with_6dj,
        ttl=ttl,
    )  # fmt: skip
    _export(source, rate, loop, options, f"sending DTrack to {to}")


def _check(source: str, persons: int) -> None:
    """``dtrack --check``: replay a fused recording through the exporter's poser and check it."""
    from rich.table import Table

    from tracking.export.check import check_frames
    from tracking.export.pose import Poser
    from tracking.export.sources import fused_stream

    if source.startswith(("http://", "https://")):
        raise ExportConfigError("--check: expected a fused recording (.etrec), not a URL")
    result = check_frames(fused_stream(read_recording(source)), Poser(max_persons=persons))
    table = Table(title=f"joint frames of {source}")
    table.add_column("check")
    table.add_column("result", justify="right")
    table.add_row(
        "frames / person frames / joint frames",
        f"{result.frames} / {result.person_frames} / {result.joint_frames}",
    )
    table.add_row(
        "worst twist of adjacent joints",
        f"{result.worst_adjacent_twist_deg:.1f} deg ({result.worst_adjacent_pair})",
    )
    table.add_row("worst twist step between frames", f"{result.worst_twist_step_deg:.1f} deg")
    table.add_row("worst spine +x from the worker's left", f"{result.worst_spine_x_deg:.1f} deg")
    table.add_row("frames re-taken from the rule (the data jumped)", str(result.jumps))
    for kind, count in sorted(result.counts.items()):
        table.add_row(kind, str(count))
    console.print(table)
    if not result.ok:
        for line in result.violations[:20]:
            console.print(line, highlight=False)
        console.print(f"FAILED: {sum(result.counts.values())} violations", highlight=False)
        raise typer.Exit(1)
    console.print("ok: every joint frame follows the rules; no adjacent-joint frame flips")


@app.command("vrpn")
@cli_errors
def vrpn(
    source: FromOpt,
    port: Annotated[int, typer.Option("--port", help="TCP and UDP port.")] = DEFAULT_PORT,
    host: Annotated[str, typer.Option("--host", help="Address to listen on.")] = "0.0.0.0",
    device: Annotated[str, typer.Option("--device", help="Tracker name.")] = "Tracker0",
    rate: RateOpt = None,
    joints: JointsOpt = None,
    up: UpOpt = None,
    room: RoomOpt = None,
    persons: PersonsOpt = 1,
    loop: LoopOpt = False,
) -> None:
    """Serve the fused skeleton as a VRPN tracker (one sensor per joint, metres, x,y,z,w)."""
    from tracking.export.options import ExportOptions

    options = ExportOptions(
        vrpn_port=port, vrpn_host=host, vrpn_device=device, joints=joints, room=room,
        up=_up(up), persons=persons,
    )  # fmt: skip
    _export(source, rate, loop, options, f"serving {device}@{host}:{port}")


@app.command("bvh")
@cli_errors
def bvh(
    fused: Annotated[Path, typer.Argument(help="Fused recording (.etrec).")],
    output: Annotated[Path, typer.Option("-o", "--output", help="BVH file to write.")],
    person: Annotated[
        int | None, typer.Option("--person", help="Tracking id (default: seen longest).")
    ] = None,
    unit: Annotated[str, typer.Option("--unit", help="cm (default) or m.")] = "cm",
    hierarchy: Annotated[
        str,
        typer.Option(
            "--hierarchy",
            help="branches (default): the 25 Kinect joints plus a joint per side branch (hips, "
            "shoulders, thumbs), all placed as fused; kinect: the 25 joints only.",
        ),
    ] = "branches",
) -> None:
    """Write one person of a fused recording as BVH (Blender, MotionBuilder)."""
    from tracking.export.bvh import HIERARCHIES, Hierarchy, write_bvh

    if unit not in ("cm", "m"):
        raise ExportConfigError(f"--unit: expected 'cm' or 'm', got {unit!r}")
    if hierarchy not in HIERARCHIES:
        raise ExportConfigError(
            f"--hierarchy: expected {' or '.join(map(repr, HIERARCHIES))}, got {hierarchy!r}"
        )
    pid, motion = write_bvh(
        read_recording(fused), output, person=person, unit=cast(Literal["cm", "m"], unit),
        hierarchy=cast(Hierarchy, hierarchy),
    )  # fmt: skip
    frames = motion.root_positions.shape[0]
    held = f" ({motion.held_frames} held: the person is absent)" if motion.held_frames else ""
    console.print(f"wrote {output}: person {pid}, {frames} frames{held}", highlight=False)
