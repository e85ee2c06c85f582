#!/usr/bin/env bash
# CTest live.dashboard_fixture: the dashboard in headless Debian chromium against
# exo-dashboard-fixture (dashboard_test.mjs). Exit 77 (skipped) only when node, /usr/bin/chromium,
# this folder's node_modules (playwright-core) or the staged dashboard (monitor/dashboard's
# node_modules: uPlot) are missing; scripts/setup.sh installs all of them.
# Usage: run_fixture_test.sh <exo-dashboard-fixture> <staged dashboard folder> <output folder>
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
fixture="${1:?usage: run_fixture_test.sh <exo-dashboard-fixture> <staged dashboard folder> <output folder>}"
static_root="${2:?usage: run_fixture_test.sh <exo-dashboard-fixture> <staged dashboard folder> <output folder>}"
output_dir="${3:?usage: run_fixture_test.sh <exo-dashboard-fixture> <staged dashboard folder> <output folder>}"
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
if [ ! -f "$static_root/uPlot.iife.min.js" ]; then
  echo "SKIP: the dashboard in $static_root was staged without uPlot (run scripts/setup.sh, or npm ci --prefix monitor/dashboard, then build)"
  exit 77
fi
exec node "$here/dashboard_test.mjs" "$fixture" "$static_root" "$output_dir"
