#!/usr/bin/env bash
# One command: install everything and start the dashboard with the sample logs
# (SQLite + files under ./.dizzy-data, no external service). Extra args go to `dizzy serve`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install.sh
exec .venv/bin/dizzy serve --data-dir .dizzy-data "$@"
