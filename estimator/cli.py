"""The ``dizzy`` command line (estimator side): simulate, replay, metrics, variants.

Contracts (relied on by users and scripts; extend, don't break):

    dizzy simulate SCENARIO --out FILE.csv [--seed N] [--set key=value ...]
    dizzy replay LOG.csv --variant NAME[,NAME...] [--set key=value ...] --out OUT.csv [--init sensors|identity]
    dizzy metrics LOG.csv --variant NAME[,...] [--set key=value ...] [--json] [--init ...]
    dizzy variants [--json]

A bad log or a bad parameter exits with code 2 and one line on stderr naming the
line/column or parameter. The server adds ``dizzy serve`` (see ``server/cli.py``).
"""

from __future__ import annotations

import argparse
import json
import logging
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from estimator import __version__
from estimator.attitude_init import INIT_MODES
from estimator.errors import DizzyError, ParamError
from estimator.log import ImuLog
from estimator.metrics import compute_metrics
from estimator.params import param_docs
from estimator.peers import PeerResult
from estimator.presets import DESCRIPTIONS, PRESETS
from estimator.run import KernelInputs, RunResult
from estimator.setup import OUT_NAMES
from estimator.variants import VariantSpec, resolve_variant, run_spec, variant_catalog

log = logging.getLogger(__name__)
REPLAY_COLUMNS = ("variant", "t", *OUT_NAMES[:20])
TRUTH_COLUMNS = ("tilt_err_deg", "heading_err_deg")


def parse_sets(items: Sequence[str] | None) -> dict[str, str]:
    """``["kp_rp=0.2", ...]`` -> ``{"kp_rp": "0.2"}``; values are validated later."""
    out: dict[str, str] = {}
    for item in items or []:
        name, sep, value = item.partition("=")
        if not sep or not name.strip():
            raise ParamError(f"--set expects name=value, got {item!r}", field=item)
        out[name.strip()] = value.strip()
    return out


def load_log(path: str) -> ImuLog:
    """Read any supported log (the importers' dispatcher), for the CLI."""
    from estimator.importers import read_log

    return read_log(Path(path))


def resolve_variants(
    names: str, sets: dict[str, str], variants_file: str | None = None
) -> dict[str, VariantSpec]:
    """``"baseline,vqf"`` + overrides -> name -> validated spec (``--set`` applies to all).

    Names are DCM presets, peers (``vqf``, ``vqf_offline``, ``fusion``) or saved custom
    variants (``dizzy sweep --save-as``).
    """
    variants = list(dict.fromkeys(n.strip() for n in names.split(",") if n.strip()))
    if not variants:
        raise ParamError("--variant needs at least one preset name", field="variant")
    return {name: resolve_variant(name, sets, variants_file=variants_file) for name in variants}


def run_all(args: argparse.Namespace) -> tuple[ImuLog, dict[str, RunResult | PeerResult]]:
    """Load ``args.log`` and replay it through every ``--variant`` (sharing the log's arrays)."""
    specs = resolve_variants(args.variant, parse_sets(args.set), args.variants_file)
    imu = load_log(args.log)
    inputs = KernelInputs.from_log(imu)
    return imu, {
        name: run_spec(imu, spec, init=args.init, inputs=inputs) for name, spec in specs.items()
    }


def cmd_replay(args: argparse.Namespace) -> int:
    imu, results = run_all(args)
    columns = list(REPLAY_COLUMNS[1:]) + (list(TRUTH_COLUMNS) if imu.has_truth else [])
    frames = []
    for name, result in results.items():
        nan = np.full(result.t.shape, np.nan)  # a peer has no DCM integrators, gains...
        frame = pd.DataFrame({"t": result.t, **{c: result.series.get(c, nan) for c in columns[1:]}})
        frame.insert(0, "variant", name)
        frames.append(frame)
    out = Path(args.out)
    tmp = out.with_name(out.name + ".tmp")
    pd.concat(frames, ignore_index=True).to_csv(tmp, index=False, float_format="%.10g")
    tmp.replace(out)
    return 0


