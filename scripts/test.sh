#!/usr/bin/env bash
# The README's test command: install what is missing, build, run every test (unit + integration).
# Extra arguments go to ctest, e.g. scripts/test.sh -L unit
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
build_dir="${EXO_BUILD_DIR:-build/release}"
ctest --test-dir "$build_dir" --output-on-failure --timeout 600 "$@"
