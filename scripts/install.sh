#!/usr/bin/env bash
# Install everything Dizzy needs on a fresh Debian machine: uv + the locked Python
# environment (.venv), the web dashboard's npm packages and its build (web/dist).
# With --browser also Debian's chromium for the browser tests.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! command -v uv >/dev/null 2>&1; then
  python3 -m pip install --quiet --disable-pip-version-check "uv==0.13.14"
fi
# --compile-bytecode: every process (server, parser children, test workers) imports from .pyc,
# also where PYTHONDONTWRITEBYTECODE is set (pandas alone compiles for ~1 s otherwise)
uv sync --frozen --quiet --compile-bytecode

if [ -f web/package.json ]; then
  (cd web && npm ci --no-audit --no-fund --loglevel=error && npm run --silent build)
fi

if [ "${1:-}" = "--browser" ] && ! [ -x /usr/bin/chromium ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium >/dev/null
fi
