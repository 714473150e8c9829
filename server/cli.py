"""``dizzy serve``: the whole product on the embedded storage, and the ``dizzy`` entry point.

``main`` builds the estimator's parser (``estimator.cli.build_parser``), adds ``serve`` and
dispatches; the console script ``dizzy`` points here.
"""

from __future__ import annotations

import argparse
import logging
from collections.abc import Sequence
from pathlib import Path

logger = logging.getLogger(__name__)


def serve(
    host: str = "127.0.0.1", port: int = 8000, data_dir: str | Path | None = None,
    *, access_log: bool = False,
) -> None:  # fmt: skip
    """Run uvicorn (one worker) on ``create_app``; other settings come from ``DIZZY_*``."""
    import uvicorn

    from server.app import create_app
    from server.config import Settings

    settings = Settings(data_dir=Path(data_dir)) if data_dir is not None else Settings()
    uvicorn.run(
        create_app(settings), host=host, port=port, workers=1, log_level="info",
        access_log=access_log,
    )  # fmt: skip


def _cmd_serve(args: argparse.Namespace) -> int:
    serve(host=args.host, port=args.port, data_dir=args.data_dir, access_log=args.access_log)
    return 0


def add_serve_command(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``serve [--host] [--port] [--data-dir]`` on a subparsers object."""
    p = subparsers.add_parser("serve", help="start the dashboard server (SQLite + files)")
    p.add_argument("--host", default="127.0.0.1", help="interface (default: 127.0.0.1)")
    p.add_argument("--port", type=int, default=8000, help="TCP port (default: 8000)")
    p.add_argument(
        "--data-dir", default=None,
        help="where the database and log files live (default: $DIZZY_DATA_DIR or .dizzy-data)",
    )  # fmt: skip
    p.add_argument("--access-log", action="store_true", help="log every request")
    p.set_defaults(func=_cmd_serve)
    return p


def build_parser() -> tuple[argparse.ArgumentParser, argparse._SubParsersAction]:
    """The estimator's parser plus ``serve`` (only ``serve`` if the estimator CLI is absent)."""
    try:
        from estimator.cli import build_parser as estimator_parser
    except ImportError:
        parser = argparse.ArgumentParser(prog="dizzy")
        sub = parser.add_subparsers(dest="command", required=True)
    else:
        parser, sub = estimator_parser()
    add_serve_command(sub)
    return parser, sub


def main(argv: Sequence[str] | None = None) -> int:
    """The ``dizzy`` command: estimator subcommands and ``serve``."""
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    parser, _ = build_parser()
    args = parser.parse_args(argv)
    if args.command == "serve":
        return _cmd_serve(args)
    from estimator.cli import dispatch

    return dispatch(args)


if __name__ == "__main__":
    raise SystemExit(main())