def cmd_metrics(args: argparse.Namespace) -> int:
    imu, results = run_all(args)
    table = {name: compute_metrics(imu, r.series).to_dict() for name, r in results.items()}
    if args.json:
        sys.stdout.write(json.dumps(table, indent=2) + "\n")
        return 0
    keys = ("tilt_rmse_deg", "tilt_max_deg", "heading_rmse_deg", "heading_max_deg", "recover_s")
    sys.stdout.write(f"{'variant':<14}" + "".join(f"{k:>18}" for k in keys) + "\n")
    for name, row in table.items():
        cells = "".join(f"{'-' if row[k] is None else format(row[k], '.3f'):>18}" for k in keys)
        sys.stdout.write(f"{name:<14}{cells}\n")
    return 0


def cmd_variants(args: argparse.Namespace) -> int:
    docs = param_docs()
    presets = {
        name: {"description": DESCRIPTIONS[name], "params": p.to_dict()}
        for name, p in PRESETS.items()
    }
    if args.json:
        catalog = variant_catalog()
        out = {"version": __version__, "presets": presets, "params": docs, "variants": catalog}
        sys.stdout.write(json.dumps(out, indent=2) + "\n")
        return 0
    for name, info in presets.items():
        changed = {k: v for k, v in info["params"].items() if v != docs[k]["default"]}
        sys.stdout.write(
            f"{name:<12} {info['description']}\n{'':<12} {changed or '(all defaults)'}\n"
        )
    for entry in variant_catalog():
        if entry["kind"] != "dcm" or entry["name"] not in presets:
            sys.stdout.write(f"{entry['name']:<12} {entry['description']}\n")
    sys.stdout.write("\nDCM parameters (name, default, meaning):\n")
    for name, doc in docs.items():
        sys.stdout.write(f"  {name:<17} {doc['default']!s:<8} {doc['description']}\n")
    return 0


def cmd_simulate(args: argparse.Namespace) -> int:
    from estimator.importers import dizzy_csv
    from estimator.scenarios import simulate

    result = simulate(args.scenario, seed=args.seed, overrides=parse_sets(args.set))
    dizzy_csv.write(result, args.out, meta={k: v for k, v in result.meta.items() if k != "format"})
    return 0


def _add_run_options(p: argparse.ArgumentParser) -> None:
    p.add_argument("log", help="log file (dizzy CSV or any supported format)")
    p.add_argument("--variant", required=True, help="preset name(s), comma-separated")
    p.add_argument(
        "--set", action="append", metavar="NAME=VALUE", help="parameter override (repeatable)"
    )
    p.add_argument(
        "--init", choices=INIT_MODES, default="sensors", help="initial attitude (default: sensors)"
    )
    p.add_argument("--variants-file", help="saved custom variants (default: $DIZZY_VARIANTS_FILE)")


def build_parser() -> tuple[argparse.ArgumentParser, argparse._SubParsersAction]:
    """The parser with the estimator's subcommands; the server adds ``serve``."""
    parser = argparse.ArgumentParser(
        prog="dizzy", description="Replay IMU logs through DCM variants."
    )
    parser.add_argument("--version", action="version", version=f"dizzy {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("simulate", help="write a simulated log of one of the note's experiments")
    p.add_argument("scenario")
    p.add_argument("--out", required=True)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--set", action="append", metavar="NAME=VALUE", help="scenario parameter (repeatable)"
    )
    p.set_defaults(func=cmd_simulate)
    p = sub.add_parser("replay", help="replay a log through variants, write a CSV")
    _add_run_options(p)
    p.add_argument("--out", required=True)
    p.set_defaults(func=cmd_replay)
    p = sub.add_parser("metrics", help="tilt/heading error and recovery time against truth")
    _add_run_options(p)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_metrics)
    p = sub.add_parser("variants", help="list presets and parameters")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_variants)
    from estimator.cli_eval import add_commands  # evaluate, sweep

    add_commands(sub)
    return parser, sub


def dispatch(args: argparse.Namespace) -> int:
    """Run the chosen subcommand, turning domain errors into exit code 2 and one stderr line."""
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except DizzyError as exc:
        sys.stderr.write(f"dizzy {args.command}: error: {exc}\n")
        return 2
    except OSError as exc:
        sys.stderr.write(
            f"dizzy {args.command}: error: {exc.strerror or exc}: {exc.filename or ''}\n"
        )
        return 2


def main(argv: Sequence[str] | None = None) -> int:
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    parser, _ = build_parser()
    return dispatch(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
