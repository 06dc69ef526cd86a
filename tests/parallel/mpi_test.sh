#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The MPI driver end to end: bitemesh-mpi under mpirun writes the same file, byte for byte, as
# bitemesh on one process, for 2 and 3 processes and 1 or 2 threads each; a bad input fails with
# the single-process exit code and its message printed once.
# usage: mpi_test.sh MPIEXEC BITEMESH BITEMESH_MPI WORKDIR
set -euo pipefail
mpiexec=$1 single=$2 multi=$3 work=$4
# CI runs as root; 3 processes on 2 cores oversubscribe.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
rm -rf "$work"
mkdir -p "$work"

same_mesh() {  # name processes threads bitemesh-arguments...
  local name=$1 n=$2 t=$3
  shift 3
  "$single" mesh "$@" --threads 1 -o "$work/$name.single.msh" -q
  "$mpiexec" -n "$n" "$multi" mesh "$@" --threads "$t" -o "$work/$name.mpi.msh" --report "$work/$name.json" -q
  cmp "$work/$name.single.msh" "$work/$name.mpi.msh"
  grep -q "\"processes\": $n" "$work/$name.json" || { echo "$name: the report does not say $n processes"; exit 1; }
  echo "$name: $n processes x $t threads: same mesh"
}
same_mesh square 2 1 square --size 0.003 --parts 5
same_mesh naca 3 1 naca0012 --metric wall --parts 6
same_mesh annulus 2 2 annulus --metric aniso --parts 4

# A bad metric: exit code 2, as bitemesh, and the message once (from rank 0 only).
set +e
"$mpiexec" -n 2 "$multi" mesh square --size -1 -q 2> "$work/bad.err"
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "bad metric: exit code $rc, not 2"; cat "$work/bad.err"; exit 1; }
count=$(grep -c "sizes must be finite and positive" "$work/bad.err" || true)
[ "$count" -eq 1 ] || { echo "bad metric: the message was printed $count times"; cat "$work/bad.err"; exit 1; }
echo "bad metric: exit code 2, one message"
