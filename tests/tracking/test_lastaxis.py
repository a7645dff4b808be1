"""The written-out last-axis reductions give numpy's own results bit for bit (the ergonomics
angles and the fusion use them in place of ``np.linalg.norm`` and ``.all(axis=-1)``)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from tracking.lastaxis import all_finite, dot, norm

#: Ordinary, tiny, huge (overflowing when squared), zero, signed zero and non-finite values.
_values = st.one_of(
    st.floats(-1e3, 1e3),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, -1e-300, 1e300, np.nan, np.inf, -np.inf]),
)


def _arrays(last: int) -> st.SearchStrategy[np.ndarray]:
    return hnp.arrays(
        np.float64,
        st.tuples(st.integers(1, 40), st.integers(1, 3)).map(lambda s: (*s, last)),
        elements=_values,
    )


@settings(max_examples=200)
@given(st.integers(2, 4).flatmap(lambda d: st.tuples(_arrays(d), _arrays(d))))
def test_bit_identical_to_numpy(pair: tuple[np.ndarray, np.ndarray]) -> None:
    a, b = pair
    b = np.resize(b, a.shape)
    with np.errstate(all="ignore"):
        np.testing.assert_array_equal(norm(a), np.linalg.norm(a, axis=-1), strict=True)
        np.testing.assert_array_equal(dot(a, b), np.sum(a * b, axis=-1), strict=True)
        # Broadcasting one vector against many, as the angle code does.
        np.testing.assert_array_equal(
            dot(a, b[:1, :1]), np.sum(a * b[:1, :1], axis=-1), strict=True
        )
    np.testing.assert_array_equal(all_finite(a), np.isfinite(a).all(axis=-1), strict=True)


def test_signs_of_zero_and_nan_positions() -> None:
    a = np.array([[-0.0, -0.0, -0.0], [np.nan, 0.0, 1.0], [3.0, 4.0, 0.0]])
    assert np.signbit(norm(a)[0]) == np.signbit(np.linalg.norm(a, axis=-1)[0])
    assert np.isnan(norm(a)[1]) and norm(a)[2] == 5.0
    assert all_finite(a).tolist() == [True, False, True]
