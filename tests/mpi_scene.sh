#!/bin/sh
# mpi_scene.sh MPIRUN KINSOLVE TMPDIR — `kinsolve scene` under mpirun -np 2
# against one rank: the DSMC ensembles of both states are shared by the
# ranks, rank 0 writes, so every file is byte-identical and the --json
# summary differs only in the timings and "ranks": 2.
set -u
MPIRUN=$1; KS=$2; T=$3
fail() { echo "mpi_scene: FAIL: $*" >&2; exit 1; }
rm -rf "$T"; mkdir -p "$T/np1" "$T/np2"
ARGS="scene fig2 --set modules=dsmc,sonine --set dsmc.runs=30 --set dsmc.particles=200 --set tmax=1 --set nout=6 --set figure=none --threads 1 --json --quiet --out out"
(cd "$T/np1" && "$KS" $ARGS > run.json 2> err) || fail "one rank"
(cd "$T/np2" && "$MPIRUN" --allow-run-as-root --oversubscribe -np 2 "$KS" $ARGS > run.json 2> err) || fail "mpirun -np 2"
n=0
for f in "$T"/np1/out/*; do
  cmp "$f" "$T/np2/out/$(basename "$f")" || fail "$(basename "$f") differs"
  n=$((n + 1))
done
test $n -eq 5 || fail "expected 5 files, found $n"
test "$(ls "$T/np2/out" | wc -l)" -eq 5 || fail "2 ranks wrote other files"
grep -Ev '"(wall_s|wall_dsmc_s|wall_solver_s|ranks)"' "$T/np1/run.json" > "$T/a"
grep -Ev '"(wall_s|wall_dsmc_s|wall_solver_s|ranks)"' "$T/np2/run.json" > "$T/b"
cmp "$T/a" "$T/b" || fail "--json differs"
grep -q '"ranks":2,' "$T/np2/run.json" || fail "--json lacks ranks"
test "$(grep -c 'state 1/2' "$T/np2/err")" -eq 1 || fail "the log is not printed once"
echo "mpi_scene: ok"
