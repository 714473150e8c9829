"""Min/max-per-bucket decimation of time series for plotting (uPlot-style, spikes survive).

A window of ``n`` samples is cut into ``m <= max_points // 2`` buckets of equal sample count.
Each bucket emits two points on a shared time axis: at the time of the bucket's first sample
and at the time of its last sample. For every series the two values are the bucket's minimum
and maximum, in the order in which they occur, so a one-sample spike is always drawn and the
envelope of the signal is exact at any zoom. NaN samples are ignored inside a bucket (a
bucket of NaN only gives NaN, i.e. a gap). A window of at most ``max_points`` samples is
returned as is, every sample.

Pure numpy; no knowledge of logs or runs.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.floating]


@dataclass(frozen=True)
class Decimated:
    """A decimated window.

    Attributes:
        t: (M,) the time axis shared by every series (same dtype as the input ``t``).
        ys: the series, each (M,), same dtype as its input.
        n_total: number of input samples inside the window.
        decimated: False when every sample of the window is returned.
    """

    t: FloatArray
    ys: list[FloatArray]
    n_total: int
    decimated: bool


def window(t: FloatArray, t0: float | None, t1: float | None) -> tuple[int, int]:
    """Index range ``[i0, i1)`` of the samples with ``t0 <= t <= t1`` (``t`` increasing).

    ``None`` means the start (``t0``) or the end (``t1``) of the log.
    """
    i0 = 0 if t0 is None else int(np.searchsorted(t, t0, side="left"))
    i1 = t.shape[0] if t1 is None else int(np.searchsorted(t, t1, side="right"))
    return i0, max(i0, i1)


def _bucket_minmax(block: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Per row of ``block`` (m, k): the (first, second) extreme values in time order."""
    nan = np.isnan(block)
    i_min = np.argmin(np.where(nan, np.inf, block), axis=1)
    i_max = np.argmax(np.where(nan, -np.inf, block), axis=1)
    v_min = np.take_along_axis(block, i_min[:, None], axis=1)[:, 0]
    v_max = np.take_along_axis(block, i_max[:, None], axis=1)[:, 0]
    min_first = i_min <= i_max
    return np.where(min_first, v_min, v_max), np.where(min_first, v_max, v_min)


def minmax(t: FloatArray, ys: Sequence[FloatArray], max_points: int) -> Decimated:
    """Decimate ``ys`` (each shaped like ``t``) to at most ``max_points`` points per series.

    Args:
        t: (N,) increasing sample times.
        ys: series of shape (N,), any float dtype.
        max_points: the largest number of points to return per series, >= 2.

    Returns:
        the decimated window (see the module docstring for the bucket layout).

    Raises:
        ValueError: if ``max_points < 2`` or a series does not match ``t``.
    """
    if max_points < 2:
        raise ValueError(f"max_points must be >= 2, got {max_points}")
    n = int(t.shape[0])
    for y in ys:
        if y.shape != t.shape:
            raise ValueError(f"series shape {y.shape} does not match t {t.shape}")
    if n <= max_points:
        return Decimated(t=t, ys=list(ys), n_total=n, decimated=False)
    k = -(-n // (max_points // 2))  # samples per bucket, >= 2
    n_full = (n // k) * k
    starts = np.arange(0, n, k)
    ends = np.minimum(starts + k, n) - 1
    t_out = np.empty(2 * starts.shape[0], dtype=t.dtype)
    t_out[0::2] = t[starts]
    t_out[1::2] = t[ends]
    out: list[FloatArray] = []
    for y in ys:
        first, second = _bucket_minmax(y[:n_full].reshape(-1, k))
        if n_full < n:
            f_tail, s_tail = _bucket_minmax(y[n_full:].reshape(1, -1))
            first, second = np.append(first, f_tail), np.append(second, s_tail)
        v = np.empty(2 * first.shape[0], dtype=y.dtype)
        v[0::2] = first
        v[1::2] = second
        out.append(v)
    return Decimated(t=t_out, ys=out, n_total=n, decimated=True)
