#!/bin/sh
# mpi_solve.sh MPIRUN KINSOLVE TMPDIR [GRID] — `kinsolve solve --dim 3` under
# mpirun -np 2 runs the distributed solver (ks_par_solve) and writes the files
# of the serial run (same binary, no mpirun: the serial solver):
#  1. Output at physical times (root finding, --tmax 0.3 --nout 3) from
#     bigauss:1.4,1.0,0.6 at T0 = 3 (heating): the same columns; t equal to
#     1e-14 (both stop at the root t = t_k and set t = t_k); T relative and
#     a2 absolute within 10 rtol = 1e-6, s relative within 1e-6.  Reason: the
#     same ODE integrated to rtol = 1e-7 by two CVODE runs whose steps differ
#     (simpler preconditioner in the distributed one), each within a few rtol
#     of the exact solution (test_solver_mpi.c measured 3e-8..6e-7).  The
#     header records ranks=2, --json "ranks": 2; mass_err within 1e-10 of 0
#     (the projection keeps it at round-off).
#  2. Rows every --ds in s to --smax (the s_max stop): s equal, t, T, a2 as above; the
#     final snapshot's phi within 1e-6 max|phi| of the serial one.
#  3. Unsupported options (--method adams, --hcs) and a bad value exit
#     2 on every rank without hanging (timeout 60 s), rank 0's message once.
#  4. rank 0 cannot create --out (a file is in the way): exit 1, the message,
#     no hang.
set -u
MPIRUN=$1; KS=$2; T=$3; N=${4:-32}
rm -rf "$T"; mkdir -p "$T" && cd "$T" || exit 1
fail() { echo "mpi_solve: FAIL: $*" >&2; exit 1; }
MPI="$MPIRUN --allow-run-as-root --oversubscribe -np 2"
BASE="solve --dim 3 --grid $N --T0 3 --init bigauss:1.4,1.0,0.6 --no-plot --quiet"

# compare two run TSVs column by column (awk; rows in the same order)
cmp_runs() { # ser mpi label exact-column (1 = t, 2 = s)
  awk -v lab="$3" -v x="$4" '
    FNR == 1 { f++ }
    /^#/ { next }
    $1 == "t" { if (f == 1) h1 = $0; else h2 = $0; next }
    f == 1 { n1++; for (j = 1; j <= NF; j++) a[n1, j] = $j; next }
    { n2++; for (j = 1; j <= NF; j++) b[n2, j] = $j }
    function rel(x, y) { d = x - y; if (d < 0) d = -d; s = y < 0 ? -y : y; return s > 0 ? d / s : d }
    function ab(x, y) { d = x - y; return d < 0 ? -d : d }
    END {
      if (h1 != h2) { print lab ": columns differ: " h1 " | " h2; exit 1 }
      if (n1 != n2 || n1 < 3) { print lab ": rows " n1 " serial, " n2 " distributed"; exit 1 }
      bad = 0
      for (i = 1; i <= n1; i++) {
        # the output variable (t with --tmax, s with --ds) is set exactly; the other is integrated
        if (rel(b[i, x], a[i, x]) > 1e-14 && ab(b[i, x], a[i, x]) > 1e-14) { print lab ": row " i " col " x ": " a[i, x] " vs " b[i, x]; bad = 1 }
        if (rel(b[i, 3 - x], a[i, 3 - x]) > 1e-6) { print lab ": row " i " col " 3 - x ": " a[i, 3 - x] " vs " b[i, 3 - x]; bad = 1 }
        if (rel(b[i, 3], a[i, 3]) > 1e-6) { print lab ": row " i " T " a[i, 3] " vs " b[i, 3]; bad = 1 }
        if (ab(b[i, 5], a[i, 5]) > 1e-6) { print lab ": row " i " a2 " a[i, 5] " vs " b[i, 5]; bad = 1 }
        if (ab(b[i, 8], 0) > 1e-10) { print lab ": row " i " mass_err " b[i, 8]; bad = 1 }
        printf "%s: t %.6g s %.6g  T rel diff %.2e  a2 diff %.2e  %s rel diff %.2e\n", lab, a[i, 1], a[i, 2], rel(b[i, 3], a[i, 3]), ab(b[i, 5], a[i, 5]), x == 1 ? "s" : "t", rel(b[i, 3 - x], a[i, 3 - x])
      }
      exit bad
    }' "$1" "$2"
}

