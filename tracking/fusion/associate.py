"""Which bodies of which sensors are the same person, with a person id that stays.

Every tick, each sensor's bodies are matched to the persons being tracked:

1. *Sticky*: a body whose (sensor, tracking id) belonged to a person at the last tick stays
   with it while its centre is within ``sticky_gate_m`` of the person's predicted centre
   (constant velocity). This keeps ids through crossings and close encounters.
2. *Assignment*: the remaining bodies of each sensor are matched to the persons that sensor
   does not yet contribute to, minimising the summed horizontal centre distance
   (``scipy.optimize.linear_sum_assignment``), each pair gated at ``gate_m`` (plus
   ``reacquire_speed`` times the time the person has gone unseen, up to ``keep_s``). A person
   that other sensors' sticky bodies place this tick is measured: the distance is to their
   mean and the gate ``view_gate_m`` (one person's bodies of different sensors lie within
   0.22 m of each other on the simulator; a second worker passing 0.44 m away is someone
   else).
3. *New persons*: bodies left over are clustered across sensors (one body per sensor per
   cluster, within ``gate_m``); a cluster within reach of where a person was lost less than
   ``reacquire_s`` ago (``reacquire_m`` plus ``reacquire_speed`` times the time lost: the
   person may have walked on unseen) takes that person's id back (re-acquisition), otherwise
   it gets a new id. A new person is reported after ``confirm_ticks`` ticks (it is tracked
   from the start).

Appearance at re-acquisition: a person lost keeps its learnt bone lengths ``l_r`` (24,)
(:class:`~tracking.fusion.filter.BoneModel`). A body re-appears at a frustum edge with few
joints tracked, so when a lost person with known bones is within reach the decision waits:
the new person is tracked under a provisional id and not reported (*settling*) until its own
learnt lengths ``l_m`` have ``appearance_min_bones`` bones, at most ``appearance_hold_s``.
Then the least-squares scale ``s = sum(l_m l_r) / sum(l_r^2)`` over the bones both have
(long bones count most; a bone's noise is a few cm whatever its length) gives the cost of
each lost person

    ``c = 2 ln(reach / reacquire_m) + (d / reach)^2 + ((s - 1) / appearance_sigma)^2``

(``d`` the horizontal distance between where it was lost and where the body re-appeared,
``reach`` how far it may have walked since: the log term is the area it may be in, so one
lost long ago counts less than one just lost; ``z^2 = 1``, a true match's expectation, when
``s`` is unknown). The lost person of least
cost takes its id back; one whose scale is off by more than ``appearance_gate`` sigmas is
someone else. With the appearance known on both sides the memory lasts
``reacquire_appearance_s`` instead of ``reacquire_s``: the bones still say who it is when the
position no longer can. The engine keeps the person's filter and bones through the renaming
(:attr:`PersonTracker.renamed`).

A person no sensor sees for ``keep_s`` is lost. Two persons whose centres stay within
``merge_m`` for ``merge_s`` are one person seen twice (e.g. before the views agreed): the
younger id is dropped; not while some sensor sees them as two bodies (nor ``apart_s`` after):
two workers do pass within a few cm of each other. At most six persons (``MAX_BODIES``) are
tracked at once.

Body centres are the mean of the spine joints (SpineBase, SpineMid, SpineShoulder): they are
the same in a mirrored view and the least occluded.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt
from scipy.optimize import linear_sum_assignment

from tracking import lastaxis
from tracking.body import BONES, Joint
from tracking.conventions import MAX_BODIES, NS_PER_S

FloatArray = npt.NDArray[np.float64]

_CENTRE: Final = np.array([int(Joint.SpineBase), int(Joint.SpineMid), int(Joint.SpineShoulder)])
_BIG: Final = 1e6
#: Up to this many bodies :func:`body_centres` sums with numpy's reductions (fewer calls).
_FEW_BODIES: Final = 64
#: An instant later than any (ns); its negation is earlier than any.
_NEVER: Final = np.iinfo(np.int64).max // 4


@dataclass(frozen=True)
class AssociationConfig:
    """Gates (m, horizontal) and times (s) of the person tracker (see the module docstring)."""

    gate_m: float = 0.5
    view_gate_m: float = 0.3
    sticky_gate_m: float = 0.9
    keep_s: float = 1.0
    reacquire_s: float = 30.0
    reacquire_m: float = 1.0
    reacquire_speed: float = 1.5
    confirm_ticks: int = 2
    merge_m: float = 0.2
    max_persons: int = MAX_BODIES
    appearance_sigma: float = 0.03
    appearance_gate: float = 2.5
    appearance_min_bones: int = 6
    reacquire_appearance_s: float = 60.0
    appearance_hold_s: float = 1.0
    appearance_frames: int = 5
    merge_s: float = 1.0
    apart_s: float = 2.0


def body_centres(positions: FloatArray) -> FloatArray:
    """``(..., 3)`` mean of the spine joints of bodies ``(..., 25, 3)`` (NaN joints skipped)."""
    p = positions[..., _CENTRE, :]
    ok = lastaxis.all_finite(p)
    q = np.where(ok[..., None], p, 0.0)
    if ok.size <= _FEW_BODIES * 3:
        # A tick's few bodies: numpy's sums over the joint axis, which add in the same order
        # as the written-out ones below, in two calls instead of four.
        n = ok.sum(axis=-1)
        s = q.sum(axis=-2)
    else:
        # Many bodies (the batch path): written out, the 3-long reductions cost numpy more.
        o = ok.view(np.uint8)
        n = o[..., 0] + o[..., 1] + o[..., 2]
        s = q[..., 0, :] + q[..., 1, :] + q[..., 2, :]
    return np.asarray(s / np.where(n > 0, n, np.nan)[..., None])


def appearance_scale(measured: FloatArray, reference: FloatArray, min_bones: int) -> float:
    """Least-squares scale ``s = sum(l_m l_r) / sum(l_r^2)`` of ``measured`` bone lengths
    (24,) against ``reference`` (24,) over the bones both have (NaN: unknown); NaN when they
    share fewer than ``min_bones``."""
    ok = np.isfinite(measured) & np.isfinite(reference) & (reference > 0)
    if int(ok.sum()) < min_bones:
        return float("nan")
    lm, lr = measured[ok], reference[ok]
    return float(np.dot(lm, lr) / np.dot(lr, lr))


@dataclass
class LostPerson:
    """A person no sensor has seen for ``keep_s``: its id, where and when it was lost, and its
    learnt bone lengths ``bones`` (24,) m (NaN: not learnt)."""

    person_id: int
    centre: FloatArray
    lost_ns: int
    bones: FloatArray


def _horizontal_distance(a: FloatArray, b: FloatArray) -> FloatArray:
    dx = a[..., 0] - b[..., 0]
    dz = a[..., 2] - b[..., 2]
    return np.asarray(np.sqrt(dx * dx + dz * dz))


class PersonTracker:
    """Person slots ``P`` (``max_persons``) over sensors ``S``.

    Per slot: ``active``, ``person_id``, ``centre`` / ``velocity`` (world, m and m/s),
    ``last_ns`` (last tick with a body), ``ticks`` (ticks with a body), ``lateral`` (the fused
    right-to-left axis, the facing prior). ``member`` (S, P) holds the tracking id each sensor
    contributed to each person at the last tick (``member_ok`` marks it set). ``lost``: the
    persons lost recently, for re-acquisition (with their bone lengths).
    """

    def __init__(self, n_sensors: int, config: AssociationConfig) -> None:
        p = config.max_persons
        self.config = config
        self.active = np.zeros(p, dtype=bool)
        self.person_id = np.zeros(p, dtype=np.int64)
        self.centre = np.full((p, 3), np.nan)
        self.velocity = np.zeros((p, 3))
        self.last_ns = np.zeros(p, dtype=np.int64)
        self.ticks = np.zeros(p, dtype=np.int64)
        self.lateral = np.full((p, 3), np.nan)
        self.member = np.zeros((n_sensors, p), dtype=np.uint64)
        self.member_ok = np.zeros((n_sensors, p), dtype=bool)
        self.lost: list[LostPerson] = []
        #: Slots under a provisional id until their bones say who they are (module docstring),
        #: where and when their body appeared; ``renamed``: slots whose id changed that way
        #: at the last update (the engine keeps their state).
        self.settling = np.zeros(p, dtype=bool)
        self.appeared = np.full((p, 3), np.nan)
        self.appeared_ns = np.zeros(p, dtype=np.int64)
        self.renamed = np.zeros(p, dtype=bool)
        #: (P, P) the last instant one sensor saw the two persons as two bodies, and since when
        #: they have been within ``merge_m`` (see :meth:`_duplicates`).
        self.apart_ns = np.full((p, p), -_NEVER, dtype=np.int64)
        self.close_ns = np.full((p, p), _NEVER, dtype=np.int64)
        self.next_id = 1
        self.overflow = 0

    def facing_prior(
        self,
        sensors: npt.NDArray[np.intp],
        tracking_id: npt.NDArray[np.uint64],
        centres: FloatArray,
        t_ns: npt.NDArray[np.int64] | None = None,
    ) -> tuple[FloatArray, FloatArray]:
        """Facing prior of the bodies ``tracking_id`` (n, B) with ``centres`` (n, B, 3) of
        frames of the ``sensors`` (n,) taken at ``t_ns`` (n,): ``(lateral, velocity)``, each
        (n, B, 3), of the person each body belonged to at the last tick, or else of the
        person whose predicted centre (constant velocity to ``t_ns``; without it the last
        centre) is nearest within ``gate_m`` (a newly acquired body); NaN where there is
        none. The prediction matters where two workers pass each other: the wrong one's prior
        decides the view wrongly (workshop-6 seed 2, 16.4 s, a worker unseen for 0.2 s)."""
        hit = (tracking_id[:, :, None] == self.member[sensors][:, None, :]) & self.member_ok[
            sensors
        ][:, None, :]
        known = hit.any(axis=-1, keepdims=True)
        if known.all():  # the usual tick: every body already belongs to a person
            pick = hit
        else:
            at = self.centre[None]
            if t_ns is not None:
                since_s = (t_ns[:, None] - self.last_ns[None]) / NS_PER_S
                dt = np.minimum(np.maximum(since_s, 0.0), 0.5)  # np.clip's values, cheaper
                at = at + self.velocity[None] * dt[..., None]  # (n, P, 3)
            dist = _horizontal_distance(centres[:, :, None, :], at[:, None])
            dist = np.where(self.active[None, None] & np.isfinite(dist), dist, _BIG)
            near = (dist == dist.min(axis=-1, keepdims=True)) & (dist < self.config.gate_m)
            pick = np.where(known, hit, near)
        pick &= np.cumsum(pick, axis=-1) == 1
        weights = pick.astype(np.float64)
        lat = weights @ np.where(np.isnan(self.lateral), 0, self.lateral)
        vel = weights @ self.velocity
        none = ~pick.any(axis=-1)[..., None]
        return np.where(none, np.nan, lat), np.where(none, np.nan, vel)

    def assign(
        self,
        centres: FloatArray,
        valid: npt.NDArray[np.bool_],
        tracking_id: npt.NDArray[np.uint64],
        t_ns: int,
    ) -> npt.NDArray[np.int64]:
        """``(S, B)`` person slot of every body (-1: none) from body ``centres`` (S, B, 3)."""
        c = self.config
        s_n, b_n = valid.shape
        valid = valid & lastaxis.all_finite(centres)
        since_s = (t_ns - self.last_ns) / NS_PER_S
        # np.minimum/np.maximum: np.clip's values at a fraction of its call overhead.
        dt = np.minimum(np.maximum(since_s, 0.0), 0.5)
        pred = self.centre + self.velocity * dt[:, None]
        dist = _horizontal_distance(centres[:, :, None, :], pred[None, None])  # (S, B, P)
        dist = np.where(np.isfinite(dist) & self.active[None, None], dist, _BIG)
        sticky = (
            (tracking_id[:, :, None] == self.member[:, None, :])
            & self.member_ok[:, None, :]
            & valid[:, :, None]
            & (dist < c.sticky_gate_m)
        )
        # A person unseen for a while may have walked on: its gate grows with the time.
        unseen_s = np.minimum(np.maximum(since_s - 0.1, 0.0), c.keep_s)
        gate = c.gate_m + c.reacquire_speed * unseen_s
        slot = np.full((s_n, b_n), -1, dtype=np.int64)
        one = sticky.sum(axis=2) == 1
        sb = np.nonzero(one)
        slot[sb] = sticky[sb].argmax(axis=1)
        # A person may take one body per sensor; conflicting sticky claims go to assignment.
        taken = np.zeros((s_n, self.active.shape[0]), dtype=bool)
        for s, b in zip(*sb, strict=True):
            if taken[s, slot[s, b]]:
                slot[s, b] = -1
            else:
                taken[s, slot[s, b]] = True
        rest = valid & (slot < 0)
        if rest.any() and self.active.any():
            # A person some sensor's sticky body places this tick is measured, not predicted:
            # another sensor's body of it lies within view_gate_m of that (same person across
            # sensors: at most 0.22 m on the simulator), not within the wider gate.
            on = slot >= 0
            n_on = np.zeros(self.active.shape[0])
            np.add.at(n_on, slot[on], 1.0)
            anchor = np.zeros((self.active.shape[0], 3))
            np.add.at(anchor, slot[on], centres[on])
            anchored = n_on > 0
            anchor = np.where(anchored[:, None], anchor / np.maximum(n_on, 1.0)[:, None], pred)
            dist = np.where(
                anchored[None, None],
                _horizontal_distance(centres[:, :, None, :], anchor[None, None]),
                dist,
            )
            gate = np.where(anchored, np.minimum(gate, c.view_gate_m), gate)
            for s in np.flatnonzero(rest.any(axis=1)):
                rows = np.flatnonzero(rest[s])
                cols = np.flatnonzero(self.active & ~taken[s])
                if cols.size == 0:
                    continue
                cost = dist[s][np.ix_(rows, cols)]
                r, k = linear_sum_assignment(cost)
                ok = cost[r, k] < gate[cols[k]]
                slot[s, rows[r[ok]]] = cols[k[ok]]
                taken[s, cols[k[ok]]] = True
        rest = valid & (slot < 0)
        if rest.any():
            self._new_persons(centres, rest, slot, t_ns)
        self.member[:] = 0
        self.member_ok[:] = False
        ss, bb = np.nonzero(slot >= 0)
        self.member[ss, slot[ss, bb]] = tracking_id[ss, bb]
        self.member_ok[ss, slot[ss, bb]] = True
        return slot

    def _new_persons(
        self,
        centres: FloatArray,
        rest: npt.NDArray[np.bool_],
        slot: npt.NDArray[np.int64],
        t_ns: int,
    ) -> None:
        """Cluster the unassigned bodies ``rest`` (S, B) into new persons (rare: a loop)."""
        c = self.config
        clusters: list[tuple[list[tuple[int, int]], FloatArray]] = []
        for s, b in zip(*np.nonzero(rest), strict=True):
            x = centres[s, b]
            best, best_d = -1, c.gate_m
            for i, (members, mean) in enumerate(clusters):
                d = float(_horizontal_distance(x, mean))
                if d < best_d and all(ms != s for ms, _ in members):
                    best, best_d = i, d
            if best < 0:
                clusters.append(([(int(s), int(b))], x.copy()))
            else:
                members, mean = clusters[best]
                members.append((int(s), int(b)))
                clusters[best] = (members, mean + (x - mean) / len(members))
        keep_s = max(c.reacquire_s, c.reacquire_appearance_s)
        self.lost = [lp for lp in self.lost if t_ns - lp.lost_ns <= keep_s * NS_PER_S]
        for members, mean in clusters:
            free = np.flatnonzero(~self.active)
            if free.size == 0:
                self.overflow += 1
                continue
            p = int(free[0])
            settle = any(
                np.isfinite(lp.bones).sum() >= c.appearance_min_bones
                and float(_horizontal_distance(mean, lp.centre)) < self._reach(lp, t_ns)
                for lp in self.lost
            )
            if settle:
                pid = self.next_id
                self.next_id += 1
            else:
                pid = self._reacquire(mean, t_ns)
            self.settling[p] = settle
            self.appeared[p] = mean
            self.appeared_ns[p] = t_ns
            self.active[p] = True
            self.person_id[p] = pid
            self.centre[p] = mean
            self.velocity[p] = 0.0
            self.last_ns[p] = t_ns
            self.ticks[p] = 0
            self.lateral[p] = np.nan
            self.apart_ns[p, :] = self.apart_ns[:, p] = -_NEVER
            self.close_ns[p, :] = self.close_ns[:, p] = _NEVER
            for s, b in members:
                slot[s, b] = p

    def _reach(self, lost: LostPerson, t_ns: int) -> float:
        """How far (m) a person lost at ``lost.lost_ns`` may have walked by ``t_ns``."""
        c = self.config
        return c.reacquire_m + c.reacquire_speed * (t_ns - lost.lost_ns) / NS_PER_S

    def _reacquire(
        self,
        centre: FloatArray,
        t_ns: int,
        bones: FloatArray | None = None,
        new_id: int | None = None,
    ) -> int:
        """The id of the recently lost person of least cost within reach of ``centre`` at
        ``t_ns`` (see the module docstring: distance and, with ``bones`` (24,) the body's
        learnt bone lengths, the bone-length scale), else ``new_id`` or a new id."""
        c = self.config
        best, best_cost = -1, np.inf
        for i, lp in enumerate(self.lost):
            lost_s = (t_ns - lp.lost_ns) / NS_PER_S
            reach = self._reach(lp, t_ns)
            d = float(_horizontal_distance(centre, lp.centre))
            if d >= reach:
                continue
            scale = (
                float("nan")
                if bones is None
                else appearance_scale(bones, lp.bones, c.appearance_min_bones)
            )
            # Position: uniform-ish over the disc the person may have walked (its area grows
            # with the time lost: a person lost long ago is a weaker candidate than one just
            # lost nearby), the squared relative distance within it.
            cost = 2.0 * np.log(reach / c.reacquire_m) + (d / reach) ** 2
            if np.isnan(scale):
                # Bones in common unknown: position only, for reacquire_s whichever side lacks
                # them (the appearance memory needs both); z^2 = 1, a true match's expectation.
                if lost_s > c.reacquire_s:
                    continue
                cost += 1.0
            else:
                z = (scale - 1.0) / c.appearance_sigma
                if abs(z) > c.appearance_gate or lost_s > c.reacquire_appearance_s:
                    continue
                cost += z * z
            if cost < best_cost:
                best, best_cost = i, cost
        if best >= 0:
            return self.lost.pop(best).person_id
        if new_id is not None:
            return new_id
        pid = self.next_id
        self.next_id += 1
        return pid

    def update(
        self,
        seen: npt.NDArray[np.bool_],
        centre: FloatArray,
        lateral: FloatArray,
        t_ns: int,
        bones: FloatArray | None = None,
    ) -> None:
        """After fusion: ``seen`` (P,) slots that had bodies, their fused ``centre`` and
        ``lateral`` axis (P, 3); persons unseen for ``keep_s`` are lost (keeping ``bones``
        (P, 24), their learnt bone lengths, NaN where not learnt); duplicates merged."""
        c = self.config
        dt = (t_ns - self.last_ns) / NS_PER_S
        ok = seen & lastaxis.all_finite(centre)
        moving = ok & (self.ticks > 0) & (dt > 0) & (dt < 0.5)
        v = (centre - self.centre) / np.where(moving, dt, 1.0)[:, None]  # dt > 0 where moving
        self.velocity = np.where(moving[:, None], 0.7 * self.velocity + 0.3 * v, self.velocity)
        self.velocity = np.where((ok & ~moving)[:, None], 0.0, self.velocity)
        self.centre = np.where(ok[:, None], centre, self.centre)
        keep_lat = lastaxis.all_finite(lateral) & ok
        self.lateral = np.where(keep_lat[:, None], lateral, self.lateral)
        self.last_ns = np.where(ok, t_ns, self.last_ns)
        self.ticks = np.where(ok, self.ticks + 1, self.ticks)
        if self.settling.any():
            self._settle(bones, t_ns)
        timed_out = self.active & ((t_ns - self.last_ns) > c.keep_s * NS_PER_S)
        lost = timed_out.any()
        # (P,) masks: .nonzero()[0] is np.flatnonzero in one call.
        act = (self.active & ~timed_out).nonzero()[0] if lost else self.active.nonzero()[0]
        gone = timed_out
        if act.size > 1:
            merged = np.zeros_like(timed_out)
            merged[act] = self._duplicates(act, t_ns)
            gone = timed_out | merged
        for p in np.flatnonzero(timed_out) if lost else ():
            learnt = np.full(len(BONES), np.nan) if bones is None else bones[p].copy()
            self.lost.append(
                LostPerson(int(self.person_id[p]), self.centre[p].copy(), t_ns, learnt)
            )
        if gone.any():  # the usual tick loses no one
            self.active &= ~gone
            self.member_ok[:, gone] = False

    def _duplicates(self, act: npt.NDArray[np.intp], t_ns: int) -> npt.NDArray[np.bool_]:
        """``(A,)`` which of the active slots ``act`` are the younger of two persons that are
        one person seen twice: centres within ``merge_m`` for ``merge_s`` on end, and no sensor
        seeing them as two bodies for ``apart_s``. Two workers do pass within a few cm of each
        other (workshop-6, seed 1, 16.3 s: 4 cm, one Kinect seeing both), a duplicate stays."""
        c = self.config
        pair = (act[:, None], act[None, :])
        both = self.member_ok[:, act]
        apart = (both[:, :, None] & both[:, None, :]).any(axis=0)
        self.apart_ns[pair] = np.where(apart, t_ns, self.apart_ns[pair])
        d = _horizontal_distance(self.centre[act, None], self.centre[None, act])
        close = d < c.merge_m
        self.close_ns[pair] = np.where(close, np.minimum(self.close_ns[pair], t_ns), _NEVER)
        merge = (
            close
            & (t_ns - self.close_ns[pair] >= c.merge_s * NS_PER_S)
            & (t_ns - self.apart_ns[pair] > c.apart_s * NS_PER_S)
        )
        out = np.zeros(act.shape[0], dtype=bool)
        for i, j in zip(*np.nonzero(np.triu(merge, k=1)), strict=True):
            out[i if self.person_id[act[i]] > self.person_id[act[j]] else j] = True
        return out

    def _settle(self, bones: FloatArray | None, t_ns: int) -> None:
        """Give the settling slots whose bones are learnt (or whose hold is over) their id:
        a lost person's (renamed) or their provisional one."""
        c = self.config
        self.renamed[:] = False
        for p in np.flatnonzero(self.settling & self.active):
            mine = None if bones is None else bones[p]
            known = mine is not None and np.isfinite(mine).sum() >= c.appearance_min_bones
            if not known and t_ns - self.appeared_ns[p] < c.appearance_hold_s * NS_PER_S:
                continue
            provisional = int(self.person_id[p])
            pid = self._reacquire(
                self.appeared[p], int(self.appeared_ns[p]), mine if known else None, provisional
            )
            self.renamed[p] = pid != provisional
            self.person_id[p] = pid
            self.settling[p] = False
        self.settling &= self.active

    def confirmed(self) -> npt.NDArray[np.bool_]:
        """``(P,)`` active slots seen for at least ``confirm_ticks`` ticks whose identity is
        settled."""
        return np.asarray(self.active & (self.ticks >= self.config.confirm_ticks) & ~self.settling)
