#!/usr/bin/env bash
# Install everything Dizzy needs on a fresh Debian machine: uv + the locked Python
# environment (.venv), the web dashboard's npm packages and its build (web/dist).
# With --browser also Debian's chromium for the browser tests.
set -euo pipefail
cd "$(dirname "$0")/.."

if command -v uv >/dev/null 2>&1; then
  UV=(uv)
else  # from PyPI; a Debian system Python (PEP 668) takes it only as a --user install
  PIP=(python3 -m pip install --quiet --disable-pip-version-check "uv==0.13.14")
  "${PIP[@]}" 2>/dev/null || "${PIP[@]}" --user --break-system-packages
  UV=(python3 -m uv)  # works whether or not pip's script folder is on PATH
fi
# --compile-bytecode: every process (server, parser children, test workers) imports from .pyc,
# also where PYTHONDONTWRITEBYTECODE is set (pandas alone compiles for ~1 s otherwise)
"${UV[@]}" sync --frozen --quiet --compile-bytecode

if [ -f web/package.json ]; then
  (cd web && npm ci --no-audit --no-fund --loglevel=error && npm run --silent build)
fi

if [ "${1:-}" = "--browser" ] && ! [ -x /usr/bin/chromium ]; then
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq chromium >/dev/null
fi
