#!/bin/sh
# mpi_operator.sh MPIRUN KINSOLVE TMPDIR — `kinsolve operator --dim 3` in an MPI
# build runs the distributed operator: under mpirun -np 2 (both splits) the
# --json records "ranks": 2 and "operator": "distributed", and M2, M4 equal
# those of one rank to 1e-12 relative (only the summation order differs;
# test_collision_mpi.c compares with the serial operator itself).
set -u
MPIRUN=$1; KS=$2; T=$3
rm -rf "$T"; mkdir -p "$T" && cd "$T" || exit 1
fail() { echo "mpi_operator: FAIL: $*" >&2; exit 1; }
ARGS="operator --dim 3 --grid 16 --alpha 0.8 --delta-star 0.3 --init bigauss:1.4,1.0,0.6 --estimate --repeat 1 --json"
num() { sed -n "s/^ *\"$1\":\([^,]*\),*$/\1/p" "$2"; }
"$KS" $ARGS > one.json 2> one.err || fail "one rank: $(cat one.err)"
for split in slabs items; do
  "$MPIRUN" --allow-run-as-root --oversubscribe -np 2 "$KS" $ARGS --mpi-split $split > two.json 2> two.err ||
    fail "mpirun -np 2 --mpi-split $split: $(cat two.err)"
  grep -q '"ranks":2,' two.json || fail "$split: ranks not recorded"
  grep -q '"operator":"distributed"' two.json || fail "$split: not the distributed operator"
  grep -q "\"mpi_split\":\"$split\"" two.json || fail "$split: split not recorded"
  for m in M2 M4; do
    a=$(num $m one.json); b=$(num $m two.json)
    awk -v a="$a" -v b="$b" 'BEGIN { d = a - b; if (d < 0) d = -d; s = a < 0 ? -a : a; exit !(a != "" && d <= 1e-12 * s) }' ||
      fail "$split: $m one rank $a, two ranks $b"
  done
done
echo "mpi_operator: ok"
