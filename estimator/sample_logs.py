"""Generate the simulated sample logs: one dizzy CSV per scenario of the note.

    python -m estimator.sample_logs [--out sample_logs] [--seed 0] [--only NAME ...]

Writes ``<out>/<scenario>.csv`` for every scenario of :data:`estimator.scenarios.SCENARIOS`
with its defaults. Deterministic: the same command writes the same bytes.
"""

from __future__ import annotations

import argparse
import logging
from collections.abc import Sequence
from pathlib import Path

from estimator.importers import dizzy_csv
from estimator.scenarios import SCENARIOS, simulate

log = logging.getLogger(__name__)


def write_sample_logs(
    out: Path, *, seed: int = 0, names: Sequence[str] | None = None
) -> list[Path]:
    """Simulate each scenario in ``names`` (default: all) and write ``out/<name>.csv``.

    Returns:
        The paths written, in order.

    Raises:
        ParamError: for an unknown scenario name.
    """
    out.mkdir(parents=True, exist_ok=True)
    written = []
    for name in names or list(SCENARIOS):
        imu_log = simulate(name, seed=seed)
        path = out / f"{name}.csv"
        dizzy_csv.write(imu_log, path, meta=imu_log.meta)
        log.info(
            "wrote %s: %d samples, %.1f s, %.1f MB",
            path,
            imu_log.n_samples,
            imu_log.duration_s,
            path.stat().st_size / 1e6,
        )
        written.append(path)
    return written


def main(argv: Sequence[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    parser = argparse.ArgumentParser(
        prog="python -m estimator.sample_logs",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "--out", type=Path, default=Path("sample_logs"), help="output folder (default: sample_logs)"
    )
    parser.add_argument("--seed", type=int, default=0, help="random seed (default: 0)")
    parser.add_argument(
        "--only",
        nargs="+",
        choices=sorted(SCENARIOS),
        metavar="NAME",
        help=f"only these scenarios ({', '.join(SCENARIOS)})",
    )
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    write_sample_logs(args.out, seed=args.seed, names=args.only)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
