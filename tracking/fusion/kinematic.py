"""A kinematic body per person: one set of bone lengths for the session, each frame fitted to it.

**Bone lengths.** Each of the 24 bones' length is the median, over the session, of the
smoothed skeleton's length of that bone at the instants where both of its joints were
measured well (Tracked, summed view weight at least ``min_weight``, standard deviation under
``max_sigma_m``); at least ``min_samples`` such instants, else the median over every instant
with both joints. The median shrugs off the instants where a view's error pulls one joint.

**Fit.** Each frame's joints ``y_j`` with standard deviations ``sigma_j`` become the skeleton
``x`` nearest in ``sum_j |x_j - y_j|^2 / sigma_j^2`` with every bone at its length:

    minimise ``sum_j w_j |x_j - y_j|^2``  subject to  ``|x_c - x_p| = L_b`` for every bone.

It is solved, vectorised over all frames and persons, by ``passes`` Gauss-Newton (SQP)
steps on the equality-constrained problem: with the constraints linearised at ``x``
(``J`` their 24 x 75 Jacobian, ``c`` their values), the step solves the KKT system
``(J W^-1 J') lambda = c - J (x - y)``, ``x <- y - W^-1 J' lambda`` (Nocedal & Wright,
"Numerical Optimization", 2006, sec. 18.1; the 24 x 24 matrix is non-zero only for bones that
share a joint, and eliminating the bones from the limbs' ends inwards factorises it without
fill-in, so all frames are solved together in a few vector operations per bone), then
``projections`` Newton steps back onto the lengths alone (the same system with ``x - y``
left out: the minimum-``W``-norm correction), which leave every bone at its length to
rounding. Against the reference, ``scipy.optimize.minimize(method="SLSQP")`` per frame on
the same problem, the cost is within a few per cent, some frames lower
(``tests/tracking/fusion/test_offline.py``), at microseconds a frame instead of
milliseconds. One sparse problem over the whole session was not chosen: the smoother has
already coupled the frames, and per frame the problem is small, dense and independent.
Joints without an estimate are left out of the frame (their bones are not enforced); joint
angle limits are not imposed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from tracking import lastaxis
from tracking.body import BONES, JOINT_NAMES, N_JOINTS

FloatArray = npt.NDArray[np.float64]

_P = BONES[:, 0]
_C = BONES[:, 1]
#: ``(24, 25)`` signed incidence: +1 at a bone's child joint, -1 at its parent.
_SIGNED = np.zeros((len(BONES), N_JOINTS))
_SIGNED[np.arange(len(BONES)), _C] = 1.0
_SIGNED[np.arange(len(BONES)), _P] = -1.0
#: The off-diagonal non-zero entries of ``A diag(1/w) A'``: bone pairs ``(a, b)``, ``a < b``,
#: sharing joint ``j`` (two bones share at most one), with the sign ``A_aj A_bj``.
_PAIRS = [
    (int(a), int(b), j, float(_SIGNED[a, j] * _SIGNED[b, j]))
    for j in range(N_JOINTS)
    for a in np.flatnonzero(_SIGNED[:, j])
    for b in np.flatnonzero(_SIGNED[:, j])
    if a < b
]
_PAIR_A = np.array([p[0] for p in _PAIRS])
_PAIR_B = np.array([p[1] for p in _PAIRS])
_PAIR_J = np.array([p[2] for p in _PAIRS])
_PAIR_SIGN = np.array([p[3] for p in _PAIRS])


@dataclass(frozen=True)
class _Pivot:
    """One step of the bones' elimination: bone ``k``; ``later`` its neighbours not yet
    eliminated (they share one joint, so they are neighbours of each other: no fill);
    ``edge`` the pair index of ``(k, later[i])``; ``fill_a``/``fill_b`` positions in
    ``later`` of each pair among them, ``fill`` that pair's index."""

    k: int
    later: npt.NDArray[np.intp]
    edge: npt.NDArray[np.intp]
    fill_a: npt.NDArray[np.intp]
    fill_b: npt.NDArray[np.intp]
    fill: npt.NDArray[np.intp]


def _elimination() -> tuple[_Pivot, ...]:
    """A perfect elimination order of the bones' adjacency (bones adjacent when they share a
    joint; the line graph of a tree is chordal): a bone at a joint no other remaining bone
    touches goes first, so that the bones left beside it all share its other joint."""
    pair = {(a, b): e for e, (a, b, _, _) in enumerate(_PAIRS)} | {
        (b, a): e for e, (a, b, _, _) in enumerate(_PAIRS)
    }
    nbrs = {k: {b for (a, b) in pair if a == k} for k in range(len(BONES))}
    left = set(range(len(BONES)))
    steps = []
    while left:
        k = min(
            b for b in left
            if any(not ((_SIGNED[sorted(left - {b})][:, j] != 0).any()) for j in BONES[b])
        )  # fmt: skip
        later = sorted(nbrs[k] & left - {k})
        fa, fb = np.triu_indices(len(later), 1)
        steps.append(
            _Pivot(
                k=k,
                later=np.array(later, dtype=np.intp),
                edge=np.array([pair[k, i] for i in later], dtype=np.intp),
                fill_a=fa.astype(np.intp),
                fill_b=fb.astype(np.intp),
                fill=np.array(
                    [pair[later[a], later[b]] for a, b in zip(fa, fb, strict=True)], dtype=np.intp
                ),
            )
        )
        left.remove(k)
    return tuple(steps)


_ELIMINATION = _elimination()


