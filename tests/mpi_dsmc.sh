#!/bin/sh
# mpi_dsmc.sh MPIRUN KINSOLVE TMPDIR — `kinsolve dsmc` under mpirun -np K
# (K = 1, 2, 3) against the same binary run alone (one rank):
#  - dsmc.tsv, dsmc_hist.tsv: byte-identical except the one '#' line with
#    the wall time and the rank count (the trajectories own their Philox
#    streams and every rank sums them in trajectory order: no tolerance);
#  - --json: identical except the timing keys and "ranks", which must be K;
#  - failures on rank 0 alone (output folder not creatable; a file that
#    cannot be published after the run) end the job with status 1 and the
#    message, without a hang (CTest TIMEOUT), and leave no temp file.
set -u
MPIRUN=$1; KS=$2; T=$3
fail() { echo "mpi_dsmc: FAIL: $*" >&2; exit 1; }
run_mpi() { k=$1; shift; "$MPIRUN" --allow-run-as-root --oversubscribe -np "$k" "$KS" "$@"; }
rm -rf "$T"; mkdir -p "$T"
ARGS="dsmc --particles 250 --runs 41 --tmax 1 --nout 6 --seed 7 --hist --hist-bins 15 --threads 1 --quiet --json --out out"
mkdir "$T/ref"
(cd "$T/ref" && "$KS" $ARGS > run.json) || fail "run alone"
strip_json() { grep -Ev '"(ranks|mpi_comm_seconds|mpi_wait_seconds|wall_seconds|collisions_per_second|cpu_seconds|collisions_per_cpu_second)"' "$1"; }
for k in 1 2 3; do
  mkdir "$T/np$k"
  (cd "$T/np$k" && run_mpi "$k" $ARGS > run.json) || fail "mpirun -np $k"
  for f in dsmc.tsv dsmc_hist.tsv; do
    test "$(grep -c 'wall .* s; MPI ranks' "$T/np$k/out/$f")" -eq 1 || fail "np $k $f: no timing/ranks line"
    grep -q "MPI ranks $k\$" "$T/np$k/out/$f" || fail "np $k $f: ranks not recorded"
    grep -v 'wall .* s; MPI ranks' "$T/ref/out/$f" > "$T/a" && grep -v 'wall .* s; MPI ranks' "$T/np$k/out/$f" > "$T/b"
    cmp "$T/a" "$T/b" || fail "np $k: $f differs from the one-rank run"
    test "$(grep -vc '^#' "$T/a")" -gt 6 || fail "$f has too few rows"
  done
  strip_json "$T/ref/run.json" > "$T/a"; strip_json "$T/np$k/run.json" > "$T/b"
  cmp "$T/a" "$T/b" || fail "np $k: --json differs"
  grep -q "\"ranks\":$k," "$T/np$k/run.json" || fail "np $k: --json lacks \"ranks\":$k"
  test "$(grep -c '"command"' "$T/np$k/run.json")" -eq 1 || fail "np $k: more than one rank printed --json"
done
# rank 0 alone cannot create the folder: status 1, its message
run_mpi 2 dsmc --particles 50 --runs 8 --tmax 0.1 --quiet --out /proc/kinsolve_no/x 2> "$T/err1"
rc=$?
test $rc -eq 1 || fail "uncreatable folder: status $rc, not 1"
grep -q "cannot create output folder" "$T/err1" || fail "uncreatable folder: message missing"
# rank 0 alone cannot publish dsmc.tsv (a folder of that name) after the run
mkdir -p "$T/late/dsmc.tsv"
run_mpi 2 dsmc --particles 50 --runs 8 --tmax 0.1 --quiet --out "$T/late" 2> "$T/err2"
rc=$?
test $rc -eq 1 || fail "unpublishable file: status $rc, not 1"
grep -q "cannot write .*dsmc.tsv" "$T/err2" || fail "unpublishable file: message missing"
test -z "$(ls "$T/late" | grep tmp)" || fail "temp file left behind"
echo "mpi_dsmc: ok (np 1, 2, 3 byte-identical; rank-0 failures end the job)"
