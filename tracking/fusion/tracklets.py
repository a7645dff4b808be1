"""Offline association: every sensor's bodies cut into tracklets, tracklets joined into persons.

A *tracklet* is one sensor's body under one tracking id over consecutive frames: it ends where
the id is missing from a frame, at a gap longer than ``max_gap_ns`` or where the body centre
jumps further than a person moves in one frame (``jump_m``). The SDK keeps a tracking id on
one person, so a tracklet is one person; the offline question is only which tracklets are the
same person, and a recording gives every tracklet's whole life to decide it.

Tracklets are taken longest first (the persons are built from the tracklets whose medians
say most). A tracklet joins the person whose centre (the mean of the person's tracklets'
centres, :func:`~tracking.fusion.associate.body_centres`, at the fusion instants) is nearest
in the *median* horizontal distance over all the instants both have, if that median is
within ``view_gate_m``, the person has no other tracklet of the same sensor at the same time,
and the person's bone lengths (the median of its tracklets') do not contradict the
tracklet's (the live tracker's appearance scale and gate,
:func:`~tracking.fusion.associate.appearance_scale`; a scale read from ``n`` of the 24 bones,
a body half hidden, has its spread widened by ``sqrt(24 / n)``); the cost is the squared median
distance over the gate plus the scale's ``z^2`` (1 when unknown). A median over the whole overlap is
not fooled by two workers passing within a few cm of each other, which a tick-by-tick gate
must guard against; where a short tracklet falls into the crossing, the bones decide.

A tracklet that overlaps no person joins a person unseen meanwhile, last seen before it
began or next seen after it ended, within reach on each side (``gate_m`` plus
``reacquire_speed`` times the time unseen within ``keep_s``, ``reacquire_m`` plus the same
beyond, up to ``reacquire_s``), with the live tracker's cost ``2 ln(reach / reacquire_m) +
(d / reach)^2`` (:mod:`~tracking.fusion.associate`) per side plus the appearance term; else
it starts a new person. Then two persons whose centres stay within ``view_gate_m`` (median over
their common instants) and who never hold tracklets of one sensor at the same instant are one
person seen twice and are merged (the younger id goes). Persons seen fewer than
``confirm_ticks`` instants are dropped.

The loops run over tracklets (a few per person and minute), not over instants.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from tracking.conventions import NS_PER_S
from tracking.fusion.associate import AssociationConfig, appearance_scale

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


@dataclass(frozen=True)
class Tracklets:
    """Tracklets of all sensors: per tracklet ``sensor`` (K,), first and last instant index
    ``first`` / ``last`` (K,), and ``centre`` (K,) arrays of the body centre (world, m) at
    instants ``first..last`` (``(n_k, 3)``, NaN where the tracklet has no body then), and
    ``bones`` (K,) its median bone lengths (24,) over its frames with both joints Tracked
    (NaN where none)."""

    sensor: IntArray
    first: IntArray
    last: IntArray
    centre: list[FloatArray]
    bones: list[FloatArray]


def _horizontal(a: FloatArray, b: FloatArray) -> FloatArray:
    return np.asarray(np.hypot(a[..., 0] - b[..., 0], a[..., 2] - b[..., 2]))


def _person_bones(bones: list[FloatArray]) -> FloatArray:
    """``(24,)`` median over a person's tracklets' bone lengths (NaN where none knows one)."""
    arr = np.asarray(bones)
    known = np.isfinite(arr)
    out = np.full(arr.shape[1], np.nan)
    some = known.any(axis=0)
    if some.any():
        out[some] = np.nanmedian(arr[:, some], axis=0)
    return out


def _appearance(mine: FloatArray, theirs: FloatArray, c: AssociationConfig) -> float | None:
    """``z^2`` of the bone-length scale (:func:`appearance_scale`), 1 when unknown, ``None``
    beyond the appearance gate (someone else)."""
    scale = appearance_scale(mine, theirs, c.appearance_min_bones)
    if np.isnan(scale):
        return 1.0
    # The gate is set for whole bodies; a scale read from fewer bones (a body half hidden)
    # is that much less certain: its spread grows as one over the root of the bones shared.
    shared = int((np.isfinite(mine) & np.isfinite(theirs)).sum())
    sigma = c.appearance_sigma * np.sqrt(max(len(mine) / max(shared, 1), 1.0))
    z = (scale - 1.0) / sigma
    return None if abs(z) > c.appearance_gate else z * z


def associate_tracklets(
    tracklets: Tracklets, n_ticks: int, period_ns: int, config: AssociationConfig
) -> IntArray:
    """``(K,)`` the person index (0, 1, ... in order of first appearance) of every tracklet;
    -1 for tracklets of persons dropped (seen too briefly). See the module docstring."""
    c = config
    k_n = tracklets.sensor.shape[0]
    owner = np.full(k_n, -1, dtype=np.int64)
    sums: list[FloatArray] = []  # per person (T, 3) sum of tracklet centres
    counts: list[IntArray] = []  # per person (T,) tracklets with a centre
    spans: list[list[tuple[int, int, int]]] = []  # per person (sensor, first, last)
    looks: list[list[FloatArray]] = []  # per person its tracklets' bone lengths
    period_s = period_ns / NS_PER_S
    length = tracklets.last - tracklets.first
    for k in np.argsort(-length, kind="stable").tolist():
        a, b, s = int(tracklets.first[k]), int(tracklets.last[k]), int(tracklets.sensor[k])
        cen = tracklets.centre[k]
        ok = np.isfinite(cen).all(axis=1)
        if not ok.any():
            continue
        mine = tracklets.bones[k]
        best, best_cost = -1, np.inf
        overlapping = False
        for p in range(len(sums)):
            if any(ss == s and fa <= b and a <= fb for ss, fa, fb in spans[p]):
                continue
            n = counts[p][a : b + 1]
            both = ok & (n > 0)
            if not both.any():
                continue
            mean = sums[p][a : b + 1][both] / n[both, None]
            d = float(np.median(_horizontal(cen[both], mean)))
            if d >= c.view_gate_m:
                continue
            look = _appearance(mine, _person_bones(looks[p]), c)
            if look is None:
                continue
            overlapping = True
            cost = (d / c.view_gate_m) ** 2 + look
            if cost < best_cost:
                best, best_cost = p, cost
        if not overlapping:
            i0, i1 = np.flatnonzero(ok)[[0, -1]]
            t_a, t_b = a + int(i0), a + int(i1)
            for p in range(len(sums)):
                if counts[p][a : b + 1].any():
                    continue  # seen meanwhile: the overlap test above has said no
                if any(ss == s and fa <= b and a <= fb for ss, fa, fb in spans[p]):
                    continue
                look = _appearance(mine, _person_bones(looks[p]), c)
                if look is None:
                    continue
                cost, sides = look, 0
                before = np.flatnonzero(counts[p][:t_a])
                after = np.flatnonzero(counts[p][t_b + 1 :])
                for seen_at, at, gap in (
                    (int(before[-1]) if before.size else -1, cen[i0], 0),
                    (t_b + 1 + int(after[0]) if after.size else -1, cen[i1], 1),
                ):
                    if seen_at < 0:
                        continue
                    unseen = abs((t_a if gap == 0 else t_b) - seen_at) * period_s
                    if unseen > c.reacquire_s:
                        continue
                    if unseen <= c.keep_s:
                        reach = c.gate_m + c.reacquire_speed * max(unseen - 0.1, 0.0)
                    else:
                        reach = c.reacquire_m + c.reacquire_speed * unseen
                    d = float(_horizontal(at, sums[p][seen_at] / counts[p][seen_at]))
                    if d >= reach:
                        cost = np.inf
                        break
                    cost += 2.0 * np.log(max(reach / c.reacquire_m, 1.0)) + (d / reach) ** 2
                    sides += 1
                if sides and cost / sides < best_cost:
                    best, best_cost = p, cost / sides
        if best < 0:
            sums.append(np.zeros((n_ticks, 3)))
            counts.append(np.zeros(n_ticks, dtype=np.int64))
            spans.append([])
            looks.append([])
            best = len(sums) - 1
        owner[k] = best
        idx = np.arange(a, b + 1)[ok]
        sums[best][idx] += cen[ok]
        counts[best][idx] += 1
        spans[best].append((s, a, b))
        if np.isfinite(mine).sum() >= c.appearance_min_bones:
            looks[best].append(mine)
    owner = _merge_duplicates(owner, sums, counts, spans, c)
    # Drop persons seen too briefly; number the rest in order of first appearance.
    keep = [p for p in range(len(sums)) if (counts[p] > 0).sum() >= c.confirm_ticks]
    firsts = {p: int(np.flatnonzero(counts[p])[0]) for p in keep}
    order = sorted(keep, key=lambda p: firsts[p])
    new = np.full(len(sums) + 1, -1, dtype=np.int64)
    for i, p in enumerate(order):
        new[p] = i
    return np.where(owner >= 0, new[owner], -1)


def _merge_duplicates(
    owner: IntArray,
    sums: list[FloatArray],
    counts: list[IntArray],
    spans: list[list[tuple[int, int, int]]],
    c: AssociationConfig,
) -> IntArray:
    """Merge pairs of persons that are one person seen twice (module docstring)."""
    alive = [True] * len(sums)
    merged = True
    while merged:
        merged = False
        for p in range(len(sums)):
            for q in range(p + 1, len(sums)):
                if not (alive[p] and alive[q]):
                    continue
                both = (counts[p] > 0) & (counts[q] > 0)
                if not both.any():
                    continue
                if any(
                    sp == sq and fp <= lq and fq <= lp
                    for sp, fp, lp in spans[p]
                    for sq, fq, lq in spans[q]
                ):
                    continue
                mp = sums[p][both] / counts[p][both, None]
                mq = sums[q][both] / counts[q][both, None]
                if float(np.median(_horizontal(mp, mq))) >= c.view_gate_m:
                    continue
                sums[p] += sums[q]
                counts[p] += counts[q]
                spans[p] += spans[q]
                counts[q][:] = 0
                alive[q] = False
                owner = np.where(owner == q, p, owner)
                merged = True
    return owner