# 1. physical output times
"$KS" $BASE --threads 1 --tmax 0.3 --nout 3 --out ser_t > ser_t.json 2> ser_t.err || fail "serial: $(cat ser_t.err)"
$MPI "$KS" $BASE --tmax 0.3 --nout 3 --out mpi_t --json > mpi_t.json 2> mpi_t.err || fail "mpirun -np 2: $(cat mpi_t.err)"
grep -q '"ranks":2,' mpi_t.json || fail "--json: ranks not recorded"
grep -q 'ranks=2 ' mpi_t/run_0.tsv || fail "run_0.tsv header: ranks not recorded"
[ "$(grep -c '"T0":3' mpi_t.json)" = 1 ] || fail "--json printed more than once"
for f in run_0.tsv sonine_0.tsv snapshot_0_final.tsv radial_0_final.tsv; do
  [ -s mpi_t/$f ] || fail "mpi_t/$f missing"
done
cmp_runs ser_t/run_0.tsv mpi_t/run_0.tsv "tmax" 1 || fail "physical times: serial and distributed differ"

# 2. rows in s to s_max, and the final snapshot
"$KS" $BASE --threads 1 --ds 0.25 --smax 0.75 --out ser_s 2> ser_s.err || fail "serial: $(cat ser_s.err)"
$MPI "$KS" $BASE --ds 0.25 --smax 0.75 --out mpi_s 2> mpi_s.err || fail "mpirun -np 2: $(cat mpi_s.err)"
cmp_runs ser_s/run_0.tsv mpi_s/run_0.tsv "smax" 2 || fail "rows in s: serial and distributed differ"
grep -q 'stopped: s_max' mpi_s/run_0.tsv || fail "distributed run_0.tsv: no s_max stop"
awk 'FNR == 1 { f++ } /^#/ || $1 == "c_x" { next }
     f == 1 { a[FNR] = $4; m = ($4 > m ? $4 : m); next }
     { d = $4 - a[FNR]; if (d < 0) d = -d; if (d > dm) dm = d; n++ }
     END { printf "final snapshot: %d points, max|phi_mpi - phi_ser| / max phi = %.2e\n", n, dm / m; exit !(n > 0 && dm <= 1e-6 * m) }' \
  ser_s/snapshot_0_final.tsv mpi_s/snapshot_0_final.tsv || fail "final snapshots differ"

# 3. refused options: exit 2 on every rank, no hang, one message
for opt in "--method adams" "--hcs" "--rtol 1"; do
  timeout 60 $MPI "$KS" $BASE $opt --out bad > bad.out 2> bad.err; rc=$?
  [ $rc = 2 ] || fail "$opt: status $rc (expected 2): $(cat bad.err)"
  [ "$(grep -c 'kinsolve: error' bad.err)" -ge 1 ] || fail "$opt: no message"
done
[ "$(timeout 60 $MPI "$KS" $BASE --method adams --out bad 2>&1 | grep -c 'kinsolve: error')" = 1 ] ||
  fail "--method adams: the refusal is not printed once (rank 0)"
[ ! -e bad ] || fail "a refused run created its output folder"

# 4. rank 0 cannot create the output folder
: > afile
timeout 120 $MPI "$KS" $BASE --smax 0.1 --out afile/sub > f.out 2> f.err; rc=$?
[ $rc = 1 ] || fail "--out under a file: status $rc (expected 1): $(cat f.err)"
grep -q "cannot create" f.err || fail "--out under a file: no message: $(cat f.err)"
echo "mpi_solve: ok"
