#!/usr/bin/env bash
# One command: install everything (chromium included) and run the whole test suite:
# lint and format check, type checks of the web code, web unit tests, and every pytest test (slow and browser too).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install.sh --browser
.venv/bin/ruff check .
.venv/bin/ruff format --check .
if [ -f web/package.json ]; then
  (cd web && npm run --silent check)
fi
.venv/bin/pytest -m "" -n 2 "$@"
