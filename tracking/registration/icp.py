"""Neck-joint ICP with open3d's registration pipeline (the paper's 4.2: the neck points gathered
over time by two cameras as two point clouds, aligned by iterative closest points).

:func:`refine` is the refinement step of our pipeline (start from the time-correspondence fit,
small correspondence distance). :func:`neck_icp` is the paper's base method on its own: plain
point-to-point ICP of the two neck clouds, started from the centroids' offset at several
headings about the cameras' vertical axes (Kinects stand upright; ICP alone converges only
from a nearby start), the start with the best fitness and lowest inlier RMSE wins.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt
import open3d as o3d

from tracking.registration.rigid import FitFailed, as_transform

FloatArray = npt.NDArray[np.float64]

#: Headings tried by :func:`neck_icp` (degrees about camera +y).
START_HEADINGS_DEG: Final = tuple(range(0, 360, 45))


@dataclass(frozen=True)
class IcpResult:
    """``b_to_a`` ``(4, 4)``; open3d's ``fitness`` (share of b's points with a neighbour within
    the correspondence distance) and ``inlier_rmse_m``."""

    b_to_a: FloatArray
    fitness: float
    inlier_rmse_m: float

    def __bool__(self) -> bool:
        return True


def _cloud(points: FloatArray) -> o3d.geometry.PointCloud:
    pc = o3d.geometry.PointCloud()
    pc.points = o3d.utility.Vector3dVector(np.ascontiguousarray(points, dtype=np.float64))
    return pc


def refine(
    neck_b: npt.ArrayLike,
    neck_a: npt.ArrayLike,
    init_b_to_a: FloatArray,
    *,
    max_distance_m: float = 0.05,
    iterations: int = 50,
) -> IcpResult | FitFailed:
    """Point-to-point ICP of the b cloud ``(N, 3)`` onto the a cloud ``(M, 3)`` from
    ``init_b_to_a``."""
    src = np.asarray(neck_b, dtype=np.float64)
    dst = np.asarray(neck_a, dtype=np.float64)
    if len(src) < 10 or len(dst) < 10:
        return FitFailed(
            f"ICP needs 10 points per cloud, got {len(src)} and {len(dst)}",
            code="icp_few_points",
            params={"a": len(src), "b": len(dst), "needed": 10},
        )
    res = o3d.pipelines.registration.registration_icp(
        _cloud(src),
        _cloud(dst),
        max_distance_m,
        np.asarray(init_b_to_a, dtype=np.float64),
        o3d.pipelines.registration.TransformationEstimationPointToPoint(),
        o3d.pipelines.registration.ICPConvergenceCriteria(max_iteration=iterations),
    )
    if res.fitness == 0.0:
        return FitFailed(
            f"ICP found no neighbours within {max_distance_m * 1000:.0f} mm",
            code="icp_no_neighbours",
            params={"mm": round(max_distance_m * 1000)},
        )
    return IcpResult(np.array(res.transformation), float(res.fitness), float(res.inlier_rmse))


def neck_icp(neck_b: npt.ArrayLike, neck_a: npt.ArrayLike) -> IcpResult | FitFailed:
    """The paper's base method: ICP of the two neck clouds without time correspondences, floor
    or plane (see the module docstring for the starts). Coarse (0.3 m) then fine (0.05 m)."""
    src = np.asarray(neck_b, dtype=np.float64)
    dst = np.asarray(neck_a, dtype=np.float64)
    if len(src) < 10 or len(dst) < 10:
        return FitFailed(
            f"ICP needs 10 points per cloud, got {len(src)} and {len(dst)}",
            code="icp_few_points",
            params={"a": len(src), "b": len(dst), "needed": 10},
        )
    cs, cd = src.mean(axis=0), dst.mean(axis=0)
    best: IcpResult | None = None
    for deg in START_HEADINGS_DEG:
        a = np.radians(deg)
        r = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
        init = as_transform(r, cd - r @ cs)
        coarse = refine(src, dst, init, max_distance_m=0.3)
        if isinstance(coarse, FitFailed):
            continue
        fine = refine(src, dst, coarse.b_to_a, max_distance_m=0.05)
        if isinstance(fine, FitFailed):
            continue
        key = (fine.fitness, -fine.inlier_rmse_m)
        if best is None or key > (best.fitness, -best.inlier_rmse_m):
            best = fine
    if best is None:
        return FitFailed("ICP did not converge from any start", code="icp_no_start")
    return best
