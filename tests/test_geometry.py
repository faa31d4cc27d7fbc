"""The exact orientation predicate: float filter plus rational fallback, in all call forms."""

from fractions import Fraction

import numpy as np
from hypothesis import given, settings, strategies as st

from dapf_core.geometry.predicates import orient, orient_points

from .conftest import examples


def exact_sign(a, b, c) -> int:
    det = (Fraction(a[0]) - Fraction(c[0])) * (Fraction(b[1]) - Fraction(c[1])) - (
        Fraction(a[1]) - Fraction(c[1])) * (Fraction(b[0]) - Fraction(c[0]))
    return (det > 0) - (det < 0)


def near_collinear(rng: np.random.Generator, n: int) -> np.ndarray:
    """(n, 3, 2) triples whose third point lies on, or one ulp off, the line of the first two."""
    a = rng.uniform(-1e3, 1e3, (n, 2))
    b = rng.uniform(-1e3, 1e3, (n, 2))
    t = rng.choice([0.0, 0.5, 1.0, 0.1, 1 / 3, 2.0, rng.uniform()], n)[:, None]
    c = a + t * (b - a)
    c = np.where(rng.uniform(size=(n, 1)) < 0.5, np.nextafter(c, np.inf), c)
    c[::7] = a[::7]  # exact repeats
    return np.stack([a, b, c], axis=1)


def test_vectorised_broadcast_and_scalar_forms_agree_with_rationals():
    rng = np.random.default_rng(7)
    tri = near_collinear(rng, 3000)
    a, b, c = tri[:, 0], tri[:, 1], tri[:, 2]
    want = np.array([exact_sign(*t) for t in tri])
    assert set(want) == {-1, 0, 1}  # the sample exercises every branch
    got = orient(a[:, 0], a[:, 1], b[:, 0], b[:, 1], c[:, 0], c[:, 1])
    assert got.dtype == np.int8 and got.shape == (3000,)
    assert np.array_equal(got, want)
    assert [orient_points(*t) for t in tri] == want.tolist()
    # One fixed segment against many points, and all-scalar calls, broadcast the same way.
    fixed = orient(a[0, 0], a[0, 1], b[0, 0], b[0, 1], c[:, 0], c[:, 1])
    assert np.array_equal(fixed, [exact_sign(tri[0, 0], tri[0, 1], p) for p in c])
    single = orient(*tri[3].ravel()[[0, 1, 2, 3, 4, 5]])
    assert single.shape == (1,) and single[0] == want[3]


@settings(max_examples=examples(300), deadline=None)
@given(st.lists(st.floats(-1e6, 1e6, allow_nan=False, allow_subnormal=True), min_size=6, max_size=6))
def test_any_float_triple(values):
    a, b, c = values[0:2], values[2:4], values[4:6]
    want = exact_sign(a, b, c)
    assert orient_points(a, b, c) == want
    assert orient(*values)[0] == want
    assert orient(*(np.float64(v) for v in values))[0] == want
