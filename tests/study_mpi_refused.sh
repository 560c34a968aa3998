#!/usr/bin/env bash
# Issue 42 item 3: an MPI study whose --out holds another command's results hung (rank 0 refused
# the directory and threw while rank 1 waited at a barrier). Now every rank stops: exit 2 within
# the timeout and the message printed once.
# usage: tests/study_mpi_refused.sh DFCONT_BINARY STUDY.ini CASE.ini
set -uo pipefail
bin=$1 study=$2 case=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # CI runs as root
"$bin" hunting "$case" --quiet --out "$work/out" >/dev/null || { echo "study_mpi_refused: the hunting run failed"; exit 1; }
timeout 120 mpirun -n 2 --oversubscribe "$bin" study "$study" --quiet --out "$work/out" >"$work/stdout" 2>"$work/stderr"
rc=$?
[ "$rc" = 124 ] && { echo "study_mpi_refused: mpirun hung (killed after 120 s)"; exit 1; }
n=$(grep -c "holds the results of" "$work/stderr")
if [ "$n" != 1 ]; then
  echo "study_mpi_refused: the refusal was printed $n times (rc $rc):"; cat "$work/stderr"; exit 1
fi
# mpirun reports the first nonzero exit status of its ranks.
[ "$rc" = 2 ] || { echo "study_mpi_refused: exit $rc, not 2"; cat "$work/stderr"; exit 1; }
echo "study_mpi_refused: refused on every rank, exit 2, one message"
