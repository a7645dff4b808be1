"""``ergotrack sensor``: run one camera's tracking service."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from tracking.cli._console import console
from tracking.cli._errors import cli_errors
from tracking.errors import ValidationError
from tracking.recording import read_recording

# The services (FastAPI, uvicorn, rdflib) load when a command runs, not for ``--help``.
if TYPE_CHECKING:
    from tracking.services.sources import FrameSource


def parse_source(spec: str, *, seconds: float = 60.0, seed: int = 1) -> FrameSource:
    """``replay:REC:CAMERA`` (a recording's camera, replayed live) or ``sim:SCENARIO:CAMERA``
    (the simulator live: ``seconds`` of the scenario with ``seed``, looped in step with
    every other camera of the same scenario; SCENARIO may also be a simulated ``.etrec``)."""
    from tracking.services.sources import ReplaySource, SimulatedSource

    kind, _, rest = spec.partition(":")
    if kind == "sim":
        scenario, sep, camera = rest.rpartition(":")
        if not sep or not scenario or not camera:
            raise ValidationError(f"--source sim needs sim:SCENARIO:CAMERA, got {spec!r}")
        if scenario.endswith(".etrec"):
            # A simulated recording already made: every camera's service reads the same one.
            return SimulatedSource(read_recording(Path(scenario)), camera)
        from tracking.sim import simulate_preset

        return SimulatedSource(simulate_preset(scenario, seconds=seconds, seed=seed), camera)
    if kind == "replay":
        path, sep, camera = rest.rpartition(":")
        if not sep or not path or not camera:
            raise ValidationError(f"--source replay needs replay:REC:CAMERA, got {spec!r}")
        return ReplaySource(read_recording(Path(path)), camera)
    if kind == "kinect2":
        from tracking.services.kinect2_source import Kinect2Source

        return Kinect2Source(rest or "kinect")
    raise ValidationError(
        f"unknown source {spec!r}; sources are sim:SCENARIO:CAMERA, replay:REC:CAMERA "
        "and kinect2[:SENSOR_ID]"
    )


@cli_errors
def sensor(
    source: Annotated[
        str,
        typer.Option(
            "--source", help="sim:SCENARIO:CAMERA, replay:REC:CAMERA or kinect2[:SENSOR_ID]"
        ),
    ],
    port: Annotated[int, typer.Option(help="TCP port to serve on.")] = 8100,
    host: Annotated[str, typer.Option(help="Address to listen on.")] = "127.0.0.1",
    token_file: Annotated[
        Path | None,
        typer.Option(
            help="File holding the bearer token (control; reading too with --closed). "
            "Or ERGOTRACK_SENSOR_TOKEN_FILE, or the token in ERGOTRACK_SENSOR_TOKEN."
        ),
    ] = None,
    closed: Annotated[bool, typer.Option("--closed", help="Reading needs the token too.")] = False,
    seconds: Annotated[float, typer.Option(help="sim: simulated seconds per loop.")] = 60.0,
    seed: Annotated[int, typer.Option(help="sim: the scenario's seed.")] = 1,
) -> None:
    """Run one camera's RESTful tracking service (JSON and RDF Turtle)."""
    from tracking.services.keys import read_token
    from tracking.services.sensor_app import ServiceSettings, create_sensor_app
    from tracking.services.server import serve

    token = read_token(token_file, "ERGOTRACK_SENSOR_TOKEN")
    if closed and token is None:
        raise ValidationError(_NO_TOKEN.format(what="--closed", var="ERGOTRACK_SENSOR_TOKEN"))
    frame_source = parse_source(source, seconds=seconds, seed=seed)
    app = create_sensor_app(frame_source, ServiceSettings(token=token, open_read=not closed))
    console.print(
        f"sensor {frame_source.info.sensor_id} on http://{host}:{port}/ "
        f"({_access(token, closed)}); Ctrl-C stops it"
    )
    serve(app, host, port)


_NO_TOKEN = (
    "{what} needs a token: put one in a file and pass --token-file FILE "
    "(or set {var}_FILE, or {var}); make one with: ergotrack token"
)


def _access(token: str | None, closed: bool) -> str:
    if token is None:
        return "open, control off: no token"
    return "closed: every request needs the token" if closed else "control needs the token"


@cli_errors
def new_token(
    out: Annotated[
        Path | None, typer.Option("--out", "-o", help="Write it to this file (mode 600).")
    ] = None,
) -> None:
    """Make a random bearer token (256 bits) for the services and the web app's rig link."""
    import os

    from tracking.services.keys import new_token as make

    token = make()
    if out is None:
        print(token)
        return
    try:
        fd = os.open(out, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    except FileExistsError:
        raise ValidationError(f"{out} exists already: a token is never overwritten") from None
    with os.fdopen(fd, "w", encoding="utf-8") as f:
        f.write(token + "\n")
    console.print(f"token written to {out} (readable by you only)")


@cli_errors
def fusion(
    sensors: Annotated[
        list[str], typer.Option("--sensor", help="A sensor service URL (repeat per sensor).")
    ],
    port: Annotated[int, typer.Option(help="TCP port to serve on.")] = 8200,
    host: Annotated[str, typer.Option(help="Address to listen on.")] = "127.0.0.1",
    extrinsics: Annotated[
        Path | None,
        typer.Option(help="Registration to fuse with; an accepted registration is stored here."),
    ] = None,
    token_file: Annotated[
        Path | None,
        typer.Option(
            help="File holding this service's bearer token (control; reading too with "
            "--closed). Or ERGOTRACK_FUSION_TOKEN_FILE, or the token in ERGOTRACK_FUSION_TOKEN."
        ),
    ] = None,
    sensor_token_file: Annotated[
        Path | None,
        typer.Option(
            help="File holding the sensors' token, sent to them (closed sensors need it). "
            "Or ERGOTRACK_SENSOR_TOKEN_FILE, or the token in ERGOTRACK_SENSOR_TOKEN."
        ),
    ] = None,
    closed: Annotated[
        bool, typer.Option("--closed", help="Reading the fused skeletons needs the token too.")
    ] = False,
    rate: Annotated[float, typer.Option(help="Fused frames per second.")] = 30.0,
    dtrack: Annotated[
        str | None, typer.Option(help="Also stream DTrack 6DoF to HOST:PORT (UDP).")
    ] = None,
    vrpn: Annotated[
        int | None, typer.Option(help="Also serve a VRPN tracker on this port.")
    ] = None,
    joints: Annotated[
        Path | None, typer.Option(help="Joint map TOML for DTrack/VRPN (default: 20 RTID joints).")
    ] = None,
    room: Annotated[
        Path | None, typer.Option(help="Station room frame TOML (the receiver's frame).")
    ] = None,
    up: Annotated[str | None, typer.Option(help="Receiver's up axis: z or y.")] = None,
    fusion_step: Annotated[
        str,
        typer.Option(
            help="Where the fusion step runs: 'loop' (on the event loop, the default) or "
            "'thread' (its own; the loop keeps receiving, but the two share the GIL)."
        ),
    ] = "loop",
) -> None:
    """Run the fusion service: poll the sensors, register, fuse, serve like a sensor."""
    from tracking.export.options import ExportOptions
    from tracking.services.fusion_service import FusionSettings, create_fusion_app
    from tracking.services.keys import read_token
    from tracking.services.sensor_app import ServiceSettings
    from tracking.services.server import serve

    token = read_token(token_file, "ERGOTRACK_FUSION_TOKEN")
    sensor_token = read_token(sensor_token_file, "ERGOTRACK_SENSOR_TOKEN")
    if closed and token is None:
        raise ValidationError(_NO_TOKEN.format(what="--closed", var="ERGOTRACK_FUSION_TOKEN"))
    if not 1 <= rate <= 120:
        raise ValidationError(f"--rate must be between 1 and 120 Hz, got {rate}")
    export = None
    if dtrack is not None or vrpn is not None:
        export = ExportOptions(dtrack_to=dtrack, vrpn_port=vrpn, joints=joints, room=room, up=up)  # type: ignore[arg-type]
        export.poser()  # a bad joint map or room file fails here, before anything starts
    app = create_fusion_app(
        sensors,
        FusionSettings(
            extrinsics_path=extrinsics,
            rate_hz=rate,
            export=export,
            sensor_token=sensor_token,
            fusion_step=fusion_step,
        ),
        ServiceSettings(token=token, open_read=not closed),
    )
    registered = "registered" if extrinsics is not None and extrinsics.exists() else "unregistered"
    console.print(
        f"fusion service on http://{host}:{port}/ over {len(sensors)} sensor(s), {registered} "
        f"({_access(token, closed)}; sensors read "
        f"{'with' if sensor_token else 'without'} a token); "
        "status at /fusion/status, registration at /registration"
    )
    serve(app, host, port)
