"""Server-drawn SVG: NaN breaks a line into polylines, lone points are not drawn."""

from __future__ import annotations

import re

import numpy as np

from web.plots import line_chart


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
