"""The kinematic body's solver (``tracking.fusion.kinematic``): the bones' sparse system."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from tracking.body import BONES, N_JOINTS
from tracking.fusion.kinematic import _PAIR_A, _PAIR_B, _PAIR_J, _PAIR_SIGN, _solve_bones


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), scale=st.floats(1e-6, 1.0))
def test_sparse_solve_is_the_dense_solve(seed: int, scale: float) -> None:
    """``J W^-1 J'`` of random skeletons (some joints without an estimate, their bones not
    held: 1 on the diagonal, 0 beside it) solved by the bones' elimination equals the dense
    solve, for joint variances spanning six decades."""
    rng = np.random.default_rng(seed)
    n = 16
    x = rng.normal(0.0, 0.3, (n, N_JOINTS, 3))
    d = x[:, BONES[:, 1]] - x[:, BONES[:, 0]]
    u = d / np.linalg.norm(d, axis=-1, keepdims=True)
    inv_w = scale * rng.uniform(1e-6, 1.0, (n, N_JOINTS)) ** 3
    ok = rng.random((n, N_JOINTS)) > 0.15
    act = ok[:, BONES[:, 0]] & ok[:, BONES[:, 1]]
    off = np.where(
        act[:, _PAIR_A] & act[:, _PAIR_B],
        _PAIR_SIGN * inv_w[:, _PAIR_J] * (u[:, _PAIR_A] * u[:, _PAIR_B]).sum(axis=-1),
        0.0,
    )
    diag = np.where(act, inv_w[:, BONES[:, 0]] + inv_w[:, BONES[:, 1]], 1.0)
    dense = np.zeros((n, len(BONES), len(BONES)))
    dense[:, _PAIR_A, _PAIR_B] = off
    dense[:, _PAIR_B, _PAIR_A] = off
    dense[:, np.arange(len(BONES)), np.arange(len(BONES))] = diag
    rhs = rng.normal(0.0, 0.05, (n, len(BONES)))
    got = _solve_bones(diag, off, rhs)
    # Both against the residual: the system is exactly solved, to its conditioning.
    np.testing.assert_allclose(np.einsum("nab,nb->na", dense, got), rhs, atol=1e-9 * 0.05)
    np.testing.assert_allclose(got, np.linalg.solve(dense, rhs[..., None])[..., 0], rtol=1e-6,
                               atol=1e-9 / scale)  # fmt: skip
