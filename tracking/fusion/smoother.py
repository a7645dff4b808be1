"""Fixed-interval smoothing of fused joints: the live filter forward, Rauch-Tung-Striebel back.

A recording has the future as well as the past, so each joint's estimate may use both. The
state is the live filter's (:mod:`~tracking.fusion.filter`): position and velocity per joint
coordinate, white-noise acceleration of spectral density ``accel_sigma^2``, one 2 x 2
covariance per joint shared by its coordinates. The forward pass is the live filter's step
(:func:`~tracking.fusion.filter.kalman_step`) at every instant, predicting through instants
without a measurement; the backward pass is the RTS smoother (Rauch, Tung, Striebel, AIAA J.
3(8), 1965; Bar-Shalom et al. 2001, sec. 8.6):

    ``C_t = P_t|t F' P_t+1|t^-1``,  ``x_t|T = x_t|t + C_t (x_t+1|T - x_t+1|t)``,
    ``P_t|T = P_t|t + C_t (P_t+1|T - P_t+1|t) C_t'``.

* **Measurement noise per view from the weights.** The fused joint is the weighted mean of its
  views; with the weights read as inverse variances its variance is ``meas_sigma^2 / W``, ``W``
  the summed weight of the views that carry it (:attr:`Measurements.weight`). A joint two
  good views see counts twice one seen by one; a fallback joint (every weight zero) hardly.
* **Outliers.** An innovation beyond ``gate`` sigmas counts with its variance inflated by
  ``(d / gate)^2`` (Huber); one beyond ``reset_m`` restarts the joint (a new segment; nothing
  is smoothed across it).
* **Gaps, entries and exits.** Instants without a measurement are predicted forward and then
  smoothed from both sides (a short drop-out is bridged by the motion on either side); a joint
  unseen for ``reset_s`` restarts. Before a segment's first measurement (a view entry: the
  torso not yet tracked) the smoothed state is extrapolated backwards, after its last one
  (an exit) forwards; an estimate is reported only while its standard deviation stays under
  ``max_sigma_m``.

Every estimate carries its standard deviation (m, per coordinate), :attr:`Smoothed.sigma`.
The loops run over instants; each step is vectorised over persons x joints.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from tracking import lastaxis
from tracking.fusion.filter import FilterConfig, kalman_step

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class SmootherConfig:
    """``filter``: the motion model, resets (the live filter's :class:`FilterConfig`; its
    ``meas_sigma`` is not used here); ``meas_sigma``: noise (m) of a joint whose views' weights
    sum to 1; ``weight_floor``: the smallest summed weight counted; ``gate``: outlier gate
    (sigmas); ``max_sigma_m``: the largest standard deviation reported."""

    filter: FilterConfig = field(default_factory=FilterConfig)
    meas_sigma: float = 0.015
    weight_floor: float = 0.02
    gate: float = 3.0
    max_sigma_m: float = 0.05


@dataclass(frozen=True)
class Smoothed:
    """``positions`` (T, P, 25, 3) m, NaN where not reported; ``sigma`` (T, P, 25) their
    standard deviation (m, per coordinate; NaN where not reported); ``measured`` (T, P, 25)
    whether the instant had a measurement of the joint; ``forward`` (T, P, 25, 3) the forward
    pass alone (the causal estimate, NaN where never measured); ``restart`` (T, P, 25) where
    a joint restarted (a new segment)."""

    positions: FloatArray
    sigma: FloatArray
    measured: npt.NDArray[np.bool_]
    forward: FloatArray
    restart: npt.NDArray[np.bool_] | None = None


def measurement_variance(weight: FloatArray, config: SmootherConfig) -> FloatArray:
    """``(...)`` variance (m^2) of a fused joint whose views' weights sum to ``weight``."""
    return np.asarray(config.meas_sigma**2 / np.maximum(weight, config.weight_floor))


