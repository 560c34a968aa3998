#!/usr/bin/env bash
# ASan + UBSan and libFuzzer (clang, build-san): the tests labelled "fast" under the sanitizers
# (tests/CMakeLists.txt labels the minutes-long ones "slow" and the uninstrumented-only ones
# "release"; both run in the Release suite), then fuzzing of every input language from the
# shipped inputs. Any sanitizer report or fuzzer finding fails.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build-san/CMakeCache.txt ]; then
  CXX=clang++-14 cmake -S . -B build-san -DCMAKE_BUILD_TYPE=None "-DCMAKE_CXX_FLAGS=-O1 -gline-tables-only" -DDFCONT_FUZZ=ON
fi
cmake --build build-san -j"$(nproc)" --target dfcont_tests dfcont_cli dfcont_fuzz_case dfcont_fuzz_study dfcont_fuzz_table dfcont_fuzz_argv
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1
ctest --test-dir build-san --output-on-failure -j"$(nproc)" -L fast  # tests/CMakeLists.txt labels the rest slow or release
# Every input language, each from seeds of the shipped inputs: case files (the built-in models
# and matrices), the vehicle language (bodies, connections, expressions), study files, point
# tables and profiles, the argument vector. A finding is kept as build-san/fuzz-finding-*.
runs=${DFCONT_FUZZ_RUNS:-20000} runs_other=${DFCONT_FUZZ_RUNS_OTHER:-10000}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# The keys and section names of some inputs, as a libFuzzer dictionary.
dict_of() { grep -ohE '^\[[^]]+\]|^[A-Za-z_][A-Za-z0-9_.]* *=' "$@" | sed 's/ *=$/ =/' | sort -u | sed 's/.*/"&"/'; }
fuzz() {  # NAME TARGET RUNS DICT SEED...
  local name=$1 target=$2 n=$3 dict=$4
  shift 4
  mkdir -p "$work/$name"
  cp "$@" "$work/$name/"
  (cd "$work/$name" && "$OLDPWD/build-san/$target" -runs="$n" -max_len=20000 -seed=1 ${dict:+-dict="$dict"} \
    -artifact_prefix="$OLDPWD/build-san/fuzz-finding-$name-" . 2>&1 | tail -n 2)
  echo "sanitize: $n fuzzer executions of the $name language, no finding"
}
vehicle=(cases/freight_car_light.ini cases/freight_car_loaded.ini cases/freight_car_light_friction.ini
         cases/vehicle_wheelset.ini cases/rock_and_roll.ini cases/rock_and_roll_halfcar.ini)
dict_of "${vehicle[@]}" > "$work/vehicle.dict"
sed -e 's|^base = .*|base = wheelset_deadband.ini|' -e '/^lookup/d' -e '/kpsi/d' tests/data/study/study_small.ini > "$work/study_small.ini"
dict_of cases/study_chapter5.ini "$work/study_small.ini" > "$work/study.dict"
fuzz case dfcont_fuzz_case "$runs" "$PWD/tests/fuzz/case.dict" tests/fuzz/corpus/*
fuzz vehicle dfcont_fuzz_case "$runs_other" "$work/vehicle.dict" "${vehicle[@]}"
fuzz study dfcont_fuzz_study "$runs_other" "$work/study.dict" cases/study_chapter5.ini "$work/study_small.ini"
fuzz table dfcont_fuzz_table "$runs_other" "" cases/data/*.csv cases/data/profiles/*.csv
fuzz argv dfcont_fuzz_argv "$runs_other" "" tests/fuzz/argv/*
