"""``ergotrack bench web`` and ``python -m web bench`` take the same options, same defaults."""

from __future__ import annotations

from typing import Any

import typer.main
from typer.testing import CliRunner

from tracking.cli import app as ergotrack
from web.bench import WORKERS
from web.cli import app as web_cli


def _options(app: typer.Typer, *path: str) -> dict[str, Any]:
    """``{"--flag": default}`` of the command at ``path`` (typer ships its own click)."""
    cmd: Any = typer.main.get_command(app)
    for name in path:
        cmd = cmd.commands[name]
    return {opt: p.default for p in cmd.params for opt in p.opts if opt.startswith("--")}


def test_both_bench_commands_take_workers_with_the_bench_default() -> None:
    ours, theirs = _options(ergotrack, "bench", "web"), _options(web_cli, "bench")
    assert ours == theirs and ours["--workers"] == WORKERS and "--json" in ours
    refused = CliRunner().invoke(ergotrack, ["bench", "web", "--workers", "0"])
    assert refused.exit_code == 2 and "--workers" in refused.output
