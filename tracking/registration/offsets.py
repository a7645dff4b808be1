"""Whether a pair's overlap determines its clock offset (estimated clocks only).

Without a shared time base each pair's clock offset comes from its own overlap
(:mod:`~tracking.registration.pairing`). A short stretch of walking, nearly straight, fits
several offsets equally well: along a straight line at constant speed a shift in time and a
shift of the pose along the line are the same thing, and two straight stretches seconds apart
match once one view is turned by 180 deg. Such a pair is placed seconds off in time and so
metres off in space, and a chain through it carries the error to every sensor behind it. Three
checks refuse such pairs, each from the data alone:

**The offset's own uncertainty** (:func:`offset_uncertainty`): the residual ``r_i = p_a(t_i) -
(R p_b(t_i + d) + t)`` is linearised in the rotation, the translation and the offset ``d``
together (``dr/dd = -R v_b``, ``v_b`` the neck's velocity from a local quadratic over
:data:`VELOCITY_S`, from centred windows only, narrower towards a run's ends and none narrower
than :data:`MIN_HALF_WIDTH`: an off-centre window extrapolates, and its bias on a curve would
pass for information), so that what the pose can absorb of a time shift is not counted as
information on ``d``: along a straight line at constant speed a time shift is a translation,
along a circle at constant speed a turn about its centre. The velocity is noisy, and its noise
would count as information (a noisy straight line is not straight). The noise's share is
measured on the residual itself, in which the path is gone and both views' errors remain,
whatever their kind (white, slowly varying, glitches, biases that change as the person turns):
the same information computed from the residual's velocity, turned as the pose turns b's. It
exceeds b's own share (it holds a's too); it is subtracted, and the offset counts as determined
only when what is left exceeds :data:`SIGNAL_TO_NOISE` times it. A walk whose offset only its
noise informs cannot get there: what is left is ``|y_b|^2 - |y_a - y_b|^2`` of the two views'
independent noise contributions ``y_a``, ``y_b``, which would have to point the same way within
18 deg in the many dimensions of a walk's velocity (on 3 s straight lines and circles, every
pace of 0.3-1.5 m/s, under every simulated kind of error at 1-15 mm it stays below 0.5 times
the share, under 1 mm of noise below 3 times; a 3 s figure of eight lies over 70 times above
it). The covariance is the cluster-robust sandwich ``H^-1 (sum_k g_k g_k^T) H^-1`` over
:data:`~tracking.registration.clocks.BLOCKS` consecutive blocks of the walk (Liang & Zeger
1986): blocks, not samples, because a walk's joint errors are correlated over seconds. Its 95 %
bound takes Student's t with ``BLOCKS - 1`` degrees of freedom, as every bound here (a spread
from four blocks is itself uncertain). The pair is refused when the offset is not determined or
that bound exceeds the reach of the time refinement (the offset is then one of many optima);
when it is within it but, times the person's walking speed, moves the person by more than the
registration's use limit (:data:`~tracking.registration.quality.MAX_AT_PERSON_CI95_MM`, the
limit of the degeneracy warning), the pair is kept with a warning.

**A rival offset** (:func:`rival`): every candidate offset of the speed cross-correlation is
refined locally and scored by the robust residual scale of its rigid fit, with the scale's
standard error over the same blocks. The pair is refused when a candidate further from the
chosen one than the time refinement reaches (a different optimum, not the same one) scores
within the 95 % bound of the chosen one's own score: the overlap cannot tell the two offsets
apart. (The rival's own spread is not added: a rival that fits some blocks and not others
spreads widely *because* it is wrong.)

**Loops** (:func:`loop_refusals`): offsets compose around a loop of pairs, ``o_ab + o_bc =
o_ac``. For every triangle of registered pairs the closure is compared with its 95 % bound
(the three offsets' uncertainties in quadrature, each at least the frame quantisation
``T / sqrt(12)``: a frame's instant is known to one frame period). A pair in a triangle that
does not close, and in none that does, is refused (repeated until no such pair is left); a
pair in a closed triangle is confirmed by it.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt
from scipy.stats import t as student_t

from tracking.registration.capture import NeckTrack
from tracking.registration.clocks import BLOCKS
from tracking.registration.pairing import Pairs, pair, shifted
from tracking.registration.quality import MAX_AT_PERSON_CI95_MM
from tracking.registration.rigid import RigidFit, apply, fit, fit_robust

FloatArray = npt.NDArray[np.float64]

#: Two-sided 95 % quantile of Student's t with ``BLOCKS - 1`` degrees of freedom: every
#: standard error here is estimated from :data:`BLOCKS` blocks of the walk.
T95: Final = float(student_t.ppf(0.975, BLOCKS - 1))
#: Nominal frame period (s) of the sensors (Kinect v2, Azure Kinect: 30 Hz).
FRAME_S: Final = 1.0 / 30.0
#: Span (s) of the local quadratic that gives the neck's velocity (the neck error's
#: correlation time, :data:`~tracking.registration.quality.CORRELATED_SAMPLES`).
VELOCITY_S: Final = 0.5
#: How many times the noise's share the offset's information must exceed it by (module
#: docstring): a share that only the noise lends reaches it by chance in practice never.
SIGNAL_TO_NOISE: Final = 10.0
#: The narrowest centred window (half width, samples) a velocity is taken from (the samples
#: nearer a run's ends are left out): a window's own bias on a curve grows with its width, and
#: between this one and the widest it differs too little to pass for information (a circle
#: under 1 mm of noise stays below 3 times its noise's share), while a walk between gaps
#: keeps most of its samples.
MIN_HALF_WIDTH: Final = 4


@dataclass(frozen=True)
class OffsetUncertainty:
    """``sd_ns``: the offset's standard uncertainty with the pose free; ``speed_mps``: the
    person's median speed over the overlap; ``at_person_mm``: the 95 % bound of the offset
    times that speed (how far the offset's uncertainty moves the person)."""

    sd_ns: float
    speed_mps: float
    at_person_mm: float

    def determined(self, reach_ns: float) -> bool:
        """Whether the offset's 95 % bound lies within ``reach_ns``, how far the time
        refinement searches: beyond it the optimum found is one of many."""
        return T95 * self.sd_ns <= reach_ns

    @property
    def usable(self) -> bool:
        """Whether the offset's uncertainty moves the person by no more than the use limit."""
        return self.at_person_mm <= MAX_AT_PERSON_CI95_MM

    def reason(self, reach_ns: float) -> str:
        if not np.isfinite(self.sd_ns):
            return (
                "the overlap does not determine the clock offset: the walk the two views "
                "share is, within its noise, a straight line or a circle at constant pace, "
                "along which a shift in time is a shift of the pose; walk longer through both "
                "views, a figure of eight"
            )
        return (
            f"the overlap does not determine the clock offset: its 95 % bound "
            f"+-{T95 * self.sd_ns / 1e6:.0f} ms exceeds the +-{reach_ns / 1e6:.0f} ms the "
            f"time refinement searches (at {self.speed_mps:.2f} m/s walking it moves the person "
            f"by {self.at_person_mm:.0f} mm); walk longer through both views, a figure of eight"
        )

    def warning(self) -> str:
        return (
            f"the clock offset's 95 % bound +-{T95 * self.sd_ns / 1e6:.0f} ms moves the person "
            f"by {self.at_person_mm:.0f} mm at {self.speed_mps:.2f} m/s (over "
            f"{MAX_AT_PERSON_CI95_MM:.0f} mm): walk longer through both views, a figure of eight"
        )


def _skew(v: FloatArray) -> FloatArray:
    """``(N, 3, 3)`` cross-product matrices of ``(N, 3)`` vectors."""
    z = np.zeros(len(v))
    return np.stack(
        [
            np.stack([z, -v[:, 2], v[:, 1]], axis=1),
            np.stack([v[:, 2], z, -v[:, 0]], axis=1),
            np.stack([-v[:, 1], v[:, 0], z], axis=1),
        ],
        axis=1,
    )


def centred_velocity(y: FloatArray, step_s: float) -> FloatArray:
    """``(M, 3)`` velocity (per s) of ``y`` ``(M, 3)`` sampled every ``step_s`` s: at each
    sample the slope of the least-squares line (the derivative of the local quadratic,
    Savitzky-Golay) through the widest window centred on it that fits the run, at most
    :data:`VELOCITY_S` wide; ``nan`` at the first and last sample. Centred windows only: at a
    run's ends an off-centre window extrapolates, and its bias on a curve would pass for
    information on the offset."""
    m = len(y)
    half = (round(VELOCITY_S / FRAME_S) | 1) // 2
    i = np.arange(m)
    k = np.minimum(np.minimum(i, m - 1 - i), half)
    out = np.full((m, 3), np.nan)
    for h in range(1, half + 1):
        at = np.flatnonzero(k == h)
        if not at.size:
            continue
        acc = np.zeros((len(at), 3))
        for j in range(1, h + 1):
            acc += j * (y[at + j] - y[at - j])
        out[at] = acc / (2.0 * sum(j * j for j in range(1, h + 1)) * step_s)
    return out


def offset_uncertainty(
    pairs: Pairs, b_to_a: FloatArray, *, blocks: int = BLOCKS
) -> OffsetUncertainty | None:
    """The clock offset's uncertainty of a registered pair (module docstring): ``pairs`` at
    the chosen offset, ``b_to_a`` ``(4, 4)`` the pose. ``None`` when fewer than
    ``4 * blocks`` paired samples lie inside gap-free runs longer than :data:`VELOCITY_S`
    (no velocity)."""
    t = pairs.t_ns.astype(np.float64) / 1e9
    nb = pairs.neck_b
    r_ab, tr = b_to_a[:3, :3], b_to_a[:3, 3]
    # b's neck in a's frame and the residual at the pose (both views' noise, the path gone).
    pb_all = nb @ r_ab.T + tr
    res_all = pairs.neck_a - pb_all
    # The velocities of each gap-free run from centred windows only (module docstring).
    cuts = np.flatnonzero(np.diff(t) >= 2.5 * FRAME_S) + 1
    inner_l, v_l, dres_l = [], [], []
    for run in np.split(np.arange(len(t)), cuts):
        if len(run) < 2 * MIN_HALF_WIDTH + 1:
            continue
        step = float(np.mean(np.diff(t[run])))
        keep = slice(MIN_HALF_WIDTH, len(run) - MIN_HALF_WIDTH)
        v_l.append(centred_velocity(pb_all[run], step)[keep])
        dres_l.append(centred_velocity(res_all[run], step)[keep])
        inner_l.append(run[keep])
    if not inner_l or sum(len(r) for r in inner_l) < 4 * blocks:
        return None
    inner = np.concatenate(inner_l)
    v = np.concatenate(v_l)
    pb, res = pb_all[inner], res_all[inner]
    eye = np.broadcast_to(-np.eye(3), (len(inner), 3, 3))
    jac = np.concatenate([_skew(pb), eye, -v[:, :, None]], axis=2)  # (n, 3, 7)
    h = np.einsum("nki,nkj->ij", jac, jac)
    speed = float(np.median(np.linalg.norm(v, axis=1)))
    try:
        coef = np.linalg.solve(h[:6, :6], h[:6, 6])
    except np.linalg.LinAlgError:
        return OffsetUncertainty(float("inf"), speed, float("inf"))
    # The offset's information once the pose is profiled out (Schur complement): none when
    # the pose absorbs every time shift (a straight walk at constant speed).
    schur = h[6, 6] - h[6, :6] @ coef
    # What of it is noise: the same for the residual's velocity (the views' noise and their
    # disagreement, which no time shift aligns), turned as the pose turns b's velocity
    # (-v = pb x coef[:3] - coef[3:] at best).
    noise_v = np.concatenate(dres_l) - np.cross(coef[:3], res)
    basis, _ = np.linalg.qr(jac[:, :, :6].reshape(-1, 6))
    flat = noise_v.reshape(-1)
    noise = float(flat @ flat - np.sum((basis.T @ flat) ** 2))
    if not schur - noise > max(SIGNAL_TO_NOISE * noise, 1e-9 * h[6, 6]):
        return OffsetUncertainty(float("inf"), speed, float("inf"))
    h[6, 6] -= noise
    h_inv = np.linalg.inv(h)
    edges = np.quantile(pairs.t_ns[inner], np.linspace(0.0, 1.0, blocks + 1))
    block = np.clip(np.searchsorted(edges, pairs.t_ns[inner], side="right") - 1, 0, blocks - 1)
    g = np.stack([np.einsum("nki,nk->i", jac[block == k], res[block == k]) for k in range(blocks)])
    g = g - g.mean(axis=0)
    cov = h_inv @ (g.T @ g) @ h_inv * blocks / (blocks - 1)
    sd_s = float(np.sqrt(max(cov[6, 6], 0.0)))
    return OffsetUncertainty(sd_s * 1e9, speed, T95 * sd_s * speed * 1000.0)


@dataclass(frozen=True)
class ScoredOffset:
    """A candidate clock offset (ns) after local refinement, its fit's robust residual scale
    (m) with the scale's standard error over blocks of the walk, and its paired samples."""

    offset_ns: int
    scale_m: float
    scale_sd_m: float
    n_pairs: int


def block_scale_sd(
    t_ns: npt.NDArray[np.int64], residuals_m: FloatArray, blocks: int = BLOCKS
) -> float:
    """Standard error (m) of a robust residual scale (``1.4826 median |r|``) from its values
    on ``blocks`` consecutive blocks of the walk (``inf`` with too few samples)."""
    if len(t_ns) < 4 * blocks:
        return float("inf")
    edges = np.quantile(t_ns, np.linspace(0.0, 1.0, blocks + 1))
    block = np.clip(np.searchsorted(edges, t_ns, side="right") - 1, 0, blocks - 1)
    per = [1.4826 * float(np.median(residuals_m[block == k])) for k in range(blocks)]
    return float(np.std(per, ddof=1) / np.sqrt(blocks))


def rival(best: ScoredOffset, scored: list[ScoredOffset], reach_ns: float) -> str | None:
    """Why the overlap cannot tell ``best`` from another optimum of ``scored`` (module
    docstring), or ``None`` when it can. ``reach_ns``: how far the time refinement moves an
    offset (candidates closer than that are the same optimum)."""
    for c in sorted(scored, key=lambda s: s.scale_m):
        if c is best or abs(c.offset_ns - best.offset_ns) <= reach_ns:
            continue
        if not np.isfinite(c.scale_m):
            continue
        bound = T95 * best.scale_sd_m
        if c.scale_m - best.scale_m <= bound:
            return (
                f"another clock offset fits as well: {c.offset_ns / 1e9:+.2f} s (residual "
                f"scale {c.scale_m * 1000:.0f} mm) against the chosen "
                f"{best.offset_ns / 1e9:+.2f} s ({best.scale_m * 1000:.0f} mm), within the "
                f"chosen one's 95 % bound {bound * 1000:.0f} mm; walk longer through both "
                "views, along curves"
            )
    return None


@dataclass(frozen=True)
class ClockEdge:
    """A registered pair's clock offset for the loop check: b's clock reads ``t_a +
    offset_ns``; ``sd_ns`` its standard uncertainty (``None``: unknown)."""

    a: str
    b: str
    offset_ns: int
    sd_ns: float | None


def loop_refusals(edges: list[ClockEdge]) -> dict[frozenset[str], str]:
    """The pairs the loops refuse (module docstring), ``{frozenset((a, b)): reason}``."""
    quant_ns = FRAME_S / np.sqrt(12.0) * 1e9
    by_pair: dict[frozenset[str], ClockEdge] = {frozenset((e.a, e.b)): e for e in edges}

    def off(u: str, v: str) -> tuple[int, float]:
        """v's clock minus u's (ns) and its variance."""
        e = by_pair[frozenset((u, v))]
        sd = max(e.sd_ns if e.sd_ns is not None else quant_ns, quant_ns)
        return (e.offset_ns if (e.a, e.b) == (u, v) else -e.offset_ns), sd * sd

    refused: dict[frozenset[str], str] = {}
    nodes = sorted({n for e in edges for n in (e.a, e.b)})
    while True:
        live = {k for k in by_pair if k not in refused}
        closed: dict[frozenset[str], list[str]] = {k: [] for k in live}
        broken: dict[frozenset[str], list[str]] = {k: [] for k in live}
        for u, v, w in itertools.combinations(nodes, 3):
            sides = [frozenset((u, v)), frozenset((v, w)), frozenset((u, w))]
            if not all(s in live for s in sides):
                continue
            (o1, v1), (o2, v2), (o3, v3) = off(u, v), off(v, w), off(u, w)
            closure = o1 + o2 - o3
            bound = T95 * float(np.sqrt(v1 + v2 + v3))
            text = f"{u}-{v}-{w} by {closure / 1e6:+.0f} ms (95 % bound {bound / 1e6:.0f} ms)"
            for s in sides:
                (closed if abs(closure) <= bound else broken)[s].append(text)
        new = {k: b for k, b in broken.items() if b and not closed[k]}
        if not new:
            return refused
        for k, b in new.items():
            refused[k] = (
                "its clock offset contradicts the loop(s) of pairs "
                f"{'; '.join(b)}, and no loop that closes confirms it"
            )


def grid_minimum(grid: npt.NDArray[np.float64], costs: npt.NDArray[np.float64]) -> float | None:
    """Where ``costs`` (over the evenly spaced ``grid``, ``inf`` where not defined) is least:
    the grid point, moved to the vertex of the parabola through it and its two neighbours
    when both are finite and the parabola opens upwards; ``None`` when no cost is finite."""
    if not np.isfinite(costs).any():
        return None
    k = int(np.argmin(costs))
    frac = 0.0
    if 0 < k < len(grid) - 1 and np.isfinite(costs[k - 1 : k + 2]).all():
        y0, y1, y2 = costs[k - 1 : k + 2]
        den = y0 - 2 * y1 + y2
        frac = 0.5 * (y0 - y2) / den if den > 0 else 0.0
    return float(grid[k] + frac * (grid[1] - grid[0]))


def scored_candidates(
    a: NeckTrack,
    b: NeckTrack,
    candidates: list[int],
    *,
    reach_ms: float,
    min_pairs: int,
    max_gap_ns: int,
    seed: int = 0,
) -> list[ScoredOffset]:
    """Every candidate offset (ns) refined within +-``reach_ms`` (grid of 10 ms on the
    least-squares residual, then a parabola) and scored by its robust fit (scale and the
    scale's block standard error; ``inf`` with fewer than ``min_pairs`` pairs)."""
    step = 10.0
    deltas = np.arange(-reach_ms, reach_ms + 1e-9, step)
    out: list[ScoredOffset] = []
    for cand in candidates:
        costs = np.full(len(deltas), np.inf)
        for i, d in enumerate(deltas):
            p = pair(a, shifted(b, cand + int(d * 1e6)), max_gap_ns=max_gap_ns)
            if len(p) >= min_pairs:
                t = fit(p.neck_b, p.neck_a, model="full")
                costs[i] = float(np.mean(np.sum((p.neck_a - apply(t, p.neck_b)) ** 2, axis=1)))
        best_ms = grid_minimum(deltas, costs)
        if best_ms is None:
            out.append(ScoredOffset(int(cand), float("inf"), float("inf"), 0))
            continue
        off = int(cand + round(best_ms * 1e6))
        p = pair(a, shifted(b, off), max_gap_ns=max_gap_ns)
        res = None
        if len(p) >= min_pairs:
            res = fit_robust(
                p.neck_b, p.neck_a, model="full", threshold_m=0.15, iterations=100,
                rng=np.random.default_rng(seed),
            )  # fmt: skip
        if not isinstance(res, RigidFit):
            out.append(ScoredOffset(off, float("inf"), float("inf"), len(p)))
            continue
        sd = block_scale_sd(p.t_ns, res.residuals_m)
        out.append(ScoredOffset(off, res.scale_m, sd, len(p)))
    return out
