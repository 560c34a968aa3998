#!/usr/bin/env bash
# The same study on 2 threads and on 2 MPI ranks: study.csv equal but for the timings.
# usage: tests/study_mpi.sh DFCONT_BINARY STUDY.ini
set -euo pipefail
bin=$1 study=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI runs as root
"$bin" study "$study" --threads 2 --quiet --out "$work/threads" || true
mpirun -n 2 --oversubscribe "$bin" study "$study" --quiet --out "$work/mpi" || true
drop_seconds() {  # the table without its comment lines and its seconds column
  awk -F, '/^#/ { next } NR == 1 || !c { for (i = 1; i <= NF; i++) if ($i == "seconds") c = i } { $c = ""; print }' OFS=, "$1"
}
[ -s "$work/mpi/study.csv" ] || { echo "study_mpi: the MPI run wrote no study.csv"; exit 1; }
if ! diff <(drop_seconds "$work/threads/study.csv") <(drop_seconds "$work/mpi/study.csv"); then
  echo "study_mpi: the MPI table differs from the threaded one"; exit 1
fi
ranks=$(grep -c '"id"' "$work/mpi/study.json")
echo "study_mpi: $ranks points, threaded and MPI tables equal"
