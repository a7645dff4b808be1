"""Run an ASGI app with uvicorn on a loopback or network port, in the foreground or in a
background thread (tests and benchmarks use the thread)."""

from __future__ import annotations

import cProfile
import errno
import os
import signal
import socket
import threading
import time
from pathlib import Path
from types import TracebackType

import uvicorn
from fastapi import FastAPI

from tracking.errors import ErgotrackError
from tracking.startup import freeze_startup_objects

#: Seconds a stopping server waits for open responses (streams last up to 10 s) before it
#: cancels them.
GRACEFUL_S = 2


class PortInUseError(ErgotrackError):
    """The port is taken by another program."""


def check_port_free(host: str, port: int) -> None:
    """Raise :class:`PortInUseError` naming the port when something already listens there."""
    if port == 0:
        return
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise PortInUseError(f"port {port} on {host} is already in use") from None
            raise ErgotrackError(f"cannot listen on {host}:{port} ({exc.strerror})") from None


def serve(app: FastAPI, host: str, port: int) -> None:
    """Serve ``app`` in the foreground until interrupted. With ``ERGOTRACK_PROFILE=DIR`` in
    the environment the whole run is profiled (cProfile) into ``DIR/PORT-PID.prof``."""
    check_port_free(host, port)
    # A full collection would otherwise stall every frame for ~100 ms (~200 000 objects).
    freeze_startup_objects()

    def run() -> None:
        uvicorn.run(
            app, host=host, port=port, log_level="warning", timeout_graceful_shutdown=GRACEFUL_S
        )

    profile_dir = os.environ.get("ERGOTRACK_PROFILE")
    if not profile_dir:
        run()
        return

    def stop(signum: int, frame: object) -> None:
        raise SystemExit(0)

    # uvicorn re-raises SIGTERM once it has stopped: exit through Python so the profile is
    # written (the benchmark stops its services with SIGTERM).
    signal.signal(signal.SIGTERM, stop)
    profile = cProfile.Profile()
    profile.enable()
    try:
        run()
    finally:
        profile.disable()
        profile.dump_stats(Path(profile_dir) / f"{port}-{os.getpid()}.prof")


class BackgroundServer:
    """``with BackgroundServer(app) as srv:`` serves ``app`` on ``srv.url`` in a thread."""

    def __init__(self, app: FastAPI, host: str = "127.0.0.1", port: int = 0) -> None:
        check_port_free(host, port)
        self._server = uvicorn.Server(
            uvicorn.Config(
                app,
                host=host,
                port=port,
                log_level="warning",
                lifespan="on",
                timeout_graceful_shutdown=GRACEFUL_S,
            )
        )
        self._thread = threading.Thread(target=self._server.run, daemon=True)
        self.host = host
        self.port = port

    def start(self, timeout_s: float = 120.0) -> BackgroundServer:
        """Serve in the thread; return once it listens (the app's startup done). ``timeout_s``
        bounds a startup that hangs: a loaded machine may take many seconds to start one."""
        self._thread.start()
        deadline = time.monotonic() + timeout_s
        while not self._server.started:
            if not self._thread.is_alive() or time.monotonic() > deadline:
                raise ErgotrackError(f"the server on {self.host}:{self.port} did not start")
            time.sleep(0.01)
        self.port = self._server.servers[0].sockets[0].getsockname()[1]
        return self

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}/"

    def stop(self) -> None:
        self._server.should_exit = True
        self._thread.join(timeout=GRACEFUL_S + 60)

    def __enter__(self) -> BackgroundServer:
        return self.start()

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.stop()
