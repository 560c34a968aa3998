#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: install dependencies, build (Release), run the default case.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh
ensure_deps
configure_and_build
out=out/default
./build/dfcont df deadband --set K=1e6 --set delta=0.03 --omega 13.5 --out "$out"
echo "dfcont: default case done; results in $out/df.csv, plot in $out/df.svg"
