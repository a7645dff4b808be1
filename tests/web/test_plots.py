"""Server-drawn SVG: NaN breaks a line into polylines, lone points are not drawn; score plots
shade their method's action levels on its own scale; a session's plots share one time axis."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
from fastapi.testclient import TestClient

from tests.web.test_analysis import imported
from web.plots import Level, line_chart


def polylines(svg: str) -> list[list[tuple[float, float]]]:
    return [
        [tuple(float(v) for v in p.split(",")) for p in m.split()]
        for m in re.findall(r'<polyline points="([^"]*)"', svg)
    ]


def test_nan_breaks_a_line_and_lone_points_are_left_out() -> None:
    x = np.arange(9.0)
    y = np.array([0.0, 1.0, 2.0, np.nan, 4.0, np.nan, 6.0, 7.0, np.inf])
    lines = polylines(line_chart({"a": (x, y)}, title="t", x_label="x", y_label="y"))
    assert [len(line) for line in lines] == [3, 2]  # 0-2 and 6-7; 4 alone, inf dropped
    xs = [p[0] for line in lines for p in line]
    assert xs == sorted(xs) and len(set(xs)) == 5


def test_no_finite_points_no_line() -> None:
    nan = np.full(4, np.nan)
    svg = line_chart({"a": (np.arange(4.0), nan)}, title="t", x_label="x", y_label="y")
    assert svg.startswith("<svg") and polylines(svg) == []


def test_ticks_are_round_and_the_legend_is_outside_the_data() -> None:
    x = np.linspace(-23.5, 154.0, 50)
    svg = line_chart(
        {"RULA": (x, np.sin(x)), "REBA": (x, np.cos(x))}, title="t", x_label="x", y_label="y"
    )
    ticks = [float(v) for v in re.findall(r'text-anchor="(?:end|middle)">(-?[\d.]+)</text>', svg)]
    assert ticks and all(abs(v * 2 - round(v * 2)) < 1e-9 for v in ticks), ticks  # no 65.3
    assert "-23.5" not in svg and "154<" not in svg
    top = int(re.search(r'<rect x="48" y="(\d+)" width', svg)[1])  # type: ignore[index]
    legend_y = [
        float(v) for v in re.findall(r'<g class="legend-item"><rect x="[\d.]+" y="([\d.]+)"', svg)
    ]
    assert len(legend_y) == 2 and all(y < top for y in legend_y)
    assert 'fill="#0072B2">RULA' in svg and 'fill="#D55E00">REBA' in svg  # series colours


def test_a_gap_in_time_is_drawn_as_a_gap() -> None:
    x = np.concatenate([np.arange(0.0, 3.0, 0.1), np.arange(10.0, 13.0, 0.1)])
    lines = polylines(line_chart({"a": (x, np.ones_like(x))}, title="t", x_label="x", y_label="y"))
    assert len(lines) == 2 and max(p[0] for p in lines[0]) < min(p[0] for p in lines[1])


def test_a_score_plot_shades_its_action_levels_on_its_own_scale() -> None:
    levels = [Level(0.5, 2.5, "AL 1", "#2b8a3e"), Level(6.5, 7.5, "AL 4", "#c92a2a")]
    x = np.arange(10.0)
    svg = line_chart(
        {"RULA": (x, np.full(10, 7.0))},
        title="t",
        x_label="x",
        y_label="y",
        y_range=(0.5, 7.5),
        y_ticks=[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0],
        levels=levels,
        x_range=(-2.0, 20.0),
    )
    bands = re.findall(r'<g class="level" data-level="([^"]+)"><rect x="48" y="([\d.]+)"', svg)
    assert [b[0] for b in bands] == ["AL 1", "AL 4"]
    assert float(bands[1][1]) < float(bands[0][1])  # AL 4 above AL 1
    assert 'data-x0="-2" data-x1="20"' not in svg  # no time axis asked for
    ticks = re.findall(r'text-anchor="end">(\d+)</text>', svg)
    assert ticks == [str(v) for v in range(1, 8)]


def test_the_plots_of_one_session_share_one_time_axis(
    expert: TestClient, sim_recording_file: Path
) -> None:
    row = imported(expert, sim_recording_file)
    svgs = {
        name: expert.get(f"/api/sessions/{row['id']}/plots/{name}.svg").text
        for name in ("tracking", "angles", "rula", "reba", "owas")
    }
    axes = {
        name: re.search(r'data-time-axis="(\w+)" data-x0="([-\d.e]+)" data-x1="([-\d.e]+)"', s)
        for name, s in svgs.items()
    }
    assert all(m is not None for m in axes.values()), svgs
    assert len({m.groups() for m in axes.values() if m}) == 1, axes  # same axis, same range
    for name, top in (("rula", "AL 4 change immediately"), ("reba", "very high")):
        assert f'data-level="{top}"' in svgs[name]
    assert svgs["owas"].count('class="level"') == 4
    assert re.search(r'<text x="44" y="[\d.]+" text-anchor="end">15</text>', svgs["reba"])
    assert not re.search(r'text-anchor="end">15</text>', svgs["rula"])  # RULA ends at 7
