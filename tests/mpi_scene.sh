#!/bin/sh
# mpi_scene.sh MPIRUN KINSOLVE TMPDIR — `kinsolve scene` (2 states) under
# mpirun against one rank:
#  -np 2: the states are dealt to the ranks; rank 0 writes the files of
#         both (the other rank's are sent to it), including the solver
#         files and compare.tsv;
#  -np 3: fewer states than ranks: every rank runs both states and the
#         ranks share each DSMC ensemble.
# Every file is byte-identical to one rank's; --json differs only in the
# timings and "ranks"; each log line appears once.
set -u
MPIRUN=$1; KS=$2; T=$3
fail() { echo "mpi_scene: FAIL: $*" >&2; exit 1; }
rm -rf "$T"; mkdir -p "$T"
ARGS="scene fig2 --set modules=dsmc,sonine,solver --set solver.grid=16 --set dsmc.runs=30 --set dsmc.particles=200 --set tmax=1 --set nout=6 --set figure=none --threads 1 --json --quiet --out out"
mkdir "$T/np1"
(cd "$T/np1" && "$KS" $ARGS > run.json 2> err) || fail "one rank"
strip() { grep -Ev '"(wall_s|wall_dsmc_s|wall_solver_s|ranks)"' "$1"; }
for k in 2 3; do
  mkdir "$T/np$k"
  (cd "$T/np$k" && "$MPIRUN" --allow-run-as-root --oversubscribe -np $k "$KS" $ARGS > run.json 2> err) ||
    fail "mpirun -np $k"
  n=0
  for f in "$T"/np1/out/*; do
    cmp "$f" "$T/np$k/out/$(basename "$f")" || fail "np $k: $(basename "$f") differs"
    n=$((n + 1))
  done
  test $n -eq 8 || fail "expected 8 files, found $n"
  test "$(ls "$T/np$k/out" | wc -l)" -eq 8 || fail "np $k: other files"
  strip "$T/np1/run.json" > "$T/a"; strip "$T/np$k/run.json" > "$T/b"
  cmp "$T/a" "$T/b" || fail "np $k: --json differs"
  grep -q "\"ranks\":$k," "$T/np$k/run.json" || fail "np $k: --json lacks ranks"
  for s in 'state 1/2' 'state 2/2' 'compare:'; do
    c=$(grep -c "$s" "$T/np$k/err"); test "$c" -eq "$(grep -c "$s" "$T/np1/err")" || fail "np $k: '$s' logged $c times"
  done
done
echo "mpi_scene: ok"
