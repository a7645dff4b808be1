"""EN 1005-4:2005+A1:2008 Safety of machinery — Human physical performance — Part 4:
Evaluation of working postures and movements in relation to machinery.

EN 1005-4 adds **movements** with their frequency to the static-posture concept of ISO 11226.
The standard's text was not available. Verified here is only the criteria table as DELMIA
3DEXPERIENCE's Human Task Simulation "Fault Monitor" implements it (methods note 2.6, [V]):

* trunk side bending or twisting: ≤ 10° acceptable; ≥ 10° at < 2/min conditionally
  acceptable; ≥ 10° at ≥ 2/min not acceptable;
* upper arm: 0–20° acceptable, 20–60° at < 2/min acceptable, at ≥ 2/min conditionally
  acceptable; > 60° not acceptable;
* a third segment (label cut off; taken here as the neck, flexion relative to the trunk):
  0–40° acceptable; > 40° at < 2/min conditionally acceptable; > 40° static or at ≥ 2/min
  not acceptable.

Trunk flexion, from general knowledge of the standard ([U], check before use): 0–20°
acceptable; 20–60° static conditionally acceptable (ISO 11226 holding time), moving at < 2/min
acceptable, at ≥ 2/min conditionally acceptable; > 60° static not recommended, moving at
< 2/min conditionally acceptable, at ≥ 2/min not recommended.

A posture is static when held more than 4 s. The frequency is the number of movements into
the range per minute in a centred 60 s window; a movement is an entry into the range seen from
a measured angle outside it, so a tracking gap (the angle missing for a few frames) inside a
held posture is no movement.
"""

from __future__ import annotations

from typing import Final

import numpy as np

from ergonomics._arrays import FloatArray, onsets, rolling_rate_per_min, run_duration_s
from ergonomics.angles.body import BodyAngles
from ergonomics.methods import _checks
from ergonomics.methods.iso11226 import holding_time_s
from ergonomics.methods.zones import Zone, ZoneSeries

STATIC_S: Final = 4.0
LOW_FREQUENCY_PER_MIN: Final = 2.0

A = float(Zone.ACCEPTABLE)
C = float(Zone.CONDITIONAL)
N = float(Zone.NOT_RECOMMENDED)


def _motion(
    in_range: np.ndarray, t_s: FloatArray, known: np.ndarray
) -> tuple[FloatArray, np.ndarray]:
    """Movements per minute into ``in_range`` and the frames that are part of a static hold.

    A movement is counted where the angle enters the range from a known angle outside it
    (``known``: the angle is measured); a tracking gap is no movement."""
    freq = rolling_rate_per_min(onsets(in_range, known), t_s)
    static = run_duration_s(in_range, t_s) > STATIC_S
    return freq, static


def _series(
    name: str, value: FloatArray, zone: FloatArray, hold: FloatArray, freq: FloatArray
) -> ZoneSeries:
    zone = np.where(np.isnan(value), np.nan, zone)
    hold = np.where(zone == N, 0.0, np.where(zone == C, hold, np.inf))
    return ZoneSeries(name, value, zone, hold, np.where(np.isnan(value), np.nan, freq))


def assess(a: BodyAngles) -> list[ZoneSeries]:
    """Per-frame EN 1005-4 zones (arms: the worse side); every angle within ±180°."""
    _checks.body_angles(a)
    t = a.t_s
    flex = a.trunk_flexion_deg
    mid = (flex > 20.0) & (flex <= 60.0)
    high = flex > 60.0
    f_mid, s_mid = _motion(mid | high, t, np.isfinite(flex))
    f_high, s_high = _motion(high, t, np.isfinite(flex))
    low_mid, low_high = f_mid < LOW_FREQUENCY_PER_MIN, f_high < LOW_FREQUENCY_PER_MIN
    z_trunk = np.select(
        [high & s_high, high & low_high, high, mid & s_mid, mid & low_mid, mid],
        [N, C, N, C, A, C],
        default=A,
    )
    h_trunk = np.where(mid, holding_time_s("trunk", flex), np.inf)
    trunk_freq = np.where(high, f_high, f_mid)

    asym = np.fmax(np.abs(a.trunk_twist_deg), np.abs(a.trunk_lateral_bend_deg))
    clearly = asym >= 10.0
    f_asym, _ = _motion(clearly, t, np.isfinite(asym))
    z_asym = np.where(clearly, np.where(f_asym < LOW_FREQUENCY_PER_MIN, C, N), A)

    elev = np.fmax(a.upper_arm_elevation_deg[:, 0], a.upper_arm_elevation_deg[:, 1])
    arm_mid = (elev > 20.0) & (elev <= 60.0)
    f_arm, _ = _motion(arm_mid | (elev > 60.0), t, np.isfinite(elev))
    z_arm = np.where(elev > 60.0, N, np.where(arm_mid & (f_arm >= LOW_FREQUENCY_PER_MIN), C, A))

    neck = a.neck_flexion_deg
    bent = neck > 40.0
    f_neck, s_neck = _motion(bent, t, np.isfinite(neck))
    z_neck = np.where(bent, np.where(s_neck | (f_neck >= LOW_FREQUENCY_PER_MIN), N, C), A)
    inf = np.full(t.shape, np.inf)
    return [
        _series("trunk flexion", flex, z_trunk, h_trunk, trunk_freq),
        _series("trunk asymmetry", asym, z_asym, inf, f_asym),
        _series("upper arm elevation", elev, z_arm, inf, f_arm),
        _series("neck flexion", neck, z_neck, inf, f_neck),
    ]
