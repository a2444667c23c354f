#!/bin/sh
# mpi_table.sh MPIRUN KINSOLVE TMPDIR — `kinsolve table` (DSMC rows) under
# mpirun -np 2 and 3 against one rank: the alpha rows are split over the
# ranks and gathered, so steady_table.tsv is byte-identical except its
# "# MPI ranks K" line, steady_table.md is identical and the --json rows
# differ only in "ranks"; the --curves files of every row, computed on
# other ranks, are written by rank 0, byte-identical.
set -u
MPIRUN=$1; KS=$2; T=$3
fail() { echo "mpi_table: FAIL: $*" >&2; exit 1; }
rm -rf "$T"; mkdir -p "$T/np1"
ARGS="table --alphas 0.5,0.7,0.9 --no-solver --particles 200 --runs 40 --batches 4 --threads 1 --quiet --curves --json --out out"
(cd "$T/np1" && "$KS" $ARGS > run.json 2> err) || fail "one rank"
for k in 2 3; do
  mkdir "$T/np$k"
  (cd "$T/np$k" && "$MPIRUN" --allow-run-as-root --oversubscribe -np $k "$KS" $ARGS > run.json 2> err) ||
    fail "mpirun -np $k"
  grep -q "^# MPI ranks $k\$" "$T/np$k/out/steady_table.tsv" || fail "np $k: ranks not recorded"
  grep -v '^# MPI ranks' "$T/np1/out/steady_table.tsv" > "$T/a"
  grep -v '^# MPI ranks' "$T/np$k/out/steady_table.tsv" > "$T/b"
  test "$(grep -vc '^#' "$T/a")" -eq 4 || fail "expected a header and 3 rows"
  cmp "$T/a" "$T/b" || fail "np $k: steady_table.tsv differs"
  cmp "$T/np1/out/steady_table.md" "$T/np$k/out/steady_table.md" || fail "np $k: steady_table.md differs"
  for a in 0.5 0.7 0.9; do
    cmp "$T/np1/out/relax_dsmc_$a.tsv" "$T/np$k/out/relax_dsmc_$a.tsv" || fail "np $k: relax_dsmc_$a.tsv differs"
  done
  test "$(ls "$T/np$k/out" | wc -l)" -eq 5 || fail "np $k: other files than the table and 3 curves"
  grep -v '"ranks"' "$T/np1/run.json" > "$T/a"; grep -v '"ranks"' "$T/np$k/run.json" > "$T/b"
  cmp "$T/a" "$T/b" || fail "np $k: --json differs"
  test "$(grep -c "\"ranks\":$k" "$T/np$k/run.json")" -eq 3 || fail "np $k: --json rows lack ranks"
done
echo "mpi_table: ok"
