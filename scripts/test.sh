#!/usr/bin/env bash
# The whole test suite: builds if needed (Release), runs ctest, the CLI mutation test, then the
# fast tests under ASan + UBSan and the case-loader fuzzer (a clang build in build-san).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh
ensure_deps
configure_and_build
ctest --test-dir build --output-on-failure -j"$(nproc)"
bash scripts/mutate_cli.sh build/dfcont 200 1
bash scripts/sanitize.sh
