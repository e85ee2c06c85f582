#!/usr/bin/env bash
# Writes the sample MCAP file with each compression and validates it with @mcap/core.
# Usage: tests/live/mcap/run_reference_reader.sh SAMPLE_WRITER WORK_DIR [COMPRESSION...]
# Exit 77 (skipped) only if node/npm or the installed node_modules are missing.
set -uo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
writer="${1:?usage: run_reference_reader.sh SAMPLE_WRITER WORK_DIR [COMPRESSION...]}"
work_dir="${2:?usage: run_reference_reader.sh SAMPLE_WRITER WORK_DIR [COMPRESSION...]}"
shift 2
compressions=("$@")
if [ ${#compressions[@]} -eq 0 ]; then compressions=(none zstd lz4); fi

if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  echo "SKIP: node and npm are needed for the @mcap/core check (apt-get install nodejs npm, then scripts/setup.sh)"
  exit 77
fi
for package in @mcap/core @mcap/nodejs @mcap/support @foxglove/crc; do
  if [ ! -f "$here/node_modules/$package/package.json" ]; then
    echo "SKIP: $package is not installed in tests/live/mcap (run: npm ci --prefix tests/live/mcap, or scripts/setup.sh)"
    exit 77
  fi
done

mkdir -p "$work_dir"
status=0
for compression in "${compressions[@]}"; do
  file="$work_dir/sample_$compression.mcap"
  expectation="$work_dir/sample_$compression.json"
  if ! "$writer" "$file" "$expectation" "$compression"; then
    echo "FAIL: exo-mcap-sample-writer could not write the $compression sample"
    status=1
    continue
  fi
  if ! node "$here/validate.mjs" "$file" "$expectation"; then
    echo "FAIL: @mcap/core disagrees with the $compression sample ($file)"
    status=1
  fi
done
exit $status
