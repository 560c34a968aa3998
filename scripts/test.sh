#!/usr/bin/env bash
# Builds if needed and runs the whole test suite through ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh
ensure_deps
configure_and_build
ctest --test-dir build --output-on-failure -j"$(nproc)"
