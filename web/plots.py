"""Server-rendered SVG plots, the same markup in pages and in the PDF sheets.

Text is escaped here, so the markup may be inserted into templates as it is.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from html import escape

import numpy as np
import numpy.typing as npt

from tracking.body import BONES, Joint
from web.i18n.catalog import gettext as _
from web.i18n.numbers import written

#: Text size and face on the ``<svg>`` itself: WeasyPrint does not apply page CSS inside SVG.
FONT = 'font-size="11" font-family="DejaVu Sans, sans-serif"'
#: Line colours (colour-blind safe, Okabe–Ito).
PALETTE = ("#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#F0E442", "#000000")


def nice_ticks(lo: float, hi: float, target: int = 5) -> list[float]:
    """Round tick values covering ``lo``–``hi``: steps of 1, 2 or 5 × 10^k, about ``target``
    of them (Heckbert, "Nice numbers for graph labels", Graphics Gems 1990)."""
    span = hi - lo
    if not np.isfinite(span) or span <= 0:
        return [lo]
    raw = span / max(target - 1, 1)
    mag = 10.0 ** np.floor(np.log10(raw))
    step = next(m * mag for m in (1.0, 2.0, 5.0, 10.0) if m * mag >= raw)
    first = np.ceil(lo / step - 1e-9) * step
    ticks = np.arange(first, hi + step * 1e-9, step)
    return [float(round(t, 10)) + 0.0 for t in ticks]


def _tick_text(v: float) -> str:
    """A tick's label in the reader's locale (the decimal comma in German)."""
    return written(f"{v:.10g}")


def _gaps(x: npt.NDArray[np.float64]) -> npt.NDArray[np.bool_]:
    """Points that start after a gap in ``x`` (more than 3 median steps): the line breaks."""
    dx = np.diff(x)
    ok = np.isfinite(dx) & (dx > 0)
    if ok.sum() < 2:
        return np.zeros(x.shape, dtype=bool)
    limit = 3.0 * float(np.median(dx[ok]))
    return np.concatenate([[False], dx > limit])


@dataclass(frozen=True)
class Level:
    """A horizontal band of a score plot: ``y0``-``y1`` in score units, its words and colour."""

    y0: float
    y1: float
    label: str
    colour: str


def line_chart(
    series: Mapping[str, tuple[npt.ArrayLike, npt.ArrayLike]],
    *,
    title: str,
    x_label: str,
    y_label: str,
    y_range: tuple[float, float] | None = None,
    width: int = 640,
    height: int = 220,
    max_points: int = 600,
    bands: Sequence[tuple[float, float, str]] = (),
    step: bool = False,
    time_axis: str = "",
    x_range: tuple[float, float] | None = None,
    levels: Sequence[Level] = (),
    y_ticks: Sequence[float] | None = None,
) -> str:
    """One polyline per named series of ``(x, y)``; NaN breaks a line. Returns ``<svg>``.

    ``bands``: ``(x0, x1, label)`` spans shaded behind the lines (critical intervals);
    ``step``: draw step lines (scores that hold a value until the next frame);
    ``time_axis``: names the time axis of ``x`` (``analysis``, ``recording``) and puts the
    x mapping on the ``<svg>`` (``data-x0``, ``data-x1`` in x units, ``data-left``,
    ``data-width`` in px) for the playback cursor (``/static/playback.js``);
    ``x_range``: the x axis' span (one time axis for every plot of a session), else the data's;
    ``levels``: horizontal bands behind the lines (a method's action levels on its own score
    scale), each labelled at the right edge; ``y_ticks``: the y tick values (default: round
    ones, :func:`nice_ticks`).
    """
    left, right, top, bottom = 48, 12, 40, 36
    pw, ph = width - left - right, height - top - bottom
    xs = [np.asarray(x, dtype=float) for x, _ in series.values()]
    ys = [np.asarray(y, dtype=float) for _, y in series.values()]
    finite_x = np.concatenate([x[np.isfinite(x)] for x in xs]) if xs else np.array([])
    if x_range is not None:
        x0, x1 = (float(v) for v in x_range)
    else:
        x0, x1 = (float(finite_x.min()), float(finite_x.max())) if finite_x.size else (0.0, 1.0)
    if y_range is None:
        finite_y = np.concatenate([y[np.isfinite(y)] for y in ys]) if ys else np.array([])
        y_range = (float(finite_y.min()), float(finite_y.max())) if finite_y.size else (0.0, 1.0)
    y0, y1 = y_range
    x1, y1 = (x1 if x1 > x0 else x0 + 1.0), (y1 if y1 > y0 else y0 + 1.0)

    def sx(v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return left + (v - x0) / (x1 - x0) * pw

    def sy(v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        return top + (1 - (v - y0) / (y1 - y0)) * ph

    axis = (
        f'data-time-axis="{escape(time_axis)}" data-x0="{x0:.6g}" data-x1="{x1:.6g}" '
        f'data-left="{left}" data-width="{pw}" data-top="{top}" data-height="{ph}" '
        if time_axis
        else ""
    )
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="plot" width="{width}" height="{height}" '
        f'viewBox="0 0 {width} {height}" role="img" {axis}{FONT} aria-label="{escape(title)}">',
        f'<text x="{left}" y="16" class="plot-title">{escape(title)}</text>',
        f'<rect x="{left}" y="{top}" width="{pw}" height="{ph}" fill="none" stroke="#999"/>',
    ]
    for lv in levels:
        lo, hi = (float(sy(np.array(v))[()]) for v in (min(max(lv.y1, y0), y1), max(lv.y0, y0)))
        parts.append(
            f'<g class="level" data-level="{escape(lv.label)}"><rect x="{left}" y="{lo:.1f}" '
            f'width="{pw}" height="{max(hi - lo, 0.0):.1f}" fill="{lv.colour}" '
            f'fill-opacity="0.18"/><text x="{left + pw - 3}" y="{lo + 11:.1f}" '
            f'text-anchor="end" fill="#555" font-size="9">{escape(lv.label)}</text></g>'
        )
    for b0, b1, label in bands:
        a, b = (float(v) for v in sx(np.clip(np.array([b0, b1], dtype=float), x0, x1)))
        parts.append(
            f'<rect class="band" x="{a:.1f}" y="{top}" width="{max(b - a, 1.0):.1f}" '
            f'height="{ph}" fill="#D55E00" fill-opacity="0.12">'
            f"<title>{escape(label)}</title></rect>"
        )
    for yv in y_ticks if y_ticks is not None else nice_ticks(y0, y1):
        ypx = float(sy(np.array(yv))[()])
        parts.append(
            f'<line class="grid" x1="{left}" y1="{ypx:.1f}" x2="{left + pw}" y2="{ypx:.1f}" '
            f'stroke="#e9ecef"/><text x="{left - 4}" y="{ypx + 4:.1f}" text-anchor="end">'
            f"{_tick_text(yv)}</text>"
        )
    for xv in nice_ticks(x0, x1, 7):
        xpx = float(sx(np.array(xv))[()])
        parts.append(
            f'<text x="{xpx:.1f}" y="{top + ph + 14}" text-anchor="middle">{_tick_text(xv)}</text>'
        )
    parts.append(
        f'<text x="{left + pw / 2:.1f}" y="{height - 4}" text-anchor="middle">'
        f"{escape(x_label)}</text>"
        f'<text x="12" y="{top + ph / 2:.1f}" transform="rotate(-90 12 {top + ph / 2:.1f})" '
        f'text-anchor="middle">{escape(y_label)}</text>'
    )
    legend: list[tuple[str, str]] = []
    for i, (name, x, y) in enumerate(zip(series, xs, ys, strict=True)):
        colour = PALETTE[i % len(PALETTE)]
        stride = max(1, x.size // max_points)
        xs_, ys_ = x[::stride], y[::stride].copy()
        px, py = sx(xs_), sy(ys_)
        if step and px.size > 1:
            px, py = np.repeat(px, 2)[1:], np.repeat(py, 2)[:-1]
            gap = np.repeat(_gaps(xs_), 2)[1:]
        else:
            gap = _gaps(xs_)
        if gap.any():  # no line across a stretch without data: insert a break there
            at = np.flatnonzero(gap)
            px, py = np.insert(px, at, np.nan), np.insert(py, at, np.nan)
        for run in _finite_runs(px, py):
            points = " ".join(f"{a:.1f},{b:.1f}" for a, b in run)
            parts.append(
                f'<polyline points="{points}" fill="none" stroke="{colour}" stroke-width="1.5"/>'
            )
        legend.append((name, colour))
    # The legend above the plot area, never over the data.
    lx = float(left)
    for name, colour in legend:
        parts.append(
            f'<g class="legend-item"><rect x="{lx:.1f}" y="{top - 12}" width="10" height="4" '
            f'fill="{colour}"/><text x="{lx + 13:.1f}" y="{top - 8}" fill="{colour}">'
            f"{escape(name)}</text></g>"
        )
        lx += 24 + 6.5 * len(name)
    parts.append("</svg>")
    return "".join(parts)


def _finite_runs(
    px: npt.NDArray[np.float64], py: npt.NDArray[np.float64]
) -> list[Sequence[tuple[float, float]]]:
    """The runs of consecutive points where both coordinates are finite (two points or more),
    each as ``[(x, y), ...]``: one polyline each, so NaN breaks a line."""
    ok = np.isfinite(px) & np.isfinite(py)
    edges = np.flatnonzero(np.diff(np.concatenate([[False], ok, [False]]).astype(np.int8)))
    xy = np.stack([px, py], axis=1)
    return [xy[a:b].tolist() for a, b in zip(edges[::2], edges[1::2], strict=True) if b - a > 1]


# --- skeletons -----------------------------------------------------------------------------

_LEFT_JOINTS = frozenset(j for j in Joint if "Left" in j.name)
_RIGHT_JOINTS = frozenset(j for j in Joint if "Right" in j.name)
_SIDE_COLOUR = {"left": PALETTE[0], "right": PALETTE[1], "mid": "#444"}


def _side(joint: int) -> str:
    return "left" if joint in _LEFT_JOINTS else "right" if joint in _RIGHT_JOINTS else "mid"


def body_axes(
    positions: npt.ArrayLike, up: npt.ArrayLike = (0.0, 1.0, 0.0)
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """``(forward, left, up)`` unit vectors of one ``(25, 3)`` skeleton: left from the hips (or
    shoulders) on the floor plane, forward = left × up. Falls back to world x/z."""
    p = np.asarray(positions, dtype=float)
    u = np.asarray(up, dtype=float) / np.linalg.norm(up)
    left = np.array([np.nan] * 3)
    for a, b in ((Joint.HipLeft, Joint.HipRight), (Joint.ShoulderLeft, Joint.ShoulderRight)):
        v = p[a] - p[b]
        v = v - (v @ u) * u
        if np.isfinite(v).all() and np.linalg.norm(v) > 1e-3:
            left = v / np.linalg.norm(v)
            break
    if not np.isfinite(left).all():
        left = np.array([1.0, 0.0, 0.0])
    return np.cross(left, u), left, u


def skeleton_views(
    positions: npt.ArrayLike,
    *,
    title: str,
    up: npt.ArrayLike = (0.0, 1.0, 0.0),
    target: npt.ArrayLike | None = None,
    width: int = 360,
    height: int = 230,
) -> str:
    """One skeleton ``(25, 3)`` (metres, NaN = missing) seen from its right side and from the
    front, scaled alike; ``target`` (a reach point) is drawn as a cross. Returns ``<svg>``."""
    p = np.asarray(positions, dtype=float)
    forward, left, u = body_axes(p, up)
    top, bottom = 22, 14
    panel = width / 2
    finite = np.isfinite(p).all(axis=1)
    pts = p[finite]
    extra = [np.asarray(target, dtype=float)] if target is not None else []
    cloud = np.vstack([pts, *extra]) if pts.size else np.zeros((1, 3))
    h = cloud @ u
    base = float(np.nanmin(h))
    span = max(float(np.nanmax(h)) - base, 1.9)
    scale = (height - top - bottom) / span
    centre = p[Joint.SpineBase] if finite[Joint.SpineBase] else cloud.mean(axis=0)
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="plot skeleton" width="{width}" '
        f'height="{height}" viewBox="0 0 {width} {height}" role="img" {FONT} '
        f'aria-label="{escape(title)}">',
        f'<text x="4" y="15" class="plot-title">{escape(title)}</text>',
    ]
    views = ((forward, _("side (facing right)")), (left, _("front")))
    for k, (axis, name) in enumerate(views):
        x_mid = panel * k + panel / 2

        def proj(
            q: npt.NDArray[np.float64], ax: npt.NDArray[np.float64] = axis, mid: float = x_mid
        ) -> tuple[float, float]:
            return (
                mid + float((q - centre) @ ax) * scale,
                height - bottom - (float(q @ u) - base) * scale,
            )

        parts.append(
            f'<line x1="{panel * k + 8:.1f}" y1="{height - bottom}" x2="{panel * (k + 1) - 8:.1f}"'
            f' y2="{height - bottom}" stroke="#bbb"/>'
            f'<text x="{x_mid:.1f}" y="{height - 2}" text-anchor="middle">{name}</text>'
        )
        for a, b in BONES:
            if finite[a] and finite[b]:
                (x1, y1), (x2, y2) = proj(p[a]), proj(p[b])
                colour = _SIDE_COLOUR[_side(int(b))]
                parts.append(
                    f'<line x1="{x1:.1f}" y1="{y1:.1f}" x2="{x2:.1f}" y2="{y2:.1f}" '
                    f'stroke="{colour}" stroke-width="2.5" stroke-linecap="round"/>'
                )
        if finite[Joint.Head]:
            hx, hy = proj(p[Joint.Head])
            parts.append(
                f'<circle cx="{hx:.1f}" cy="{hy:.1f}" r="{0.1 * scale:.1f}" fill="none" '
                f'stroke="#444" stroke-width="1.5"/>'
            )
        if target is not None:
            tx, ty = proj(np.asarray(target, dtype=float))
            parts.append(
                f'<path d="M{tx - 5:.1f},{ty - 5:.1f}L{tx + 5:.1f},{ty + 5:.1f}'
                f'M{tx - 5:.1f},{ty + 5:.1f}L{tx + 5:.1f},{ty - 5:.1f}" stroke="{PALETTE[2]}" '
                f'stroke-width="2"><title>{escape(_("target"))}</title></path>'
            )
    parts.append("</svg>")
    return "".join(parts)


# --- the rig from above --------------------------------------------------------------------

#: Kinect v2 depth camera: horizontal field of view and the body-tracking range.
KINECT_FOV_DEG = 70.6
KINECT_RANGE_M = (0.5, 4.5)


def rig_top_view(
    cameras: Mapping[str, npt.ArrayLike],
    *,
    title: str,
    labels: Mapping[str, str] | None = None,
    points: Mapping[str, npt.ArrayLike] | None = None,
    fov_deg: float = KINECT_FOV_DEG,
    range_m: tuple[float, float] = KINECT_RANGE_M,
    size: int = 420,
) -> str:
    """Cameras (``cam_to_world`` 4×4, world +y up) seen from above with their tracking wedges
    (``fov_deg`` wide, ``range_m`` near to far); world x to the right, z down the page (like the
    paper's figure 5, the master at the origin). ``labels`` add a line of quality per camera,
    ``points`` mark other positions (e.g. ground truth) as circles."""
    poses = {sid: np.asarray(m, dtype=float).reshape(4, 4) for sid, m in cameras.items()}
    near, far = range_m
    half = np.radians(fov_deg / 2)
    wedges: dict[str, npt.NDArray[np.float64]] = {}
    for sid, m in poses.items():
        look = m[:3, :3] @ np.array([0.0, 0.0, 1.0])
        heading = np.arctan2(look[0], look[2])
        arc = np.linspace(heading - half, heading + half, 13)
        ring = [np.stack([np.sin(arc), np.cos(arc)], axis=1) * r for r in (far, near)]
        wedges[sid] = np.vstack([ring[0], ring[1][::-1]]) + m[[0, 2], 3]
    marks = {k: np.asarray(v, dtype=float).reshape(-1)[[0, 2]] for k, v in (points or {}).items()}
    cloud = (
        np.vstack(
            [*wedges.values(), *(m[[0, 2], 3][None] for m in poses.values()), *marks.values()]
        )
        if poses or marks
        else np.zeros((1, 2))
    )
    lo, hi = cloud.min(axis=0) - 0.3, cloud.max(axis=0) + 0.3
    extent = float(max(hi - lo))
    pad, head, label_room = 10, 22, 110
    scale = (size - 2 * pad - label_room) / extent
    height = int(head + pad + (hi[1] - lo[1]) * scale + pad)

    def xy(v: npt.NDArray[np.float64]) -> tuple[float, float]:
        return pad + (v[0] - lo[0]) * scale, head + pad + (v[1] - lo[1]) * scale

    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="plot rig" width="{size}" '
        f'height="{height}" viewBox="0 0 {size} {height}" role="img" {FONT} '
        f'aria-label="{escape(title)}">',
        f'<text x="4" y="15" class="plot-title">{escape(title)}</text>',
    ]
    # metre grid
    for gx in np.arange(np.ceil(lo[0]), hi[0] + 1e-9):
        (a, b), (_, d) = xy(np.array([gx, lo[1]])), xy(np.array([gx, hi[1]]))
        parts.append(f'<line x1="{a:.1f}" y1="{b:.1f}" x2="{a:.1f}" y2="{d:.1f}" stroke="#eee"/>')
    for gz in np.arange(np.ceil(lo[1]), hi[1] + 1e-9):
        (a, b), (c, _) = xy(np.array([lo[0], gz])), xy(np.array([hi[0], gz]))
        parts.append(f'<line x1="{a:.1f}" y1="{b:.1f}" x2="{c:.1f}" y2="{b:.1f}" stroke="#eee"/>')
    for i, wedge in enumerate(wedges.values()):
        colour = PALETTE[i % len(PALETTE)]
        pts = " ".join("{:.1f},{:.1f}".format(*xy(v)) for v in wedge)
        parts.append(
            f'<polygon class="frustum" points="{pts}" fill="{colour}" fill-opacity="0.08" '
            f'stroke="{colour}" stroke-opacity="0.6"/>'
        )
    for i, (sid, m) in enumerate(poses.items()):
        colour = PALETTE[i % len(PALETTE)]
        cx, cy = xy(m[[0, 2], 3])
        parts.append(
            f'<rect class="camera" x="{cx - 5:.1f}" y="{cy - 5:.1f}" width="10" height="10" '
            f'fill="{colour}"><title>{escape(sid)}</title></rect>'
            f'<text x="{cx + 8:.1f}" y="{cy - 6:.1f}" fill="{colour}">{escape(sid)}</text>'
        )
        if labels and sid in labels:
            parts.append(
                f'<text x="{cx + 8:.1f}" y="{cy + 7:.1f}" fill="{colour}">'
                f"{escape(labels[sid])}</text>"
            )
    for name, v in marks.items():
        cx, cy = xy(v)
        parts.append(
            f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="7" fill="none" stroke="#000">'
            f"<title>{escape(name)}</title></circle>"
        )
    parts.append("</svg>")
    return "".join(parts)
