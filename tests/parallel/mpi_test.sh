#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The MPI driver end to end: bitemesh-mpi under mpirun writes the same file, byte for byte, as
# bitemesh on one process, for 2 and 3 processes and 1 or 2 threads each; with --partitioned the
# merged pieces are that file too, for 1 to 4 processes, and the report the one-process report; a
# bad input fails with the single-process exit code and its message printed once.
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

# Partitioned output: no process gathers the mesh; each writes its piece, rank 0 the manifest.
# Merged, the pieces are bitemesh's file byte for byte, for 1 to 4 processes; the manifest's
# interface tables agree with the pieces (check_parts.py); the report, made by reductions, is the
# one-process report to the bit (same_report.py), and so are the summary lines printed, but for
# the times and the run's spread.
python=$(command -v /usr/bin/python3 || command -v python3)
here=$(dirname "$0")
summary() { grep -vE '^  (time|parallel|total|pieces|wrote) |^             smoothing' "$1"; }
partitioned() {  # name bitemesh-arguments...
  local name=$1
  shift
  "$single" mesh "$@" --threads 1 -o "$work/$name.single.mesh" --report "$work/$name.single.json" > "$work/$name.single.txt"
  for n in 1 2 3 4; do
    local t=$((n == 2 ? 2 : 1))  # the pieces do not depend on the threads of each process either
    rm -f "$work/$name".p*
    "$mpiexec" -n "$n" "$multi" mesh "$@" --threads "$t" --partitioned -o "$work/$name.p.mesh" -o "$work/$name.p.vtu" \
      --report "$work/$name.p.json" > "$work/$name.p.txt"
    [ -f "$work/$name.p.parts.json" ] && [ -f "$work/$name.p.pvtu" ] || { echo "$name: no manifest or .pvtu for $n processes"; exit 1; }
    for ((r = 0; r < n; r++)); do [ -f "$work/$name.p.$r.mesh" ] || { echo "$name: no piece $r of $n"; exit 1; }; done
    "$single" merge "$work/$name.p.parts.json" -o "$work/$name.merged.mesh" -q
    cmp "$work/$name.single.mesh" "$work/$name.merged.mesh"
    "$python" "$here/check_parts.py" "$work/$name.p.parts.json" > /dev/null
    "$python" "$here/same_report.py" "$work/$name.single.json" "$work/$name.p.json" > /dev/null
    diff <(summary "$work/$name.single.txt") <(summary "$work/$name.p.txt") ||
      { echo "$name: $n processes: the summary printed differs"; exit 1; }
    echo "$name: $n processes x $t threads, partitioned: the merged pieces are the single-process mesh, the report its report"
  done
}
partitioned square-part square --size 0.003 --parts 5
partitioned annulus-part annulus --metric wall --parts 4
partitioned naca-part naca0012 --metric wall --parts 6
# 6 subregions on 4 processes: a stitch's flip near where a seam meets the boundary gives the
# triangle on a boundary edge to the neighbour's piece (the edge stays with its subregion; this
# stopped one process with an InternalError, and left the other three waiting in a collective).
partitioned lshape-part lshape --metric rotated --parts 8
# Below the parallel threshold: rank 0's piece is the whole mesh, the others' are empty (and so
# are their .vtu, whose quality fields once had the whole mesh's values: a refused write).
partitioned small-part square --size 0.05

# The mmg2d form (a background .mesh whose triangles carry no reference, its .sol, a transfer):
# the merged pieces are the one-process mesh, and every piece's metric (.sol beside the .mesh) and
# transferred field at its vertices are the one-process values at the same ids.
good="$here/../data/good"
"$single" mesh "$good/grid20.mesh" -sol "$good/grid20.sol" --transfer "$good/grid20_u.sol=$work/g1_u.sol" --parts 3 \
  -out "$work/g1.mesh" -q
for n in 2 3; do
  rm -f "$work"/gp*
  "$mpiexec" -n "$n" "$multi" mesh "$good/grid20.mesh" -sol "$good/grid20.sol" --transfer "$good/grid20_u.sol=$work/gp_u.sol" \
    --parts 3 --partitioned -out "$work/gp.mesh" -q
  "$single" merge "$work/gp.parts.json" -o "$work/gm.mesh" -q
  cmp "$work/g1.mesh" "$work/gm.mesh"
  "$python" "$here/check_piece_sols.py" "$work/gp.parts.json" "$work/g1.sol" "$work/gp" > /dev/null
  "$python" "$here/check_piece_sols.py" "$work/gp.parts.json" "$work/g1_u.sol" "$work/gp_u" > /dev/null
  echo "mmg2d form: $n processes, partitioned: the same mesh, metric and transferred field"
done

# Region tags (triangle references, flooded from each region's seed across the whole mesh, which
# no piece holds): grid20_regions.mesh is grid20.mesh with references 1 left of x = 0.5, 2 below
# y = 0.5 and 3 above on the right. The merged pieces, references included, are the one-process
# mesh for 2 to 4 processes, and some piece holds triangles of two regions.
"$single" mesh "$good/grid20_regions.mesh" -sol "$good/grid20.sol" --parts 4 -out "$work/reg1.mesh" --report "$work/reg1.json" -q
for n in 2 3 4; do
  rm -f "$work"/regp*
  "$mpiexec" -n "$n" "$multi" mesh "$good/grid20_regions.mesh" -sol "$good/grid20.sol" --parts 4 --partitioned \
    -out "$work/regp.mesh" --report "$work/regp.json" -q
  "$single" merge "$work/regp.parts.json" -o "$work/regm.mesh" -q
  cmp "$work/reg1.mesh" "$work/regm.mesh"
  "$python" "$here/same_report.py" "$work/reg1.json" "$work/regp.json" > /dev/null
  mixed=$(for ((r = 0; r < n; r++)); do
    awk '/^Triangles/ { f = 1; getline; next } /^[A-Z]/ { f = 0 } f && NF == 4 { print $4 }' "$work/regp.$r.mesh" | sort -u | wc -l
  done | awk '$1 > 1' | wc -l)
  [ "$mixed" -ge 1 ] || { echo "regions: no piece of $n holds two regions"; exit 1; }
  echo "regions: $n processes, partitioned: the same mesh and references"
done
set +e
"$single" mesh square --partitioned -o "$work/r.mesh" -q 2> "$work/part1.err"
rc=$?
set -e
[ "$rc" -eq 2 ] && grep -q "bitemesh-mpi" "$work/part1.err" || { echo "bitemesh --partitioned: not refused"; exit 1; }

# A bad metric: exit code 2, as bitemesh, and the message once (from rank 0 only).
set +e
"$mpiexec" -n 2 "$multi" mesh square --size -1 -q 2> "$work/bad.err"
rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "bad metric: exit code $rc, not 2"; cat "$work/bad.err"; exit 1; }
count=$(grep -c "sizes must be finite and positive" "$work/bad.err" || true)
[ "$count" -eq 1 ] || { echo "bad metric: the message was printed $count times"; cat "$work/bad.err"; exit 1; }
echo "bad metric: exit code 2, one message"
set +e
"$mpiexec" -n 3 "$multi" mesh square --size -1 --partitioned -o "$work/bad.mesh" -q 2> "$work/bad-part.err"
rc=$?
set -e
count=$(grep -c "sizes must be finite and positive" "$work/bad-part.err" || true)
[ "$rc" -eq 2 ] && [ "$count" -eq 1 ] || { echo "bad metric, partitioned: exit code $rc, $count messages"; cat "$work/bad-part.err"; exit 1; }
echo "bad metric, partitioned: exit code 2, one message"
