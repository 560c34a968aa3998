#!/usr/bin/env bash
# Installs this build to a temporary prefix, builds examples/consumer against it with
# find_package(dfcont 0.2), runs it on the Table 2-1 case and compares with the CLI's answer.
set -euo pipefail
build="$1" src="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > /dev/null
cmake -S "$src/examples/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$tmp/consumer" > /dev/null
got="$("$tmp/consumer/critical_speed" "$src/cases/wheelset_deadband.ini")"
"$tmp/prefix/bin/dfcont" hunting "$src/cases/wheelset_deadband.ini" --quiet --out "$tmp/cli" > /dev/null
want="$(python3 -c "import json,sys; print('%.10g' % json.load(open(sys.argv[1]))['results']['nonlinear_critical_speed']['value'])" "$tmp/cli/summary.json")"
echo "consumer: $got, installed CLI: $want"
[ "$got" = "$want" ]
# The installed Python package (when the build has one) gives the same answer from its site directory.
if [ "${3:-0}" = "1" ]; then
  site="$(ls -d "$tmp"/prefix/lib/python3*/dist-packages)"
  py="$(cd "$tmp" && PYTHONPATH="$site" /usr/bin/python3 -c "import dfcont,sys; print('%.10g' % dfcont.Case(sys.argv[1]).hunting().results['nonlinear_critical_speed'])" "$src/cases/wheelset_deadband.ini")"
  echo "installed Python module: $py"
  [ "$py" = "$want" ]
fi
