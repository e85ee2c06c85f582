#!/usr/bin/env bash
# CTest live.foxglove_reference_client (client.mjs against exo-live-server-fixture) and
# live.foxglove_channels_reference_client (channels_client.mjs against exo-live-channels-fixture). Exit 77 (skipped) only when node, npm or this folder's node_modules
# (scripts/setup.sh: npm ci --prefix tests/live/foxglove) are missing.
# Usage: run_client.sh <path to the fixture> [client script in this folder, default client.mjs]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
fixture="${1:?usage: run_client.sh <path to the fixture> [client script]}"
script="${2:-client.mjs}"
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  echo "SKIP: node or npm is not installed"
  exit 77
fi
missing=0
for package in @foxglove/ws-protocol @foxglove/rosmsg @foxglove/rosmsg2-serialization ws; do
  [ -d "$here/node_modules/$package" ] || missing=1
done
if [ "$missing" -ne 0 ]; then
  echo "SKIP: $here/node_modules is missing (run scripts/setup.sh, or npm ci --prefix tests/live/foxglove)"
  exit 77
fi
exec node "$here/$script" "$fixture"
