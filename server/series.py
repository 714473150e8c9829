"""Encoding decimated series for the browser: columnar JSON, or a binary Float32 body.

JSON: ``{"t": [...], "series": {name: [...]}, "t0", "t1", "n_total", "decimated"}``, NaN as
``null``. Binary (``Accept: application/octet-stream``), little-endian throughout::

    bytes 0..3   b"DZS1"
    bytes 4..7   uint32 H, the length of the JSON header that follows
    H bytes      JSON {"names", "n", "t0", "t1", "n_total", "decimated"}, space-padded so
                 that 8 + H is a multiple of 8
    n float64    t
    n float32    per name, in the order of "names" (NaN where no value)
"""

from __future__ import annotations

import json
import math
import struct
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from estimator.decimate import minmax, window
from server.errors import RequestInputError

JSON_TYPE = "application/json"
BINARY_TYPE = "application/octet-stream"
MAGIC = b"DZS1"


def parse_names(raw: str | None, available: list[str]) -> list[str]:
    """The requested names (comma-separated; all when omitted), each checked against ``available``.

    Raises:
        RequestInputError: naming the first unknown series.
    """
    if raw is None or not raw.strip():
        return [a for a in available if a != "t"]
    names = list(dict.fromkeys(n.strip() for n in raw.split(",") if n.strip()))
    known = set(available)
    for name in names:
        if name not in known:
            listed = ", ".join(a for a in available if a != "t")
            raise RequestInputError(
                f"unknown series {name[:64]!r}; available: {listed}", field="names"
            )
    return names


def check_window(t0: float | None, t1: float | None, max_points: int, cap: int) -> None:
    if max_points > cap:
        raise RequestInputError(
            f"max_points must be <= {cap}, got {max_points}", field="max_points"
        )
    if t0 is not None and t1 is not None and t1 < t0:
        raise RequestInputError(f"t1 ({t1}) must not be before t0 ({t0})", field="t1")


def _json_array(a: npt.NDArray[np.floating]) -> str:
    if a.shape[0] == 0:
        return "[]"
    text = a.astype(str)
    bad = ~np.isfinite(a)
    if bad.any():
        text[bad] = "null"
    return "[" + ",".join(text.tolist()) + "]"


def _num(x: float | None) -> float | None:
    return None if x is None or not math.isfinite(x) else float(x)


def encode(
    t: npt.NDArray[np.float64],
    columns: Callable[[list[str]], list[npt.NDArray[np.floating]]],
    names: list[str],
    *,
    t0: float | None,
    t1: float | None,
    max_points: int,
    binary: bool,
) -> bytes:
    """Cut ``[t0, t1]`` out of the series, min/max-decimate it and encode it.

    Args:
        t: (N,) the full time axis, s.
        columns: returns the full (N,) arrays of the given names, in order.
        names: the series to send.
    """
    i0, i1 = window(t, t0, t1)
    dec = minmax(t[i0:i1], [c[i0:i1] for c in columns(names)], max_points)
    header = {
        "t0": _num(t0 if t0 is not None else (float(t[0]) if t.shape[0] else None)),
        "t1": _num(t1 if t1 is not None else (float(t[-1]) if t.shape[0] else None)),
        "n_total": dec.n_total,
        "decimated": dec.decimated,
    }
    if binary:
        meta = json.dumps({"names": names, "n": int(dec.t.shape[0]), **header}).encode()
        meta += b" " * (-(8 + len(meta)) % 8)
        parts = [MAGIC, struct.pack("<I", len(meta)), meta, dec.t.astype("<f8").tobytes()]
        parts += [y.astype("<f4").tobytes() for y in dec.ys]
        return b"".join(parts)
    series = ",".join(
        f"{json.dumps(name)}:{_json_array(y)}" for name, y in zip(names, dec.ys, strict=True)
    )
    tail = json.dumps(header)[1:-1]
    return f'{{"t":{_json_array(dec.t)},"series":{{{series}}},{tail}}}'.encode()
