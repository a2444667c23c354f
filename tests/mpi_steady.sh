#!/bin/sh
# mpi_steady.sh MPIRUN KINSOLVE TMPDIR [GRID] — `kinsolve steady --dim 3`
# under mpirun -np 2 (KINSOL on N_Vector_Parallel, ks_solver_mpi_steady)
# against the same binary without mpirun (the serial ks_steady_solve), same
# options (alpha 0.8, Gaussian start at the Sonine T_st, pre-s 10, KINSOL
# tolerance 1e-11):
#   T_st relative and a2_st absolute within 1e-8, and the steady phi
#   (steady.tsv) within 1e-8 max|phi|.  Reason: both Newton solves stop at a
#   scaled residual max|F| <= 1e-11 of the same discrete equations; the
#   slowest direction of the Jacobian there is the hydrodynamic mode (rate
#   lambda ~ 0.34 at alpha 0.8), so each solution is within ~1e-11/0.34 ~ 3e-11
#   of the exact discrete steady state per component, and T = 1/(2 D^2)
#   doubles the relative error: 1e-8 leaves a margin of about 100 for the
#   larger components of the preconditioned GMRES error.  Also: "ranks": 2 in
#   --json, the three files of the serial command; --check is refused with
#   status 2 on every rank.
set -u
MPIRUN=$1; KS=$2; T=$3; N=${4:-16}
rm -rf "$T"; mkdir -p "$T" && cd "$T" || exit 1
fail() { echo "mpi_steady: FAIL: $*" >&2; exit 1; }
MPI="$MPIRUN --allow-run-as-root --oversubscribe -np 2"
BASE="steady --dim 3 --grid $N --alpha 0.8 --json"
num() { sed -n "s/^ *\"$1\":\([^,]*\),*$/\1/p" "$2"; }
"$KS" $BASE --out ser > ser.json 2> ser.err || fail "serial: $(cat ser.err)"
$MPI "$KS" $BASE --out mpi > mpi.json 2> mpi.err || fail "mpirun -np 2: $(cat mpi.err)"
grep -q '"ranks":2,' mpi.json || fail "--json: ranks not recorded"
for f in steady.tsv steady_radial.tsv steady_snapshot.tsv; do [ -s mpi/$f ] || fail "mpi/$f missing"; done
a=$(num T_st ser.json); b=$(num T_st mpi.json)
awk -v a="$a" -v b="$b" 'BEGIN { d = (b - a) / a; if (d < 0) d = -d; printf "T_st serial %s distributed %s rel diff %.2e\n", a, b, d; exit !(a != "" && d <= 1e-8) }' ||
  fail "T_st"
a=$(num a2_st ser.json); b=$(num a2_st mpi.json)
awk -v a="$a" -v b="$b" 'BEGIN { d = b - a; if (d < 0) d = -d; printf "a2_st serial %s distributed %s diff %.2e\n", a, b, d; exit !(a != "" && d <= 1e-8) }' ||
  fail "a2_st"
awk 'FNR == 1 { f++ } /^#/ || $1 == "c_x" { next }
     f == 1 { a[FNR] = $4; m = ($4 > m ? $4 : m); next }
     { d = $4 - a[FNR]; if (d < 0) d = -d; if (d > dm) dm = d; n++ }
     END { printf "steady phi: %d points, max diff / max phi = %.2e\n", n, dm / m; exit !(n > 0 && dm <= 1e-8 * m) }' \
  ser/steady.tsv mpi/steady.tsv || fail "steady phi differs"
timeout 60 $MPI "$KS" $BASE --check --out bad > bad.out 2> bad.err; rc=$?
[ $rc = 2 ] || fail "--check: status $rc (expected 2): $(cat bad.err)"
echo "mpi_steady: ok"
