#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: install dependencies, build (Release), run the default case.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh
ensure_deps
configure_and_build
out=out/hunting/wheelset_deadband
rm -rf "$out"  # set-up reruns start clean
./build/dfcont hunting cases/wheelset_deadband.ini
echo "dfcont: default case done; results in $out/branch.csv and $out/summary.json, plot in $out/locus.svg"
