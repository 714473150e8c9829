"""Canonical dizzy CSV logs generated for the server tests and the benchmark.

A level board on a turntable about body z (down): rests and spins, with an exact truth
attitude R_earth_body = Rz(psi), the gyro reading psi', accel (0, 0, -1) g and a magnetometer
B_body = R^T B_earth at ``mag_every`` samples (empty cells between readings).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import numpy.typing as npt

B_EARTH = np.array([0.0, 0.45, 0.35])  # West, North, Down (any unit)


def spin_profile(t: npt.NDArray[np.float64], *, period_s: float = 120.0) -> npt.NDArray[np.float64]:
    """Yaw rate, rad/s: rest for the first third of each period, then a 78 RPM spin."""
    phase = np.mod(t, period_s) / period_s
    return np.where(phase < 1 / 3, 0.0, 78 * 2 * np.pi / 60)


def canonical_csv(
    n: int, *, rate_hz: float = 200.0, truth: bool = True, mag_every: int = 50,
    spike_at: int | None = None, seed: int = 0,
) -> bytes:  # fmt: skip
    """A dizzy CSV of ``n`` samples; ``spike_at`` puts one 5 rad/s spike into gx there."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) / rate_hz
    w = spin_profile(t)
    psi = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) / rate_hz)])
    c, s = np.cos(psi), np.sin(psi)
    gyro = np.column_stack([np.zeros(n), np.zeros(n), w]) + rng.normal(0, 1e-3, (n, 3))
    if spike_at is not None:
        gyro[spike_at, 0] = 5.0
    accel = np.tile([0.0, 0.0, -1.0], (n, 1)) + rng.normal(0, 1e-3, (n, 3))
    # B_body = R^T B_earth with R = Rz(psi): rows of R are (c, -s, 0), (s, c, 0), (0, 0, 1)
    mag = np.column_stack([c * B_EARTH[0] + s * B_EARTH[1], -s * B_EARTH[0] + c * B_EARTH[1],
                           np.full(n, B_EARTH[2])])  # fmt: skip
    cols = {"t": t, "gx": gyro[:, 0], "gy": gyro[:, 1], "gz": gyro[:, 2],
            "ax": accel[:, 0], "ay": accel[:, 1], "az": accel[:, 2]}  # fmt: skip
    block = [np.round(v, 9) for v in cols.values()]
    lines = ["# source: tests/server/factories.py", "# gyro_units: rad/s", "# accel_units: g"]
    header = list(cols) + ["mx", "my", "mz"]
    if truth:
        z, o = np.zeros(n), np.ones(n)
        rmat = [c, -s, z, s, c, z, z, z, o]
        header += [f"true_r{i}" for i in range(9)]
    text_cols = [np.char.mod("%.9g", v) for v in block]
    has_mag = np.arange(n) % mag_every == 0
    for k in range(3):
        text_cols.append(np.where(has_mag, np.char.mod("%.6g", mag[:, k]), ""))
    if truth:
        text_cols += [np.char.mod("%.9g", v) for v in rmat]
    rows = np.char.add(text_cols[0], "")
    for col in text_cols[1:]:
        rows = np.char.add(np.char.add(rows, ","), col)
    return ("\n".join([*lines, ",".join(header), *rows.tolist()]) + "\n").encode()


def write_canonical_csv(path: Path, n: int, **kw: object) -> Path:
    path.write_bytes(canonical_csv(n, **kw))  # type: ignore[arg-type]
    return path
