#!/usr/bin/env bash
# ASan + UBSan and libFuzzer (clang, build-san): the fast part of the test suite under the
# sanitizers (the Monte Carlo, sweep and ramp tests are left out: minutes there, and they run in
# the Release suite, as do the wheelsets' harmonic-balance convergence to H = 15 and 23, 5 min
# there (the Duffing, half-car and forced-wheelset ones stay), and the 231-locus grid behind the optimiser's check; the install test builds an uninstrumented consumer and the plot test runs every shipped case, Release only), then a fixed number of fuzzer executions of the case loader from the
# shipped cases with a dictionary of their keys. Any sanitizer report or fuzzer finding fails.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build-san/CMakeCache.txt ]; then
  CXX=clang++-14 cmake -S . -B build-san -DCMAKE_BUILD_TYPE=None "-DCMAKE_CXX_FLAGS=-O1 -gline-tables-only" -DDFCONT_FUZZ=ON
fi
cmake --build build-san -j"$(nproc)" --target dfcont_tests dfcont_cli dfcont_fuzz_case
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
ctest --test-dir build-san --output-on-failure -j"$(nproc)" \
  -E 'MonteCarlo|^Validation\.|Random\.LyapunovAndFrequencyDomain|Random\.ContinuationInSpeed|Readme\.FreightCarRandom|Random\.AStartWithTheFrictionStuck|Random\.StuckFrictionBreaksAway|Golden\.RandomSigmas|Design\.OptimumIsTheBestPointOfAFineGrid|^Install\.|Plots\.AreFitForAReport|Schemas\.EveryKind|HarmonicBalance\.Section422Wheelset|HarmonicBalance\.WheelsetCriticalSpeed'
runs=${DFCONT_FUZZ_RUNS:-20000}
corpus=$(mktemp -d)
trap 'rm -rf "$corpus"' EXIT
cp tests/fuzz/corpus/* "$corpus/"
(cd "$corpus" && "$OLDPWD/build-san/dfcont_fuzz_case" -runs="$runs" -max_len=20000 -seed=1 \
  -dict="$OLDPWD/tests/fuzz/case.dict" -artifact_prefix="$OLDPWD/build-san/fuzz-finding-" "$corpus" 2>&1 | tail -n 3)
echo "sanitize: $runs fuzzer executions of the case loader, no finding"
