#!/usr/bin/env bash
# Install (Debian packages), build out of tree, and run every test (unit, regression, CLI, plotting).
# Usage: bash scripts/run_tests.sh [ctest args, e.g. -L slow or -R genesis]
# Without arguments every test runs except those labelled heavy (multi-minute studies-sized checks, e.g.
# genesis_seeds_r015); bash scripts/run_tests.sh -L heavy runs those.
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$("$repo/scripts/setup.sh" | tail -n 1)
cd "$build"
if [ $# -eq 0 ]; then set -- -LE heavy; fi
# the tests run side by side, one per core (each rostest has its own roscore on a free port);
# CTEST_PARALLEL_LEVEL=1 runs them one after the other
export CTEST_PARALLEL_LEVEL=${CTEST_PARALLEL_LEVEL:-$(nproc)}
ctest --output-on-failure "$@"
