#!/usr/bin/env bash
# Mutation test of the CLI: N seeded mutations of the shipped cases (a value replaced by a hostile
# one, a line deleted, doubled or garbled), each run by its analysis with a time limit. Fails on
# any signal or time-out; a clear error (exit 2) or "nothing found" (exit 1) is a pass.
# usage: scripts/mutate_cli.sh DFCONT_BINARY [RUNS] [SEED]
set -uo pipefail
bin=${1:?usage: mutate_cli.sh DFCONT_BINARY [RUNS] [SEED]}
runs=${2:-200}
seed=${3:-1}
cd "$(dirname "$0")/.."
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/cases"
cp -r cases/data cases/*.ini "$work/cases/"  # the others too: a case may name another (geometry)
cases=(cases/*.ini)
values=("0" "-1" "1e300" "-1e-300" "nan" "inf" "" "abc" "1,,2" "1e-12" "999999999" "0.5" "-0" "1e9" "2,2,2,2")
fail=0
declare -A rcs
for ((i = 0; i < runs; i++)); do
  RANDOM=$((seed * 100003 + i))
  src=${cases[RANDOM % ${#cases[@]}]}
  name=$(basename "$src")
  lines=$(wc -l < "$src")
  line=$((RANDOM % lines + 1))
  kind=$((RANDOM % 5))
  value=${values[RANDOM % ${#values[@]}]}
  case $kind in
    0|1) awk -v n="$line" -v v="$value" 'NR==n && /=/ { sub(/=.*/, "= " v) } { print }' "$src" ;;
    2) awk -v n="$line" 'NR!=n { print }' "$src" ;;
    3) awk -v n="$line" '{ print } NR==n { print }' "$src" ;;
    4) awk -v n="$line" -v v="$value" 'NR==n { print v "=" v; next } { print }' "$src" ;;
  esac > "$work/cases/$name"
  if grep -q '^\[study\]' "$work/cases/$name"; then cmd=study  # three of its points (below)
  elif grep -q '^\[wheel\]' "$work/cases/$name"; then cmd=geometry
  elif grep -q '^\[hunting\]' "$work/cases/$name"; then cmd=hunting
  elif grep -q '^\[forced\]' "$work/cases/$name"; then cmd=forced
  elif grep -q '^\[random\]' "$work/cases/$name"; then cmd=random
  else cmd=hunting; fi
  rm -rf "$work/out"  # a fresh directory: dfcont refuses one another command line wrote
  extra=()
  [ "$cmd" = study ] && extra=(--set grid.profile=new --set grid.gauge=56.5)
  timeout 60 "$bin" "$cmd" "$work/cases/$name" "${extra[@]}" --quiet --out "$work/out" > /dev/null 2> "$work/err"
  rc=$?
  rcs[$rc]=$(( ${rcs[$rc]:-0} + 1 ))
  if [ $rc -ge 124 ]; then
    fail=$((fail + 1))
    echo "mutate_cli: run $i ($cmd $name, line $line, kind $kind, value '$value'): exit $rc" \
      "$([ $rc -eq 124 ] && echo '(time-out)' || echo '(signal)')"
    tail -n 3 "$work/err"
  fi
  cp "$src" "$work/cases/$name"  # unmutated again for the cases that name it
done
summary=""
for k in "${!rcs[@]}"; do summary+=" exit $k: ${rcs[$k]};"; done
echo "mutate_cli: $runs runs (seed $seed);$summary"
echo "mutate_cli: $((runs - fail)) passed, $fail failed"
[ $fail -eq 0 ]
