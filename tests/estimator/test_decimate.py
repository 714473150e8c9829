"""Min/max-per-bucket decimation: bounded, spike-preserving, exact when the window is small."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from estimator.decimate import minmax, window


def test_short_window_returns_every_sample() -> None:
    t = np.arange(100.0)
    y = np.sin(t)
    out = minmax(t, [y], 100)
    assert not out.decimated
    assert out.n_total == 100
    np.testing.assert_array_equal(out.t, t)
    np.testing.assert_array_equal(out.ys[0], y)


def test_one_sample_spike_survives() -> None:
    t = np.arange(1_000_003) / 200.0
    y = np.zeros_like(t)
    y[777_777] = 9.0
    y[123_456] = -4.0
    out = minmax(t, [y], 1000)
    assert out.decimated
    assert out.ys[0].max() == 9.0 and out.ys[0].min() == -4.0
    i = int(np.argmax(out.ys[0]))
    assert out.t[i - 1] <= t[777_777] <= out.t[i + 1]


def test_min_and_max_keep_time_order() -> None:
    t = np.arange(10.0)
    y = np.array([0, 5, 1, 1, 1, -3, 1, 1, 1, 1], dtype=float)  # bucket 1: max then min
    out = minmax(t, [y], 4)  # 2 buckets of 5 samples
    np.testing.assert_array_equal(out.t, [0, 4, 5, 9])
    np.testing.assert_array_equal(out.ys[0], [0, 5, -3, 1])


def test_nan_is_ignored_inside_a_bucket_and_an_all_nan_bucket_is_a_gap() -> None:
    t = np.arange(8.0)
    y = np.array([np.nan, 2, np.nan, 1, np.nan, np.nan, np.nan, np.nan])
    out = minmax(t, [y], 4)
    np.testing.assert_array_equal(out.ys[0][:2], [2, 1])
    assert np.isnan(out.ys[0][2:]).all()


def test_dtype_is_kept() -> None:
    t = np.arange(50.0)
    out = minmax(t, [np.ones(50, dtype=np.float32)], 10)
    assert out.ys[0].dtype == np.float32 and out.t.dtype == np.float64


def test_window_is_inclusive_and_clamped() -> None:
    t = np.arange(10.0)
    assert window(t, 2.0, 5.0) == (2, 6)
    assert window(t, None, None) == (0, 10)
    assert window(t, 20.0, 30.0) == (10, 10)
    assert window(t, 5.0, 2.0) == (5, 5)


def test_rejects_max_points_below_two() -> None:
    with pytest.raises(ValueError, match="max_points"):
        minmax(np.arange(5.0), [np.arange(5.0)], 1)


@settings(max_examples=60, deadline=None)
@given(
    n=st.integers(0, 5000),
    max_points=st.integers(2, 600),
    seed=st.integers(0, 2**16),
)
def test_bounded_envelope_and_monotonic_time(n: int, max_points: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    t = np.cumsum(rng.uniform(0.001, 0.01, n))
    y = rng.normal(size=n)
    out = minmax(t, [y, -y], max_points)
    assert out.t.shape[0] <= max_points
    assert all(v.shape == out.t.shape for v in out.ys)
    assert np.all(np.diff(out.t) >= 0)
    if n:
        assert out.ys[0].max() == y.max() and out.ys[0].min() == y.min()
        assert out.ys[1].max() == (-y).max()
