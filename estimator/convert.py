"""Convert any supported log to a dizzy CSV: ``python -m estimator.convert IN OUT.csv``.

Options: ``--digits N`` rounds every value to N significant digits first (the writer prints
``%.9g``, which then drops the trailing zeros: smaller files); ``--meta key=value`` adds header
lines. Exit code 2 with a one-line message on a bad log.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

import numpy as np

from estimator.errors import DizzyError
from estimator.importers import dizzy_csv, read_log
from estimator.log import ImuLog

logger = logging.getLogger(__name__)


def round_significant(values: np.ndarray, digits: int) -> np.ndarray:
    """Round to ``digits`` significant digits; NaN and 0 pass through. values: any shape."""
    values = np.asarray(values, dtype=np.float64)
    finite = np.isfinite(values) & (values != 0)
    out = values.copy()
    mag = np.floor(np.log10(np.abs(values[finite])))
    scale = 10.0 ** (digits - 1 - mag)
    out[finite] = np.round(values[finite] * scale) / scale
    return out


def rounded(log: ImuLog, digits: int) -> ImuLog:
    """A copy of ``log`` with every float column rounded (t keeps full precision)."""

    def r(a: np.ndarray | None) -> np.ndarray | None:
        return None if a is None else round_significant(a, digits)

    return ImuLog(
        t=log.t,
        gyro=r(log.gyro),
        accel=r(log.accel),
        mag=r(log.mag),
        onboard=r(log.onboard),
        truth=r(log.truth),
        score_mask=log.score_mask,
        extra={k: round_significant(v, digits) for k, v in log.extra.items()},
        meta=dict(log.meta),
        warnings=list(log.warnings),
    )


def convert(
    src: str | Path,
    dst: str | Path,
    *,
    digits: int | None = None,
    drop: tuple[str, ...] = (),
    meta: dict[str, str] | None = None,
) -> ImuLog:
    """Read ``src`` (any format), write ``dst`` as a dizzy CSV; returns the log written.

    Raises:
        UnknownFormatError, LogFormatError: from :func:`estimator.importers.read_log`.
        NotReplayableError: the log has no raw gyro/accel (e.g. MatrixPilot telemetry).

    Args:
        drop: extra columns to leave out.
        meta: ``# key: value`` lines to add (``source`` and ``format`` are added automatically).
    """
    log = read_log(src)
    log.require_replayable()  # a dizzy CSV needs raw gyro/accel; telemetry cannot be one
    for name in drop:
        log.extra.pop(name, None)
    if digits is not None:
        log = rounded(log, digits)
    header = {"source": f"{Path(src).name} ({log.meta.get('format')})", "frame": "udb"}
    header.update(meta or {})
    dizzy_csv.write(log, dst, meta=header)
    for w in log.warnings:
        logger.warning("%s", w)
    return log


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point."""
    parser = argparse.ArgumentParser(prog="python -m estimator.convert", description=__doc__)
    parser.add_argument("src")
    parser.add_argument("dst")
    parser.add_argument("--digits", type=int, default=None, help="significant digits (>= 7)")
    parser.add_argument("--drop", action="append", default=[], help="extra column to leave out")
    parser.add_argument("--meta", action="append", default=[], help="header line key=value")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(message)s")
    if args.digits is not None and not 1 <= args.digits <= 17:
        parser.error("--digits must be between 1 and 17")
    meta = dict(kv.split("=", 1) for kv in args.meta if "=" in kv)
    try:
        log = convert(args.src, args.dst, digits=args.digits, drop=tuple(args.drop), meta=meta)
    except (DizzyError, OSError) as exc:
        logger.error("%s: %s", args.src, exc)
        return 2
    logger.info(
        "wrote %s: %d samples, columns %s", args.dst, log.n_samples, ", ".join(log.columns())
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