def smooth(
    z: FloatArray,
    r: FloatArray,
    dt_s: float,
    config: SmootherConfig | None = None,
    *,
    gate: float | None = None,
) -> Smoothed:
    """Smooth measurements ``z`` (T, P, 25, 3) (NaN: none) of variance ``r`` (T, P, 25) taken
    every ``dt_s`` seconds (see the module docstring). ``gate`` overrides the config's (``inf``:
    the live filter's forward pass exactly)."""
    c = config or SmootherConfig()
    fc = c.filter
    g = c.gate if gate is None else gate
    t_n = z.shape[0]
    shape = z.shape[1:-1]
    q = fc.accel_sigma**2
    dt = np.full(shape, dt_s)
    qxx, qxv, qvv = q * dt_s**3 / 3, q * dt_s**2 / 2, q * dt_s
    xf = np.full(z.shape, np.nan)
    vf = np.zeros(z.shape)
    pf = np.zeros((3, *z.shape[:-1]))  # xx, xv, vv
    pp = np.zeros((3, *z.shape[:-1]))
    xp_all = np.full(z.shape, np.nan)
    vp_all = np.zeros(z.shape)
    restart = np.zeros(z.shape[:-1], dtype=bool)
    measured = np.asarray(lastaxis.all_finite(z))
    x = np.full((*shape, 3), np.nan)
    v = np.zeros((*shape, 3))
    pxx, pxv, pvv = np.zeros(shape), np.zeros(shape), np.zeros(shape)
    unseen = np.full(shape, np.inf)
    flat = measured.reshape(t_n, math.prod(shape))
    every = [bool(b) for b in np.asarray(flat.all(axis=1))]
    some = [bool(b) for b in np.asarray(flat.any(axis=1))]
    for t in range(t_n):
        xp = x + v * dt_s
        pxx_p = pxx + 2 * dt_s * pxv + dt_s**2 * pvv + qxx
        pxv_p = pxv + dt_s * pvv + qxv
        pvv_p = pvv + qvv
        unseen = unseen + dt_s
        m = measured[t]
        xp_all[t], vp_all[t] = xp, v
        pp[0, t], pp[1, t], pp[2, t] = pxx_p, pxv_p, pvv_p
        if every[t]:  # the usual instant: no joint to predict through
            x, v, pxx, pxv, pvv, fresh = kalman_step(
                x, v, pxx, pxv, pvv, z[t], r[t], dt, fc, g, unseen=unseen
            )
            restart[t] = fresh
            unseen = np.zeros(shape)
        elif some[t]:
            xn, vn, axx, axv, avv, fresh = kalman_step(
                x, v, pxx, pxv, pvv, z[t], r[t], dt, fc, g, unseen=unseen
            )
            mm = m[..., None]
            x = np.where(mm, xn, xp)
            v = np.where(mm, vn, v)
            pxx = np.where(m, axx, pxx_p)
            pxv = np.where(m, axv, pxv_p)
            pvv = np.where(m, avv, pvv_p)
            restart[t] = fresh & m
            unseen = np.where(m, 0.0, unseen)
        else:
            x, pxx, pxv, pvv = xp, pxx_p, pxv_p, pvv_p
        xf[t], vf[t] = x, v
        pf[0, t], pf[1, t], pf[2, t] = pxx, pxv, pvv
    forward = np.where(measured[..., None], xf, np.nan)
    # Backward: RTS within segments, extrapolation backwards before a segment's start. The
    # gains and masks depend on the forward pass only: computed for all instants at once,
    # the loop is left with the recursion itself.
    xs = xf.copy()
    vs = vf.copy()
    ps = pf.copy()
    a, b, cc = pf[0, :-1], pf[1, :-1], pf[2, :-1]  # (T - 1, ...): P_t|t
    aa, bb, c2 = pp[0, 1:], pp[1, 1:], pp[2, 1:]  # P_t+1|t
    joined = ~restart[1:] & lastaxis.all_finite(xf[:-1])
    with np.errstate(invalid="ignore", divide="ignore"):
        det = aa * c2 - bb * bb
        u1, u2 = a + b * dt_s, b + cc * dt_s
        k11 = (u1 * c2 - b * bb) / det
        k12 = (b * aa - u1 * bb) / det
        k21 = (u2 * c2 - cc * bb) / det
        k22 = (cc * aa - u2 * bb) / det
    g11, g12, g21, g22 = k11[..., None], k12[..., None], k21[..., None], k22[..., None]
    own = np.where(np.isfinite(a), a, np.inf)
    may_back = ~joined & ~measured[:-1]
    flat = joined.reshape(joined.shape[0], math.prod(shape))
    all_joined = [bool(b) for b in np.asarray(flat.all(axis=1))]
    for t in range(t_n - 2, -1, -1):
        x1, v1 = xs[t + 1], vs[t + 1]
        s11, s12, s22 = ps[0, t + 1], ps[1, t + 1], ps[2, t + 1]
        dx = x1 - xp_all[t + 1]
        dv = v1 - vp_all[t + 1]
        d11, d12, d22 = s11 - aa[t], s12 - bb[t], s22 - c2[t]
        rx = xf[t] + g11[t] * dx + g12[t] * dv
        rv = vf[t] + g21[t] * dx + g22[t] * dv
        e11, e12, e21, e22 = k11[t], k12[t], k21[t], k22[t]
        r11 = a[t] + e11 * e11 * d11 + 2 * e11 * e12 * d12 + e12 * e12 * d22
        r12 = b[t] + e11 * e21 * d11 + (e11 * e22 + e12 * e21) * d12 + e12 * e22 * d22
        r22 = cc[t] + e21 * e21 * d11 + 2 * e21 * e22 * d12 + e22 * e22 * d22
        if all_joined[t]:  # the usual instant: every joint within its segment
            xs[t], vs[t] = rx, rv
            ps[0, t], ps[1, t], ps[2, t] = r11, r12, r22
            continue
        # Backwards from t + 1 (no measurement before it in its segment): x - v dt.
        bx = x1 - v1 * dt_s
        b11 = s11 - 2 * dt_s * s12 + dt_s**2 * s22 + qxx
        b12 = s12 - dt_s * s22 - qxv
        b22 = s22 + qvv
        jn = joined[t]
        back = may_back[t] & lastaxis.all_finite(x1) & (b11 < own[t])
        j = jn[..., None]
        bk = back[..., None]
        xs[t] = np.where(j, rx, np.where(bk, bx, xf[t]))
        vs[t] = np.where(j, rv, np.where(bk, v1, vf[t]))
        ps[0, t] = np.where(jn, r11, np.where(back, b11, a[t]))
        ps[1, t] = np.where(jn, r12, np.where(back, b12, b[t]))
        ps[2, t] = np.where(jn, r22, np.where(back, b22, cc[t]))
    with np.errstate(invalid="ignore"):
        sigma = np.sqrt(np.maximum(ps[0], 0.0))
        ok = lastaxis.all_finite(xs) & (sigma <= c.max_sigma_m)
    return Smoothed(
        positions=np.where(ok[..., None], xs, np.nan),
        sigma=np.where(ok, sigma, np.nan),
        measured=measured,
        forward=forward,
        restart=restart,
    )
