"""``dizzy evaluate`` and ``dizzy sweep``: BROAD-style scores and parameter sweeps.

Contracts:

    dizzy evaluate LOG... --variant NAME[,NAME...] [--set [VARIANT:]name=value ...]
                   [--json | --csv] [--chart OUT.png] [--init sensors|identity]
    dizzy sweep --preset NAME (--grid name=lo:hi:n[:log] | --grid name=v1,v2,...)...
                [--random N --range name=lo:hi[:log] ... --seed S] --logs LOG...
                [--metric incl_rmse_deg] [--scheduler tcp://host:port] [--workers N]
                --out results.csv [--save-as NAME] [--no-progress]

``--set name=value`` applies to every variant; ``--set vqf:tau_acc_s=2`` to one. Every
command takes ``--variants-file`` (default ``$DIZZY_VARIANTS_FILE`` or
``~/.config/dizzy/variants.json``). Bad input exits with code 2 and one line on stderr (the
``dispatch`` of ``estimator.cli``).
"""

from __future__ import annotations

import argparse
import io
import json
import math
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from estimator.custom_variants import CustomVariant, check_name, save_custom_variant
from estimator.errors import ParamError
from estimator.log import ImuLog
from estimator.scoring import SCORE_METRICS, Score, combine_scores, score_series
from estimator.variants import VariantSpec, resolve_variant, run_spec

COLUMNS = ("incl_rmse_deg", "incl_max_deg", "heading_rmse_deg", "heading_max_deg",
           "heading_offset_deg", "n_scored")  # fmt: skip
OVERALL = "overall"


def _load(path: str) -> ImuLog:
    from estimator.importers import read_log

    return read_log(Path(path))


def parse_variant_sets(
    items: Sequence[str] | None, variants: Sequence[str]
) -> dict[str, dict[str, str]]:
    """``["kp_rp=0.2", "vqf:tau_acc_s=2"]`` -> per-variant overrides (unprefixed: every variant)."""
    out: dict[str, dict[str, str]] = {v: {} for v in variants}
    for item in items or []:
        target, colon, rest = item.partition(":")
        if not colon or "=" in target:
            target, rest = "", item
        name, sep, value = rest.partition("=")
        if not sep or not name.strip():
            raise ParamError(f"--set expects [variant:]name=value, got {item!r}", field=item)
        if target and target not in out:
            raise ParamError(f"--set {item!r}: {target!r} is not one of the --variant names",
                             field="variant")  # fmt: skip
        for v in [target] if target else variants:
            out[v][name.strip()] = value.strip()
    return out


def resolve_specs(
    names: str, sets: Sequence[str] | None, variants_file: str | None
) -> dict[str, VariantSpec]:
    """``--variant`` (comma-separated, repeatable joined) and ``--set`` -> name -> spec."""
    variants = list(dict.fromkeys(n.strip() for n in names.split(",") if n.strip()))
    if not variants:
        raise ParamError("--variant needs at least one name", field="variant")
    per = parse_variant_sets(sets, variants)
    return {v: resolve_variant(v, per[v], variants_file=variants_file) for v in variants}


def evaluate(logs: dict[str, ImuLog], specs: dict[str, VariantSpec], *, init: str = "sensors"
             ) -> dict[str, dict[str, Score]]:  # fmt: skip
    """log name (plus ``overall``) -> variant -> :class:`Score`."""
    table: dict[str, dict[str, Score]] = {}
    for log_name, log in logs.items():
        if log.truth is None:
            raise ParamError(f"log {log_name!r} has no truth to score against", field="log")
        table[log_name] = {v: score_series(log, run_spec(log, s, init=init).series)
                           for v, s in specs.items()}  # fmt: skip
    if len(logs) > 1:
        table[OVERALL] = {v: combine_scores([table[n][v] for n in logs]) for v in specs}
    return table


