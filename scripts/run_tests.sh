#!/usr/bin/env bash
# Install (Debian packages), build out of tree, and run every test (unit, regression, CLI, plotting).
# Usage: bash scripts/run_tests.sh [extra ctest args, e.g. -L slow or -LE slow]
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$("$repo/scripts/setup.sh" | tail -n 1)
cd "$build"
ctest --output-on-failure "$@"
