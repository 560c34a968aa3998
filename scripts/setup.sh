#!/usr/bin/env bash
# One command on a fresh Debian 12 machine: install dependencies, build (Release), install dfcont
# under /usr/local (on PATH), run the default case.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/deps.sh
ensure_deps
configure_and_build
# Installs dfcont (binary, library, headers, CMake package) under /usr/local, so it is on PATH.
sudo=""
[ "$(id -u)" -ne 0 ] && sudo="sudo"
$sudo cmake --install build > /dev/null
echo "dfcont: installed $(command -v dfcont) ($(dfcont --version))"
out=out/hunting/wheelset_deadband
rm -rf "$out"  # set-up reruns start clean
dfcont hunting cases/wheelset_deadband.ini
echo "dfcont: default case done; results in $out/branch.csv and $out/summary.json, plot in $out/locus.svg"