def _fmt(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "-"
    return str(value) if isinstance(value, int) else f"{value:.2f}"


def format_table(table: dict[str, dict[str, Score]]) -> str:
    """The per-log tables (and the overall one) as aligned text."""
    width = max(len(v) for rows in table.values() for v in rows) + 2
    lines = []
    for log_name, rows in table.items():
        lines.append(
            f"== {log_name}"
            + (" (mean of the logs' RMSEs, largest max)" if log_name == OVERALL else "")
        )
        lines.append(f"{'variant':<{width}}" + "".join(f"{c:>19}" for c in COLUMNS))
        for v, s in rows.items():
            d = s.to_dict()
            lines.append(f"{v:<{width}}" + "".join(f"{_fmt(d[c]):>19}" for c in COLUMNS))
        lines.append("")
    return "\n".join(lines)


def format_csv(table: dict[str, dict[str, Score]]) -> str:
    buf = io.StringIO()
    buf.write("log,variant," + ",".join(COLUMNS) + "\n")
    for log_name, rows in table.items():
        for v, s in rows.items():
            d = s.to_dict()
            buf.write(
                f"{log_name},{v},"
                + ",".join("" if d[c] is None else f"{d[c]:.6g}" for c in COLUMNS)
                + "\n"
            )
    return buf.getvalue()


def write_chart(table: dict[str, dict[str, Score]], path: str) -> None:
    """Grouped bars: inclination and heading RMSE per log, one bar per variant (PNG, Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    logs = list(table)
    variants = list(next(iter(table.values())))
    fig, axes = plt.subplots(2, 1, figsize=(min(14.0, 3.0 + 1.4 * len(logs)), 7.5))
    colors = plt.get_cmap("tab20").colors
    x = np.arange(len(logs))
    w = 0.8 / len(variants)
    for ax, metric, title in zip(axes, ("incl_rmse_deg", "heading_rmse_deg"),
                                 ("inclination RMSE (°)", "heading RMSE, offset removed (°)"), strict=True):  # fmt: skip
        for i, v in enumerate(variants):
            vals = [getattr(table[n][v], metric) or 0.0 for n in logs]
            ax.bar(x + (i - (len(variants) - 1) / 2) * w, vals, w, label=v, color=colors[i % 20])
        ax.set_xticks(x, logs, fontsize=8)
        ax.set_title(title)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    out = Path(path)
    tmp = out.with_name(out.name + ".tmp.png")
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    tmp.replace(out)


def cmd_evaluate(args: argparse.Namespace) -> int:
    specs = resolve_specs(",".join(args.variant), args.set, args.variants_file)
    logs: dict[str, ImuLog] = {}
    for path in args.logs:
        name = Path(path).stem
        logs[name if name not in logs else path] = _load(path)
    table = evaluate(logs, specs, init=args.init)
    if args.json:
        body = {log: {v: s.to_dict() for v, s in rows.items()} for log, rows in table.items()}
        sys.stdout.write(json.dumps({"variants": {v: s.to_dict() for v, s in specs.items()},
                                     "scores": body}, indent=2) + "\n")  # fmt: skip
    elif args.csv:
        sys.stdout.write(format_csv(table))
    else:
        sys.stdout.write(format_table(table))
    if args.chart:
        write_chart(table, args.chart)
    return 0


def sweep_points(args: argparse.Namespace) -> list[dict[str, Any]]:
    """The parameter sets of ``dizzy sweep``'s ``--grid`` / ``--random --range`` options."""
    from estimator.sweep import grid_points, parse_grid, parse_range, random_points

    if args.random:
        if args.grid:
            raise ParamError("--grid and --random are exclusive", field="grid")
        if not args.range:
            raise ParamError("--random needs at least one --range name=lo:hi", field="range")
        axes = [parse_range(r) for r in args.range]
        return [{}, *random_points(axes, args.random, seed=args.seed)]
    if not args.grid:
        raise ParamError(
            "give --grid name=... (repeatable) or --random N with --range", field="grid"
        )
    return grid_points([parse_grid(g) for g in args.grid])


def cmd_sweep(args: argparse.Namespace) -> int:
    from estimator.sweep import make_client, run_sweep

    if args.save_as:
        check_name(args.save_as)
    points = sweep_points(args)
    logs: dict[str, ImuLog] = {}
    for path in args.logs:
        logs[Path(path).stem] = _load(path)
    client = make_client(args.scheduler, args.workers) if args.scheduler or args.workers else None
    try:
        result = run_sweep(args.preset, points, logs, metric=args.metric, out=args.out, client=client,
                           variants_file=args.variants_file, progress=not args.no_progress)  # fmt: skip
    finally:
        if client is not None:
            cluster = getattr(client, "cluster", None) if not args.scheduler else None
            client.close()
            if cluster is not None:
                cluster.close()
    sys.stdout.write(
        f"{result.ran} parameter sets run, {result.done_before} already in {args.out}\n"
    )
    if result.best is None or result.best_spec is None:
        sys.stdout.write("no successful parameter set\n")
        return 1
    changed = {k: v for k, v in result.best_spec.params.items()
               if v != resolve_variant(args.preset, variants_file=args.variants_file).params[k]}  # fmt: skip
    sys.stdout.write(
        f"best {args.metric} = {result.best['objective']:.4f} with {changed or '(the preset)'}\n"
    )
    if args.save_as:
        saved = save_custom_variant(
            CustomVariant(
                name=args.save_as, kind=result.best_spec.kind, base=args.preset,
                params=result.best_spec.params,
                description=f"{args.preset} tuned by a sweep: {args.metric} {result.best['objective']:.3f} over {', '.join(logs)}",
                source={"sweep_table": str(Path(args.out).resolve()), "metric": args.metric,
                        "objective": result.best["objective"], "logs": list(logs), "changed": changed},
            ),
            path=args.variants_file,
        )  # fmt: skip
        sys.stdout.write(f"saved as variant {saved.name!r}\n")
    return 0


def add_commands(subparsers: argparse._SubParsersAction) -> None:
    """Register ``evaluate`` and ``sweep`` on ``estimator.cli.build_parser()``'s subparsers."""
    p = subparsers.add_parser("evaluate", help="BROAD-style scores of variants on logs with truth")
    p.add_argument("logs", nargs="+", metavar="LOG", help="logs with truth (any supported format)")
    p.add_argument(
        "--variant",
        action="append",
        required=True,
        help="variant name(s), comma-separated or repeated: presets, vqf, vqf_offline, fusion, custom",
    )
    p.add_argument(
        "--set",
        action="append",
        metavar="[VARIANT:]NAME=VALUE",
        help="parameter override, for every variant or one (repeatable)",
    )
    fmt = p.add_mutually_exclusive_group()
    fmt.add_argument("--json", action="store_true")
    fmt.add_argument("--csv", action="store_true")
    p.add_argument("--chart", metavar="OUT.png", help="also write a bar chart")
    p.add_argument("--init", choices=("sensors", "identity"), default="sensors")
    p.add_argument("--variants-file", help="custom variants JSON file")
    p.set_defaults(func=cmd_evaluate)

    p = subparsers.add_parser("sweep", help="grid/random search of a variant's parameters (dask)")
    p.add_argument("--preset", required=True, help="the variant whose parameters are swept")
    p.add_argument("--grid", action="append", metavar="NAME=LO:HI:N[:log]|NAME=V1,V2,...")
    p.add_argument(
        "--random", type=int, metavar="N", help="N random parameter sets (plus the preset itself)"
    )
    p.add_argument("--range", action="append", metavar="NAME=LO:HI[:log]")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--logs", nargs="+", required=True, metavar="LOG")
    p.add_argument("--metric", default="incl_rmse_deg", choices=SCORE_METRICS)
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="an existing Dask scheduler")
    p.add_argument("--workers", type=int, help="local workers (default: all cores)")
    p.add_argument("--out", required=True, help="results CSV (resumed if it exists)")
    p.add_argument("--save-as", metavar="NAME", help="save the best set as this custom variant")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--variants-file", help="custom variants JSON file")
    p.set_defaults(func=cmd_sweep)  # fmt: skip


def main(argv: Sequence[str] | None = None) -> int:
    """Stand-alone entry (until ``estimator.cli`` registers these commands)."""
    from estimator.cli import dispatch

    parser = argparse.ArgumentParser(prog="dizzy")
    add_commands(parser.add_subparsers(dest="command", required=True))
    return dispatch(parser.parse_args(argv))


if __name__ == "__main__":
    raise SystemExit(main())