def _solve_bones(diag: FloatArray, off: FloatArray, rhs: FloatArray) -> FloatArray:
    """``(N, 24)`` the solutions of ``M lambda = rhs`` for symmetric positive definite ``M``
    with the bones' sparsity: ``diag`` ``(N, 24)`` its diagonal, ``off`` ``(N, n_pairs)``
    its entries at :data:`_PAIRS`. An ``L D L'`` factorisation in the order of
    :data:`_ELIMINATION`, which makes no fill-in: a few vector operations per bone instead of
    a dense 24 x 24 solve per frame."""
    d = diag.copy()
    o = off.copy()
    y = rhs.copy()
    mult = []
    for p in _ELIMINATION:
        if p.later.size == 0:
            mult.append(np.zeros((d.shape[0], 0)))
            continue
        e = o[:, p.edge]  # (N, n): M[k, later]
        m = e / d[:, p.k, None]  # L[later, k]
        d[:, p.later] -= m * e
        if p.fill.size:
            o[:, p.fill] -= m[:, p.fill_a] * e[:, p.fill_b]
        y[:, p.later] -= m * y[:, p.k, None]
        mult.append(m)
    y /= d
    for p, m in zip(reversed(_ELIMINATION), reversed(mult), strict=True):
        if p.later.size:
            y[:, p.k] -= lastaxis.dot(m, y[:, p.later])
    return y


BONE_NAMES: tuple[str, ...] = tuple(f"{JOINT_NAMES[p]}-{JOINT_NAMES[c]}" for p, c in BONES)


@dataclass(frozen=True)
class BodyConfig:
    """Bone-length selection and fit settings (module docstring): ``passes`` SQP steps, then
    ``projections`` Newton steps onto the lengths."""

    min_weight: float = 0.5
    max_sigma_m: float = 0.025
    min_samples: int = 30
    passes: int = 3
    projections: int = 6


def estimate_bones(
    positions: FloatArray,
    good: npt.NDArray[np.bool_],
    config: BodyConfig | None = None,
) -> FloatArray:
    """``(P, 24)`` each person's bone lengths (m; NaN for a bone never seen) from skeletons
    ``(T, P, 25, 3)`` and ``good`` ``(T, P, 25)`` well-measured joints."""
    c = config or BodyConfig()
    length = lastaxis.norm(positions[..., _C, :] - positions[..., _P, :])  # (T, P, 24)
    have = np.isfinite(length)
    well = have & good[..., _C] & good[..., _P]
    enough = well.sum(axis=0) >= c.min_samples  # (P, 24)
    use = np.where(enough[None], well, have)
    with np.errstate(all="ignore"):
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            return np.asarray(np.nanmedian(np.where(use, length, np.nan), axis=0))


def fit_body(
    positions: FloatArray, sigma: FloatArray, bones: FloatArray, config: BodyConfig | None = None
) -> FloatArray:
    """Skeletons ``(T, P, 25, 3)`` (NaN joints allowed) with standard deviations
    ``(T, P, 25)`` fitted to the persons' bone lengths ``(P, 24)`` (module docstring)."""
    c = config or BodyConfig()
    shape = positions.shape
    y = positions.reshape(-1, N_JOINTS, 3)
    ok = lastaxis.all_finite(y)
    sig = np.where(np.isfinite(sigma), sigma, 1.0).reshape(-1, N_JOINTS)
    inv_w = np.where(ok, np.maximum(sig, 1e-3) ** 2, 0.0)  # (N, 25): 1 / w
    target = np.broadcast_to(bones[None], (shape[0], *bones.shape)).reshape(-1, len(BONES))
    active_all = ok[:, _P] & ok[:, _C] & np.isfinite(target)
    rows = np.flatnonzero(active_all.any(axis=1))  # frames with a bone to hold
    y0 = np.where(ok[rows, :, None], y[rows], 0.0)
    x = y0.copy()
    active = active_all[rows]
    inv_w = inv_w[rows]
    target = target[rows]
    tgt = np.where(active, target, 0.0)
    for k in range(c.passes + c.projections):
        optimise = k < c.passes  # then: back onto the lengths only (a Newton projection)
        d = x[:, _C] - x[:, _P]  # (N, 24, 3)
        length = lastaxis.norm(d)
        act = active & (length > 1e-9)
        with np.errstate(invalid="ignore", divide="ignore"):
            u = np.where(act[..., None], d / length[..., None], 0.0)
        con = np.where(act, length - tgt, 0.0)
        r = x - y0 if optimise else np.zeros_like(x)
        jr = lastaxis.dot(u, r[:, _C] - r[:, _P])  # (N, 24)
        # M = J W^-1 J' = (A diag(1/w) A') * (u_a . u_b), A the signed bone-joint incidence:
        # non-zero only for pairs of bones that share a joint, and 1 on the diagonal of a
        # bone not held.
        off = np.where(
            act[:, _PAIR_A] & act[:, _PAIR_B],
            _PAIR_SIGN * inv_w[:, _PAIR_J] * lastaxis.dot(u[:, _PAIR_A], u[:, _PAIR_B]),
            0.0,
        )
        diag = np.where(act, inv_w[:, _P] + inv_w[:, _C], 1.0)
        lam = _solve_bones(diag, off, np.where(act, con - jr, 0.0))
        jt = np.matmul(_SIGNED.T, lam[..., None] * u)  # (N, 25, 3): J' lambda
        x = x - r - inv_w[..., None] * jt
    out = y.copy()
    out[rows] = np.where(ok[rows, :, None], x, np.nan)
    return np.asarray(out.reshape(shape))
