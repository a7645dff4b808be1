"""The registration pipeline: neck walk in, every sensor's pose out (the paper's 4.2-4.2.4).

Per pair of sensors (a the reference, b the one registered to it), ``method="ours"``:

1. **time alignment** (:mod:`~tracking.registration.pairing`): clocks onto one base, a's
   samples paired with b interpolated at their instants;
2. **floor** (``floor``): both cameras levelled by their floor estimates (pitch, roll and height
   of each camera, the paper's 4.2.1), leaving yaw and a horizontal translation;
3. **rigid** (``rigid``): a closed-form fit of the time correspondences under that constraint
   (six degrees of freedom without floors), robust (RANSAC + Tukey IRLS); it gives ICP its
   start;
4. **time refinement** (``time_refine``): the residual clock offset (NTP residual, latency
   spread) that minimises the fit's residual, within +-``refine_window_ms``;
5. **regression plane** (``plane``): when the walk is wide and flat enough, the plane of the
   neck points in each levelled frame corrects b's tilt relative to a's (the floors' bias);
   without floors the planes level both cameras instead;
6. **ICP** (``icp``): open3d point-to-point ICP of the neck clouds from the rigid start, the
   result projected back onto the floor constraint;
7. **centre-axis joints** (``joints``) as further time correspondences of the rigid fit, and
   the **view-dependent bias** (``view_bias``) fitted together with the pose
   (:mod:`~tracking.registration.viewbias`).

Each step is switchable (:class:`RegistrationConfig`) so its contribution can be measured
(``ergotrack bench registration``). ``method="neck_icp"`` is the paper's base method alone
(:func:`~tracking.registration.icp.neck_icp`). With N sensors, every pair is registered, the
best chains and a pose graph are built (:mod:`~tracking.registration.chains`) and the better of
the two by data consistency gives the poses, expressed in the master's floor-aligned frame.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from datetime import UTC, datetime
from itertools import combinations
from typing import Any, Final, Literal

import numpy as np
import numpy.typing as npt

from tracking.recording import Recording
from tracking.registration.alljoint import (
    fit_all_joints,
    joint_correspondences,
    least_squares_twin,
)
from tracking.registration.capture import NeckTrack, capture
from tracking.registration.chains import (
    Chain,
    Edge,
    PairGraph,
    consistency_mm,
    cross_validate,
    optimise,
)
from tracking.registration.clocks import rig_clocks, with_truth_clocks
from tracking.registration.errors import RegistrationError
from tracking.registration.extrinsics import Extrinsics, SensorExtrinsics
from tracking.registration.floor import cam_to_floor, yaw_deg
from tracking.registration.icp import neck_icp, refine
from tracking.registration.offsets import (
    T95,
    ClockEdge,
    ScoredOffset,
    grid_minimum,
    loop_refusals,
    offset_uncertainty,
    rival,
    scored_candidates,
)
from tracking.registration.pairing import (
    ClockMode,
    Pairs,
    align_clocks,
    offset_candidates,
    pair,
    shifted,
)
from tracking.registration.planes import Plane, fit_plane, tilt_between
from tracking.registration.quality import PairQuality, assess
from tracking.registration.rigid import (
    TUKEY_C,
    FitFailed,
    Model,
    RigidFit,
    apply,
    as_transform,
    fit,
    fit_robust,
    invert,
)
from tracking.registration.selection import Fitter, select
from tracking.registration.uncertainty import block_bootstrap, model_spread
from tracking.registration.viewbias import (
    CENTRE_JOINTS,
    ViewBiasFit,
    bias_basis,
    correspondences,
    fit_view_bias,
    user_rotation,
)
from tracking.sync import DEFAULT_MAX_GAP_NS

FloatArray = npt.NDArray[np.float64]
Progress = Callable[[str], None]

#: Fewest time pairs (2 s at 30 Hz) for a pair of sensors to count as overlapping.
MIN_PAIRS: Final = 60
#: Peaks of the speed correlation scored as clock offsets (``clock=estimate``): over an overlap
#: of a few seconds the true offset can rank as low as tenth (simulated ``workshop-6``), and a
#: rival optimum the checks of :mod:`~tracking.registration.offsets` must see is as likely.
OFFSET_CANDIDATES: Final = 12


@dataclass(frozen=True)
class RegistrationConfig:
    """How to register. ``method``: ``ours`` (the steps of the module docstring, each
    switchable) or ``neck_icp`` (the paper's base method). ``clock``: see
    :class:`~tracking.registration.pairing.ClockMode`. ``master``: the sensor whose floor frame
    is the world (default: the first sensor of the rig). ``fit_height``: let the trajectory
    fix the relative height too (default: the floors' heights disagree by their bias, and a
    tilt bias of 1 deg lifts a point 3 m away by 50 mm, more than the neck's own error; pitch
    and roll still come from the floors and the plane). ``joints``: the joints whose time
    correspondences are fitted (default the centre-axis joints, the Neck first; ``("Neck",)``
    is the paper's choice). ``view_bias``: fit the SDK's view-dependent joint bias together
    with the pose (:mod:`~tracking.registration.viewbias`). ``seed`` drives RANSAC.
    ``select``: keep each optional step (balance, view bias, the centre-axis joints, the
    all-joint fit) only where it lowers the residual on held-out time blocks of the walk
    (:mod:`~tracking.registration.selection`). ``all_joints``: ``None`` offers the all-joint
    fit (:mod:`~tracking.registration.alljoint`) to the selection when the neck path cannot
    constrain the pose, ``True`` uses it always, ``False`` never. ``uncertainty``: the pose's
    95 % bounds from a block bootstrap (:mod:`~tracking.registration.uncertainty`).
    ``partial``: a sensor that cannot be linked to the master is left out (and named, with
    why, in ``method["unlinked"]``) instead of failing the whole registration."""

    method: Literal["ours", "neck_icp"] = "ours"
    floor: bool = True
    rigid: bool = True
    time_refine: bool = True
    plane: bool = True
    icp: bool = False
    balance: bool = True
    joints: tuple[str, ...] = CENTRE_JOINTS
    view_bias: bool = True
    clock: ClockMode = ClockMode.shared
    master: str | None = None
    fit_height: bool = True
    min_pairs: int = MIN_PAIRS
    max_gap_ns: int = DEFAULT_MAX_GAP_NS
    inlier_threshold_m: float = 0.08
    refine_window_ms: float = 60.0
    max_offset_s: float = 30.0
    seed: int = 0
    select: bool = True
    all_joints: bool | None = None
    uncertainty: bool = True
    partial: bool = False

    def steps(self) -> tuple[str, ...]:
        if self.method == "neck_icp":
            return ("neck_icp",)
        names = ("floor", "rigid", "time_refine", "plane", "icp", "balance", "view_bias",
                 "select", "uncertainty")  # fmt: skip
        steps = tuple(n for n in names if getattr(self, n))
        if self.all_joints is not None:
            steps = (*steps, "all_joints" if self.all_joints else "no_all_joints")
        extra = [j for j in self.joints if j != "Neck"]
        return (*steps, f"joints:{'+'.join(extra)}") if extra else steps

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["clock"] = self.clock.value
        d["steps"] = list(self.steps())
        return d


@dataclass(frozen=True, eq=False)
class PairRegistration:
    """A registered pair: ``b_to_a`` ``(4, 4)``, its quality, the time pairs it came from
    (b shifted by ``time_offset_ns``)."""

    sensor_a: str
    sensor_b: str
    b_to_a: FloatArray
    quality: PairQuality
    pairs: Pairs
    time_offset_ns: int

    def __bool__(self) -> bool:
        return True


@dataclass(frozen=True)
class PairFailed:
    """A pair that could not be registered, and why. Falsy."""

    sensor_a: str
    sensor_b: str
    reason: str
    n_pairs: int = 0
    #: Registered, then refused: its clock offset is not determined by the data
    #: (:mod:`~tracking.registration.offsets`).
    refused: bool = False
    #: The case for machines (a client translates by it, with ``params``); empty for a
    #: reason of the fit itself.
    code: str = ""
    params: dict[str, Any] = field(default_factory=dict)

    def __bool__(self) -> bool:
        return False

    def to_dict(self) -> dict[str, Any]:
        """The pair's entry in the extrinsics' ``pairs``: ``failed`` (the English reason)
        and, where there is one, ``failed_code`` and ``failed_params`` to word it by."""
        doc: dict[str, Any] = {
            "sensor_a": self.sensor_a,
            "sensor_b": self.sensor_b,
            "failed": self.reason,
            "n_pairs": self.n_pairs,
            "refused": self.refused,
        }
        if self.code:
            doc |= {"failed_code": self.code, "failed_params": dict(self.params)}
        return doc


def _fit_failed(a: NeckTrack, b: NeckTrack, fit: FitFailed, n_pairs: int) -> PairFailed:
    """The pair ``a``-``b`` failed because its fit did: the fit's reason and code."""
    return PairFailed(
        a.sensor_id, b.sensor_id, fit.reason, n_pairs, code=fit.code, params=dict(fit.params)
    )


@dataclass(frozen=True, eq=False)
class Registration:
    """The outcome of :func:`register`: the extrinsics, every pair's result, the chains (cross-
    validated), the pose graph's poses, which of the two was used and why."""

    extrinsics: Extrinsics
    pairs: tuple[PairRegistration | PairFailed, ...]
    chains: dict[str, Chain]
    pose_graph: dict[str, FloatArray] | None
    winner: Literal["best_chain", "pose_graph"]
    consistency_mm: dict[str, float] = field(default_factory=dict)

    @property
    def refused(self) -> tuple[PairFailed, ...]:
        """The pairs registered and then refused, each with why."""
        return tuple(r for r in self.pairs if isinstance(r, PairFailed) and r.refused)


def heading_weights(
    t_ns: npt.NDArray[np.int64], neck: FloatArray, *, bins: int = 12, min_speed: float = 0.3
) -> FloatArray:
    """``(N,)`` weights that give every walking direction the same total weight (and the
    samples standing still together the weight of one direction).

    A joint error fixed in the body frame (the SDK fits the neck a little off its true centre,
    differently in every view) moves with the person's heading; over evenly spread headings it
    averages out, over a walk that mostly goes one way it becomes a translation error. Headings
    are those of the neck's horizontal velocity in ``neck``'s frame (``(N, 3)``, ``+y`` up).
    """
    n = len(t_ns)
    if n < 3:
        return np.ones(n)
    t = t_ns.astype(np.float64) / 1e9
    v = np.gradient(neck, t, axis=0)
    k = 7
    kernel = np.ones(k) / k
    vx = np.convolve(v[:, 0], kernel, mode="same")
    vz = np.convolve(v[:, 2], kernel, mode="same")
    moving = np.hypot(vx, vz) > min_speed
    label = np.where(
        moving, (np.floor((np.arctan2(vx, vz) + np.pi) / (2 * np.pi) * bins) % bins), bins
    ).astype(np.int64)
    counts = np.bincount(label, minlength=bins + 1).astype(np.float64)
    w = 1.0 / counts[label]
    if moving.sum() >= MIN_PAIRS:
        w[~moving] = 0.0  # standing still: a heading that no opposite walk balances
    return np.asarray(w / w.mean())


# -- one pair -------------------------------------------------------------------------------


def _level(track: NeckTrack, use_floor: bool) -> FloatArray | None:
    """``cam_to_floor`` of the track's floor, or ``None`` without one (or with floors off)."""
    if not use_floor or track.floor is None:
        return None
    return track.floor.cam_to_floor()


def _about(rotation: FloatArray, centre: FloatArray) -> FloatArray:
    """``(4, 4)`` rotation about a point."""
    return as_transform(rotation, centre - rotation @ centre)


def _project_yaw(transform: FloatArray, fit_height: bool) -> FloatArray:
    """The rotation-about-``+y`` and ``x, z`` (and ``y`` with ``fit_height``) part of a
    transform between floor frames."""
    a = np.radians(yaw_deg(transform[:3, :3]))
    r = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    t = transform[:3, 3].copy()
    if not fit_height:
        t[1] = 0.0
    return as_transform(r, t)


class _Frames:
    """The paired necks of a pair in the frames the fit works in (floor frames or cameras),
    and the correspondences of all the joints used (the necks first)."""

    def __init__(
        self, pairs: Pairs, to_a: FloatArray, to_b: FloatArray, joints: tuple[str, ...]
    ) -> None:
        self.pairs = pairs
        self.to_a = to_a
        self.to_b = to_b
        self.pa = apply(to_a, pairs.neck_a)
        self.pb = apply(to_b, pairs.neck_b)
        self.corr = correspondences(pairs, to_a, to_b, joints)


def register_pair(
    a: NeckTrack, b: NeckTrack, config: RegistrationConfig = RegistrationConfig()
) -> PairRegistration | PairFailed:
    """Register sensor ``b`` to sensor ``a`` (tracks on one clock unless ``config.clock`` is
    ``estimate``); see the module docstring for the steps."""
    if len(a) < config.min_pairs or len(b) < config.min_pairs:
        return PairFailed(
            a.sensor_id,
            b.sensor_id,
            f"too few neck samples ({len(a)} and {len(b)}; {config.min_pairs} needed)",
            code="few_samples",
            params={"a": len(a), "b": len(b), "needed": config.min_pairs},
        )
    offset = 0
    scored: list[ScoredOffset] = []
    best: ScoredOffset | None = None
    if config.clock is ClockMode.estimate:
        cands = offset_candidates(a, b, max_offset_s=config.max_offset_s, n_peaks=OFFSET_CANDIDATES)
        scored = scored_candidates(
            a, b, cands, reach_ms=config.refine_window_ms, min_pairs=config.min_pairs,
            max_gap_ns=config.max_gap_ns, seed=config.seed,
        )  # fmt: skip
        best = min(scored, key=lambda c: c.scale_m, default=None)
        if best is None or not np.isfinite(best.scale_m):
            return PairFailed(
                a.sensor_id,
                b.sensor_id,
                "no clock offset makes the two neck trajectories agree: the views may not "
                "overlap, or the person was not the same",
                code="no_offset",
            )
        offset = best.offset_ns
    pairs = pair(a, shifted(b, offset), max_gap_ns=config.max_gap_ns)
    if len(pairs) < config.min_pairs:
        return PairFailed(
            a.sensor_id,
            b.sensor_id,
            f"only {len(pairs)} instants where both see the person ({config.min_pairs} needed): "
            "walk where both views overlap",
            len(pairs),
            code="few_instants",
            params={"n": len(pairs), "needed": config.min_pairs},
        )
    if config.method == "neck_icp":
        res = _register_neck_icp(a, b, pairs, offset, config)
    else:
        res = _register_ours(a, b, pairs, offset, config)
    if best is None or not isinstance(res, PairRegistration):
        return res
    return _check_offset(res, best, scored, config)


def _check_offset(
    res: PairRegistration,
    best: ScoredOffset,
    scored: list[ScoredOffset],
    config: RegistrationConfig,
) -> PairRegistration | PairFailed:
    """An estimated clock offset checked against its own overlap
    (:mod:`~tracking.registration.offsets`): refused when its uncertainty does not place the
    person, or when another optimum of the candidates fits as well; else the pair with the
    offset's figures in ``quality.extra["clock_offset"]``."""
    unc = offset_uncertainty(res.pairs, res.b_to_a)
    doc: dict[str, Any] = {
        "offset_ms": res.time_offset_ns / 1e6,
        "sd_ms": None if unc is None else round(unc.sd_ns / 1e6, 2),
        "at_person_ci95_mm": None if unc is None else round(unc.at_person_mm, 1),
        "candidates": [
            {"offset_ms": round(c.offset_ns / 1e6, 1), "n_pairs": c.n_pairs,
             "scale_mm": round(c.scale_m * 1000, 1) if np.isfinite(c.scale_m) else None}
            for c in scored
        ],
    }  # fmt: skip
    reach_ns = config.refine_window_ms * 1e6
    # The refusal's code and params word it in the user's language (web.rig.service_words).
    params: dict[str, Any] = {}
    if unc is None:
        why: str | None = "the overlap gives no velocity to determine the clock offset from"
        code = "offset_no_velocity"
    elif not unc.determined(reach_ns):
        why = unc.reason(reach_ns)
        code = "offset_line_or_circle" if not np.isfinite(unc.sd_ns) else "offset_beyond_reach"
        if np.isfinite(unc.sd_ns):
            params = {"bound_ms": round(T95 * unc.sd_ns / 1e6), "reach_ms": round(reach_ns / 1e6)}
    else:
        # Candidates closer than twice the refinement's reach may share one optimum.
        why, code = rival(best, scored, 2 * reach_ns), "offset_rival"
    if why is not None or unc is None:
        return PairFailed(res.sensor_a, res.sensor_b, str(why), len(res.pairs), refused=True,
                          code=code, params=params)  # fmt: skip
    q = res.quality
    q = replace(q, extra={**q.extra, "clock_offset": doc})
    if not unc.usable:
        q = replace(q, degenerate=True, warnings=(*q.warnings, unc.warning()))
    return replace(res, quality=q)


def _register_neck_icp(
    a: NeckTrack, b: NeckTrack, pairs: Pairs, offset: int, config: RegistrationConfig
) -> PairRegistration | PairFailed:
    res = neck_icp(pairs.neck_b, pairs.neck_a)
    if isinstance(res, FitFailed):
        return _fit_failed(a, b, res, len(pairs))
    q = assess(
        a.sensor_id, b.sensor_id, pairs.neck_a, pairs.neck_b, res.b_to_a,
        np.ones(len(pairs), dtype=bool), up_a=None, constrained_tilt=False,
        uses_correspondences=False, time_offset_ms=offset / 1e6, steps=config.steps(),
        extra={"icp_fitness": res.fitness},
    )  # fmt: skip
    return PairRegistration(a.sensor_id, b.sensor_id, res.b_to_a, q, pairs, offset)


def _register_ours(
    a: NeckTrack, b: NeckTrack, pairs: Pairs, offset: int, config: RegistrationConfig
) -> PairRegistration | PairFailed:
    ta, tb = _level(a, config.floor), _level(b, config.floor)
    floors = ta is not None and tb is not None
    ta = ta if floors and ta is not None else np.eye(4)
    tb = tb if floors and tb is not None else np.eye(4)
    model: Model = "yaw" if floors else "full"
    fit_height = config.fit_height or not floors
    notes: dict[str, Any] = {"floor_used": floors}
    rng_seed = config.seed

    def robust(
        fr: _Frames,
        balance: bool = config.balance,
        view_bias: bool = config.view_bias,
        sample_weight: FloatArray | None = None,
        record: bool = True,
    ) -> RigidFit | FitFailed:
        w = heading_weights(fr.pairs.t_ns, fr.pa) if balance else np.ones(len(fr.pa))
        if sample_weight is not None:
            w = w * sample_weight
        c = fr.corr
        res = fit_robust(
            c.src, c.dst, model=model, fit_height=fit_height,
            threshold_m=config.inlier_threshold_m, rng=np.random.default_rng(rng_seed),
            weights=w[c.sample],
        )  # fmt: skip
        if isinstance(res, FitFailed):
            return res
        if view_bias:
            vb = _view_bias(fr, res, w, model, fit_height)
            if isinstance(vb, ViewBiasFit):
                res = vb.fit
            if not record:  # a held-out or resampled fit: nothing to report
                pass
            elif isinstance(vb, ViewBiasFit):
                notes["view_bias_mm"] = {
                    j: [round(float(v) * 1000.0, 1) for v in vb.k_m[i]]
                    for i, j in enumerate(vb.joints)
                }
                notes["view_bias_sd_mm"] = {
                    j: [round(float(v) * 1000.0, 1) for v in vb.k_sd_m[i]]
                    for i, j in enumerate(vb.joints)
                }
            else:
                notes["view_bias"] = vb.reason
        n = c.n_samples  # the neck rows: what the later steps and the quality work on
        return RigidFit(
            res.b_to_a, res.residuals_m[:n], res.inliers[:n], res.rms_m, res.scale_m, model
        )

    def start(fr: _Frames) -> RigidFit | FitFailed:
        if config.rigid:
            return robust(fr)
        # Without the time-correspondence start: ICP from the centroids, heading by ICP.
        res = neck_icp(fr.pb, fr.pa)
        if isinstance(res, FitFailed):
            return res
        t = _project_yaw(res.b_to_a, fit_height) if model == "yaw" else res.b_to_a
        r = np.linalg.norm(fr.pa - apply(t, fr.pb), axis=1)
        return RigidFit(t, r, np.ones(len(r), bool), float(np.sqrt(np.mean(r**2))), 0.0, model)

    frames = _Frames(pairs, ta, tb, config.joints)
    # Plane step without floors: level both cameras by their neck planes (height unknown).
    if config.plane and not floors:
        pl_a, pl_b = fit_plane(frames.pa), fit_plane(frames.pb)
        if isinstance(pl_a, Plane) and isinstance(pl_b, Plane):
            ta, tb = cam_to_floor(pl_a.normal, 0.0), cam_to_floor(pl_b.normal, 0.0)
            model = "yaw"
            frames = _Frames(pairs, ta, tb, config.joints)
            notes["plane_levelled"] = True
        else:
            notes["plane"] = (pl_a if isinstance(pl_a, FitFailed) else pl_b).reason  # type: ignore[union-attr]
    result = start(frames)
    if isinstance(result, FitFailed):
        return _fit_failed(a, b, result, len(pairs))
    if config.time_refine:
        delta = _refine_offset(a, b, offset, frames, result, model, fit_height, config)
        if delta != 0:
            offset += delta
            pairs = pair(a, shifted(b, offset), max_gap_ns=config.max_gap_ns)
            frames = _Frames(pairs, frames.to_a, frames.to_b, config.joints)
            refit = start(frames)
            if isinstance(refit, FitFailed):
                return _fit_failed(a, b, refit, len(pairs))
            result = refit
    replane: Callable[[FloatArray], FloatArray] | None = None
    if config.plane and floors:
        inl = result.inliers
        pl_a, pl_b = fit_plane(frames.pa[inl]), fit_plane(frames.pb[inl])
        if isinstance(pl_a, Plane) and isinstance(pl_b, Plane):
            # b's tilt such that its walk plane, turned by the yaw, lies on a's.
            r_yaw = result.b_to_a[:3, :3]
            tilt = tilt_between(pl_b.normal, r_yaw.T @ pl_a.normal)
            centre = np.array([0.0, float(tb[1, 3]), 0.0])
            replane = _replane(frames.pa, frames.pb, inl, r_yaw, centre, tb)
            tb = _about(tilt, centre) @ tb
            frames = _Frames(pairs, ta, tb, config.joints)
            notes["plane_tilt_deg"] = float(
                np.degrees(np.arccos(np.clip(pl_b.normal @ r_yaw.T @ pl_a.normal, -1, 1)))
            )
            refit = start(frames)
            if isinstance(refit, FitFailed):
                return _fit_failed(a, b, refit, len(pairs))
            result = refit
        else:
            notes["plane"] = (pl_a if isinstance(pl_a, FitFailed) else pl_b).reason  # type: ignore[union-attr]
    y = result.b_to_a
    inliers = result.inliers
    fitter: Fitter | None = None
    alternatives: dict[str, FloatArray] = {}
    if config.select or config.all_joints:
        y, inliers, fitter, alternatives = _select_steps(
            a, b, pairs, frames, result, ta, tb, model, fit_height, floors, offset, notes,
            config, robust, replane,
        )  # fmt: skip
    if config.icp:
        res = refine(frames.pb[inliers], frames.pa[inliers], y, max_distance_m=0.05)
        if not isinstance(res, FitFailed):
            y = _project_yaw(res.b_to_a, fit_height) if model == "yaw" else res.b_to_a
            notes["icp_fitness"] = res.fitness
    b_to_a = invert(ta) @ y @ tb
    up_a = a.floor.normal if floors and a.floor is not None else None
    unc = None
    if config.uncertainty:
        if fitter is None:
            fitter = _pipeline_fitter(
                frames, ta, tb, config.balance, config.view_bias, robust, replane
            )
        person_b = np.median(pairs.neck_b, axis=0)
        resid = pairs.neck_a - apply(b_to_a, pairs.neck_b)
        spread = model_spread(b_to_a, alternatives, person_b)
        unc = block_bootstrap(
            pairs.t_ns, b_to_a, fitter, person_b, residuals=resid, seed=config.seed,
            model=spread,
        )  # fmt: skip
        notes["uncertainty"] = None if unc is None else unc.to_dict()
    q = assess(
        a.sensor_id, b.sensor_id, pairs.neck_a, pairs.neck_b, b_to_a, inliers,
        up_a=up_a, constrained_tilt=floors, time_offset_ms=offset / 1e6,
        steps=config.steps(), extra=notes, uncertainty=unc,
    )  # fmt: skip
    return PairRegistration(a.sensor_id, b.sensor_id, b_to_a, q, pairs, offset)


def _replane(
    pa: FloatArray,
    pb: FloatArray,
    inliers: npt.NDArray[np.bool_],
    r_yaw: FloatArray,
    centre: FloatArray,
    tb_level: FloatArray,
) -> Callable[[FloatArray], FloatArray]:
    """The regression-plane step as a function of per-sample weights: ``sw (N,) -> b's
    floor-frame transform``, the planes fitted to the weighted inlier necks (levelled frames,
    ``pa``/``pb`` before the tilt). For the bootstrap and the held-out blocks, so that the
    tilt's own uncertainty is resampled with the rest."""

    def tb_of(sw: FloatArray) -> FloatArray:
        idx = np.repeat(np.arange(len(pa)), np.rint(sw * inliers).astype(np.int64))
        pl_a, pl_b = fit_plane(pa[idx]), fit_plane(pb[idx])
        if not (isinstance(pl_a, Plane) and isinstance(pl_b, Plane)):
            pl_a, pl_b = fit_plane(pa[inliers]), fit_plane(pb[inliers])
        if not (isinstance(pl_a, Plane) and isinstance(pl_b, Plane)):
            return tb_level
        return _about(tilt_between(pl_b.normal, r_yaw.T @ pl_a.normal), centre) @ tb_level

    return tb_of


def _pipeline_fitter(
    frames: _Frames,
    ta: FloatArray,
    tb: FloatArray,
    balance: bool,
    view_bias: bool,
    robust: Callable[..., RigidFit | FitFailed],
    replane: Callable[[FloatArray], FloatArray] | None = None,
) -> Fitter:
    """The robust fit of ``frames`` with the given options, as a per-sample-weight fitter
    giving ``b_to_a`` in camera space (with ``replane``, b's tilt refitted from the same
    weights first)."""

    def fitter(sw: FloatArray) -> FloatArray | None:
        fr, tb_sw = frames, tb
        if replane is not None:
            tb_sw = replane(sw)
            fr = _Frames(frames.pairs, ta, tb_sw, frames.corr.joints)
        res = robust(fr, balance=balance, view_bias=view_bias, sample_weight=sw, record=False)
        return None if isinstance(res, FitFailed) else invert(ta) @ res.b_to_a @ tb_sw

    return fitter


def _select_steps(
    a: NeckTrack,
    b: NeckTrack,
    pairs: Pairs,
    frames: _Frames,
    result: RigidFit,
    ta: FloatArray,
    tb: FloatArray,
    model: Model,
    fit_height: bool,
    floors: bool,
    offset: int,
    notes: dict[str, Any],
    config: RegistrationConfig,
    robust: Callable[..., RigidFit | FitFailed],
    replane: Callable[[FloatArray], FloatArray] | None = None,
) -> tuple[FloatArray, npt.NDArray[np.bool_], Fitter, dict[str, FloatArray]]:
    """Model selection on held-out time blocks (:mod:`~tracking.registration.selection`):
    the plain fit (the configured joints, no balance, no view bias), the configured steps,
    each configured step alone, the centre-axis joints or the Neck alone, and the all-joint
    fit when the neck path cannot constrain the pose (or ``all_joints``). Returns the chosen
    pose in the fit's frames, its neck inliers, its fitter (camera space) and the plausible
    alternatives' full-data poses (camera space; :func:`_plausible`)."""
    configured = invert(ta) @ result.b_to_a @ tb
    up_a = a.floor.normal if floors and a.floor is not None else None
    q0 = assess(
        a.sensor_id, b.sensor_id, pairs.neck_a, pairs.neck_b, configured, result.inliers,
        up_a=up_a, constrained_tilt=floors,
    )  # fmt: skip
    pipes: dict[str, tuple[bool, bool, tuple[str, ...]]] = {"plain": (False, False, config.joints)}
    if config.select:
        pipes["configured"] = (config.balance, config.view_bias, config.joints)
        if config.balance:
            pipes["balance"] = (True, False, config.joints)
        if config.view_bias:
            pipes["view_bias"] = (False, True, config.joints)
        other = ("Neck",) if len(config.joints) > 1 else CENTRE_JOINTS
        pipes["neck" if len(config.joints) > 1 else "centre_joints"] = (False, False, other)
    frames_of = {config.joints: frames}
    fitters: dict[str, Fitter] = {}
    twins: dict[str, Callable[..., FloatArray | None]] = {}
    for name, (bal, vb, joints) in pipes.items():
        if joints not in frames_of:
            frames_of[joints] = _Frames(pairs, frames.to_a, frames.to_b, joints)
        fitters[name] = _pipeline_fitter(frames_of[joints], ta, tb, bal, vb, robust, replane)
    offer_all = config.all_joints is True or (config.all_joints is None and q0.degenerate)
    if offer_all:
        # Without floors the all-joint fit needs no levelling: six degrees of freedom between
        # the cameras (the neck planes of squats do not level them).
        fa, fb, m = (ta, tb, model) if floors else (np.eye(4), np.eye(4), "full")

        def all_joint_fitter(sw: FloatArray) -> FloatArray | None:
            fb_sw = replane(sw) if floors and replane is not None else fb
            res = fit_all_joints(
                pairs, fa, fb_sw, fa @ configured @ invert(fb_sw), model=m,
                fit_height=fit_height, sample_weight=sw,
            )  # fmt: skip
            return None if isinstance(res, FitFailed) else invert(fa) @ res[0].b_to_a @ fb_sw

        fitters["all_joints"] = all_joint_fitter

        def least_squares_fitter(
            sw: FloatArray, robust_pose: FloatArray | None = None
        ) -> FloatArray | None:
            """The all-joint fit's least-squares twin (camera space) for weights ``sw``,
            labelled front/rear by ``robust_pose`` (the all-joint pose of the same weights;
            fitted when not given)."""
            robust_pose = all_joint_fitter(sw) if robust_pose is None else robust_pose
            if robust_pose is None:
                return None
            fb_sw = replane(sw) if floors and replane is not None else fb
            res = least_squares_twin(
                pairs, fa, fb_sw, fa @ robust_pose @ invert(fb_sw), model=m,
                fit_height=fit_height, sample_weight=sw,
            )  # fmt: skip
            return None if isinstance(res, FitFailed) else invert(fa) @ res @ fb_sw

        twins["all_joints"] = least_squares_fitter
    rivals: list[str] = []
    if config.all_joints is True:
        chosen = "all_joints"
        notes["selection"] = {"chosen": chosen, "forced": True}
    else:
        # The configured steps stand unless a candidate beats them on held-out blocks: steps
        # that model a systematic error (balance, view bias) need not lower a raw residual.
        sel = select(pairs, fitters, plain="configured" if "configured" in fitters else "plain")
        chosen = sel.chosen
        rivals = sel.indistinguishable()
        notes["selection"] = {"chosen": chosen, "held_out_mm": sel.scores_mm}
    notes["selected_steps"] = _chosen_steps(chosen, pipes, config)
    alternatives = _plausible(fitters, rivals, len(pairs))
    if chosen == "configured":
        return result.b_to_a, result.inliers, fitters[chosen], alternatives
    pose = fitters[chosen](np.ones(len(pairs)))
    if pose is None:  # the full data failed where the folds did not: keep the configured fit
        notes["selection"]["chosen"] = "configured"
        fallback = fitters.get("configured", fitters["plain"])
        return result.b_to_a, result.inliers, fallback, alternatives
    if chosen in twins:
        # The definitional uncertainty of the pose (JCGM 200:2012, 2.27): where the two
        # views' skeletons disagree systematically (each camera's body model places a joint
        # a little differently), a robust and a least-squares fit of the same correspondences
        # define "the" pose differently, by an amount that resampling the walk cannot see
        # (both move together). The least-squares twin's distance enters the bounds.
        twin = twins[chosen](np.ones(len(pairs)), pose)
        if twin is not None:
            alternatives["least_squares"] = twin
    if chosen == "all_joints":
        corr = joint_correspondences(pairs, np.eye(4), np.eye(4), pose)
        notes["all_joints"] = {"correspondences": len(corr), "mirrored_samples":
                               int(corr.mirrored.sum())}  # fmt: skip
    if chosen != "configured":
        for key in ("view_bias_mm", "view_bias_sd_mm"):
            if not pipes.get(chosen, (False, False))[1]:
                notes.pop(key, None)
    r = np.linalg.norm(pairs.neck_a - apply(pose, pairs.neck_b), axis=1)
    inliers = r < max(config.inlier_threshold_m, 3.0 * float(np.median(r)))
    return ta @ pose @ invert(tb), inliers, fitters[chosen], alternatives


def _plausible(fitters: dict[str, Fitter], rivals: list[str], n: int) -> dict[str, FloatArray]:
    """Full-data poses (camera space) of the candidates the held-out blocks cannot tell apart
    from the chosen one (``rivals``, :meth:`~tracking.registration.selection.Selection.
    indistinguishable`), so that their disagreement is part of the pose's uncertainty
    (:func:`~tracking.registration.uncertainty.model_spread`)."""
    out: dict[str, FloatArray] = {}
    for name in rivals:
        pose = fitters[name](np.ones(n))
        if pose is not None:
            out[name] = pose
    return out


def _chosen_steps(
    chosen: str, pipes: dict[str, tuple[bool, bool, tuple[str, ...]]], config: RegistrationConfig
) -> list[str]:
    """The steps the chosen candidate uses (for the report)."""
    if chosen == "all_joints":
        return ["all_joints"]
    bal, vb, joints = pipes[chosen]
    out = [n for n, on in (("balance", bal), ("view_bias", vb)) if on]
    extra = [j for j in joints if j != "Neck"]
    return [*out, f"joints:{'+'.join(extra)}"] if extra else [*out, "joints:Neck"]


def _view_bias(
    fr: _Frames, start: RigidFit, w: FloatArray, model: Model, fit_height: bool
) -> ViewBiasFit | FitFailed:
    """:func:`~tracking.registration.viewbias.fit_view_bias` of a pair from a robust start
    (``w`` ``(N,)`` the per-sample prior weights)."""
    c = fr.corr
    cam_a = fr.to_a[:3, 3]
    cam_b = fr.to_b[:3, 3]
    phi_a, known_a = user_rotation(fr.pairs.t_ns, fr.pa, cam_a)
    phi_b, known_b = user_rotation(fr.pairs.t_ns, fr.pb, cam_b)
    known = (known_a & known_b)[c.sample]
    # Tukey weights of the start, recomputed on all rows.
    u = start.residuals_m / (TUKEY_C * max(start.scale_m, 1e-4))
    rw = np.where(u < 1.0, (1.0 - u**2) ** 2, 0.0) * w[c.sample]
    basis_a = bias_basis(c.dst, cam_a, phi_a[c.sample])
    basis_b = bias_basis(c.src, cam_b, phi_b[c.sample])
    return fit_view_bias(c, start, rw, known, basis_a, basis_b, model=model, fit_height=fit_height)


def _refine_offset(
    a: NeckTrack,
    b: NeckTrack,
    offset: int,
    frames: _Frames,
    start: RigidFit,
    model: Model,
    fit_height: bool,
    config: RegistrationConfig,
) -> int:
    """The extra clock offset (ns) within +-``refine_window_ms`` that minimises the rms of a
    least-squares fit on the starting fit's inliers (grid of 5 ms, then a parabola)."""
    keep_t = set(frames.pairs.t_ns[start.inliers].tolist())
    step_ms = 5.0
    deltas = np.arange(-config.refine_window_ms, config.refine_window_ms + 1e-9, step_ms)
    costs = np.full(len(deltas), np.inf)
    for i, d in enumerate(deltas):
        p = pair(a, shifted(b, offset + int(d * 1e6)), max_gap_ns=config.max_gap_ns)
        sel = np.isin(p.t_ns, list(keep_t))
        if sel.sum() < config.min_pairs:
            continue
        pa, pb = apply(frames.to_a, p.neck_a[sel]), apply(frames.to_b, p.neck_b[sel])
        t = fit(pb, pa, model=model, fit_height=fit_height)
        costs[i] = float(np.mean(np.sum((pa - apply(t, pb)) ** 2, axis=1)))
    best_ms = grid_minimum(deltas, costs)
    return 0 if best_ms is None else round(best_ms * 1e6)


# -- the whole rig --------------------------------------------------------------------------


def register_tracks(
    tracks: dict[str, NeckTrack],
    config: RegistrationConfig = RegistrationConfig(),
    *,
    source: dict[str, Any] | None = None,
    progress: Progress | None = None,
) -> Registration:
    """Register every sensor of ``tracks`` (on one clock, or ``clock=estimate``) to the master.

    Raises :class:`RegistrationError` when a sensor saw nobody or cannot be linked to the
    master through overlapping pairs (the message lists the pairs that lacked data).
    """
    say = progress or (lambda _m: None)
    ids = list(tracks)
    if len(ids) < 2:
        raise RegistrationError(
            f"{len(ids)} sensor(s); registration relates at least two",
            code="too_few_sensors",
            params={"n": len(ids)},
        )
    master = config.master or ids[0]
    if master not in tracks:
        raise RegistrationError(
            f"master {master!r} is not a sensor of the recording ({ids})",
            code="unknown_master",
            params={"master": master, "sensors": ids},
        )
    empty = [s for s in ids if len(tracks[s]) < config.min_pairs]
    if empty:
        raise RegistrationError(
            f"sensor(s) {empty} saw no person long enough ({config.min_pairs} samples with a "
            "tracked neck needed): walk through their views, or check that they are running",
            code="saw_nobody",
            params={"sensors": empty, "needed": config.min_pairs},
        )
    results: list[PairRegistration | PairFailed] = []
    for sa, sb in combinations(ids, 2):
        say(f"registering {sb} to {sa}")
        results.append(register_pair(tracks[sa], tracks[sb], config))
    if config.clock is ClockMode.estimate:
        results = _refuse_by_loops(results)
    edges = [
        Edge(r.sensor_a, r.sensor_b, r.b_to_a, r.quality.error_metric_mm / 1000.0,
             r.pairs.neck_a, r.pairs.neck_b, r.quality.rms_mm / 1000.0)
        for r in results if isinstance(r, PairRegistration)
    ]  # fmt: skip
    graph = PairGraph(ids, edges)
    unreachable = sorted(set(ids) - graph.reachable(master))
    unlinked: dict[str, str] = {}
    if unreachable:
        lacking = "; ".join(
            f"{r.sensor_a}-{r.sensor_b}: {r.reason}"
            for r in results
            if isinstance(r, PairFailed)
            and (r.sensor_a in unreachable or r.sensor_b in unreachable)
        )
        text = (
            f"sensor(s) {unreachable} cannot be linked to the master {master!r}: no pair with "
            f"enough overlap and a determined clock offset ({lacking})"
        )
        if not config.partial:
            raise RegistrationError(
                text,
                code="unlinked",
                params={
                    "sensors": unreachable,
                    "master": master,
                    "pairs": [
                        {"sensors": [r.sensor_a, r.sensor_b], "reason": r.reason}
                        | ({"code": r.code, **r.params} if r.code else {})
                        for r in results
                        if isinstance(r, PairFailed)
                        and (r.sensor_a in unreachable or r.sensor_b in unreachable)
                    ],
                },
            )
        unlinked = {
            sid: "; ".join(
                f"{r.sensor_a}-{r.sensor_b}: {r.reason}"
                for r in results
                if isinstance(r, PairFailed) and sid in (r.sensor_a, r.sensor_b)
            )
            or "linked only to other sensors that cannot be linked"
            for sid in unreachable
        }
        ids = [s for s in ids if s not in unreachable]
        graph = PairGraph(ids, [e for e in edges if e.a in ids and e.b in ids])
        edges = graph.edges
    chains = cross_validate(graph, master, graph.best_chains(master))
    chain_poses = {s: c.cam_to_master for s, c in chains.items()}
    scores = {"best_chain": consistency_mm(graph, chain_poses)}
    graph_poses: dict[str, FloatArray] | None = None
    winner: Literal["best_chain", "pose_graph"] = "best_chain"
    if len(edges) > len(ids) - 1:  # a loop: the pose graph has something to balance
        say("global optimisation (pose graph)")
        graph_poses = optimise(graph, master, chains)
        scores["pose_graph"] = consistency_mm(graph, graph_poses)
        if scores["pose_graph"] < scores["best_chain"]:
            winner = "pose_graph"
    poses = graph_poses if winner == "pose_graph" and graph_poses is not None else chain_poses
    mt = tracks[master]
    world_from_master = (
        mt.floor.cam_to_floor() if config.floor and mt.floor is not None else np.eye(4)
    )
    by_pair = {(r.sensor_a, r.sensor_b): r for r in results if isinstance(r, PairRegistration)}
    clocks = rig_clocks(
        tracks,
        [(a, b, r.time_offset_ns, r.b_to_a) for (a, b), r in by_pair.items()],
        {sid: chains[sid].path for sid in ids},
        config.clock.value,
        config.max_gap_ns,
    )
    sensors: dict[str, SensorExtrinsics] = {}
    for sid in ids:
        chain = chains[sid]
        hops = zip(chain.path, chain.path[1:], strict=False)
        links = [by_pair.get((u, v)) or by_pair.get((v, u)) for u, v in hops]
        unconstrained = sorted({u for r in links if r is not None for u in r.quality.unconstrained})
        if tracks[sid].floor is None or not config.floor:
            unconstrained.append("this camera's own floor (none estimated)")
        sensors[sid] = SensorExtrinsics(
            world_from_master @ poses[sid],
            {
                "chain": list(chain.path),
                "error_metric_mm": chain.error_m * 1000.0,
                "rms_mm": max((r.quality.rms_mm for r in links if r is not None), default=0.0),
                "chain_spread_mm": chain.spread_mm,
                "chain_spread_deg": chain.spread_deg,
                "alternatives": chain.alternatives,
                "degenerate": any(r.quality.degenerate for r in links if r is not None),
                "unconstrained": unconstrained,
                "floor": None if tracks[sid].floor is None else {
                    "pitch_deg": tracks[sid].floor.pitch_deg,  # type: ignore[union-attr]
                    "roll_deg": tracks[sid].floor.roll_deg,  # type: ignore[union-attr]
                    "height_m": tracks[sid].floor.height_m,  # type: ignore[union-attr]
                },
            },
            clocks[sid],
        )  # fmt: skip
    pair_docs = [r.quality.to_dict() if isinstance(r, PairRegistration) else r.to_dict()
                 for r in results]  # fmt: skip
    refused = [{"sensor_a": r.sensor_a, "sensor_b": r.sensor_b, "reason": r.reason}
               for r in results if isinstance(r, PairFailed) and r.refused]  # fmt: skip
    ext = Extrinsics(
        master=master,
        sensors=sensors,
        created=datetime.now(UTC),
        floor_aligned=bool(config.floor and mt.floor is not None),
        method={
            **config.to_dict(),
            "winner": winner,
            "consistency_mm": scores,
            "refused_pairs": refused,
            "unlinked": unlinked,
        },
        source=dict(source or {}),
        pairs=tuple(pair_docs),
    )
    return Registration(ext, tuple(results), chains, graph_poses, winner, scores)


def _refuse_by_loops(
    results: list[PairRegistration | PairFailed],
) -> list[PairRegistration | PairFailed]:
    """``results`` with the pairs whose estimated clock offsets the loops of pairs contradict
    refused (:func:`~tracking.registration.offsets.loop_refusals`)."""
    edges = []
    for r in results:
        if isinstance(r, PairRegistration):
            sd_ms = r.quality.extra.get("clock_offset", {}).get("sd_ms")
            edges.append(ClockEdge(r.sensor_a, r.sensor_b, r.time_offset_ns,
                                   None if sd_ms is None else sd_ms * 1e6))  # fmt: skip
    refused = loop_refusals(edges)
    return [
        PairFailed(r.sensor_a, r.sensor_b, why, len(r.pairs), refused=True, code="offset_loop")
        if isinstance(r, PairRegistration)
        and (why := refused.get(frozenset((r.sensor_a, r.sensor_b)))) is not None
        else r
        for r in results
    ]


def register(
    recording: Recording,
    config: RegistrationConfig = RegistrationConfig(),
    *,
    source: dict[str, Any] | None = None,
    start_s: float | None = None,
    stop_s: float | None = None,
    progress: Progress | None = None,
) -> Registration:
    """Capture, align clocks and :func:`register_tracks` a whole recording."""
    tracks = align_clocks(
        capture(recording, start_s=start_s, stop_s=stop_s), recording, config.clock
    )
    src = {
        "sensors": [s.sensor_id for s in recording.sensors],
        "samples": {sid: len(t) for sid, t in tracks.items()},
        "meta": {k: v for k, v in recording.meta.items() if isinstance(v, (str, int, float))},
        **(source or {}),
    }
    reg = register_tracks(tracks, config, source=src, progress=progress)
    if config.clock is ClockMode.truth:  # the opt-in ablation: store the clocks it used
        ext = reg.extrinsics
        clocks = with_truth_clocks(
            {sid: s.clock for sid, s in ext.sensors.items() if s.clock is not None}, recording
        )
        sensors = {sid: replace(s, clock=clocks[sid]) for sid, s in ext.sensors.items()}
        reg = replace(reg, extrinsics=replace(ext, sensors=sensors))
    return reg
