#!/usr/bin/env bash
# The dashboard against a live exo run (dashboard_check.mjs): give it the URL exo-monitor --live
# printed. Exit 0: the checks held; 1: one failed; 2: bad arguments; 77 (skipped): node,
# /usr/bin/chromium or this folder's node_modules (playwright-core) are missing.
# Usage: run_dashboard_check.sh <url, e.g. http://127.0.0.1:8765/> <screenshot.png> <seconds>
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ $# -ne 3 ]; then
  echo "usage: run_dashboard_check.sh <url> <screenshot.png> <seconds>" >&2
  exit 2
fi
if ! command -v node > /dev/null; then
  echo "SKIP: node is not installed"
  exit 77
fi
if [ ! -x /usr/bin/chromium ]; then
  echo "SKIP: /usr/bin/chromium is missing (Debian package chromium; scripts/setup.sh installs it)"
  exit 77
fi
if [ ! -d "$here/node_modules/playwright-core" ]; then
  echo "SKIP: $here/node_modules is missing (run scripts/setup.sh, or npm ci --prefix tests/live/dashboard)"
  exit 77
fi
exec node "$here/dashboard_check.mjs" "$@"
