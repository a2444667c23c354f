#!/bin/sh
# mpi_snapshots.sh MPIRUN KINSOLVE TMPDIR [GRID] — `kinsolve solve --dim 3
# --snapshots` under mpirun -np 2 (the distributed solver, ks_par_solve)
# against the serial run of the same binary with the same options
# (--tmax 0.2 --nout 4: rows at t = 0.05, 0.1, 0.15, 0.2; --snapshots
# 0.03,0.05,0.12,0.2: 0.03 and 0.05 both at the row t = 0.05, 0.12 at the
# row t = 0.15, the first row at or after each time, as the serial run):
#  - the same set of snapshot_0_*.tsv / radial_0_*.tsv names (each present);
#  - in each file the same column line, the same number of points;
#  - snapshot header: t equal to 1e-14 (rows at root-found times t_k, set
#    to t_k), s and Delta* relative within 1e-6; the distributed header
#    records ranks=2;
#  - phi (snapshot) and phi_avg (radial) within 1e-6 of the serial file's
#    max phi (max phi_avg), npoints equal.
# Tolerance 1e-6 = 10 rtol: the same ODE integrated to rtol = 1e-7 by two
# CVODE runs whose steps differ (the distributed one has the simpler
# preconditioner), each within a few rtol of the exact solution
# (test_solver_mpi.c measured 3e-8..6e-7; mpi_solve.sh uses the same bound).
set -u
MPIRUN=$1; KS=$2; T=$3; N=${4:-24}
rm -rf "$T"; mkdir -p "$T" && cd "$T" || exit 1
fail() { echo "mpi_snapshots: FAIL: $*" >&2; exit 1; }
MPI="$MPIRUN --allow-run-as-root --oversubscribe -np 2"
BASE="solve --dim 3 --grid $N --T0 3 --init bigauss:1.4,1.0,0.6 --no-plot --quiet --tmax 0.2 --nout 4 --snapshots 0.03,0.05,0.12,0.2"

"$KS" $BASE --threads 1 --out ser 2> ser.err || fail "serial: $(cat ser.err)"
$MPI "$KS" $BASE --out mpi 2> mpi.err || fail "mpirun -np 2: $(cat mpi.err)"

names() { (cd "$1" && ls snapshot_0_*.tsv radial_0_*.tsv 2>/dev/null | sort | tr '\n' ' '); }
want="radial_0_final.tsv radial_0_t0.03.tsv radial_0_t0.05.tsv radial_0_t0.12.tsv radial_0_t0.2.tsv snapshot_0_final.tsv snapshot_0_t0.03.tsv snapshot_0_t0.05.tsv snapshot_0_t0.12.tsv snapshot_0_t0.2.tsv "
[ "$(names ser)" = "$want" ] || fail "serial files: $(names ser)"
[ "$(names mpi)" = "$want" ] || fail "distributed files: $(names mpi) (serial: $want)"

for f in $want; do
  case $f in snapshot_*) col=4 ;; *) col=2 ;; esac
  grep -q 'ranks=2 ' mpi/$f || fail "mpi/$f: ranks not recorded in the header"
  awk -v f="$f" -v col="$col" '
    function ab(x) { return x < 0 ? -x : x }
    function field(line, key,   i, n, w) { n = split(line, w, " "); for (i = 1; i <= n; i++) if (index(w[i], key "=") == 1) return substr(w[i], length(key) + 2); return "" }
    FNR == 1 { k++ }
    /^# kinsolve snapshot:/ { s[k] = field($0, "s"); t[k] = field($0, "t"); D[k] = field($0, "Delta_star"); next }
    /^#/ { next }
    $1 == "c_x" || $1 == "c" { h[k] = $0; next }
    k == 1 { n1++; a[n1] = $col; cnt1[n1] = $3; m = ab($col) > m ? ab($col) : m; next }
    { n2++; d = ab($col - a[n2]); if (d > dm) dm = d; if (col == 2 && $3 != cnt1[n2]) { print f ": npoints differ at line " n2; bad = 1 } }
    END {
      if (h[1] != h[2] || h[1] == "") { print f ": columns differ: " h[1] " | " h[2]; exit 1 }
      if (n1 != n2 || n1 < 1) { print f ": " n1 " serial points, " n2 " distributed"; exit 1 }
      if (col == 4) {
        if (ab(t[2] - t[1]) > 1e-14) { print f ": t " t[1] " vs " t[2]; bad = 1 }
        if (ab(s[2] - s[1]) > 1e-6 * ab(s[1]) || ab(D[2] - D[1]) > 1e-6 * ab(D[1])) { print f ": s/Delta* " s[1] "/" D[1] " vs " s[2] "/" D[2]; bad = 1 }
        printf "%s: t %s, s rel diff %.2e, max|phi_mpi - phi_ser| / max phi = %.2e (%d points)\n", f, t[1], ab(s[2] - s[1]) / ab(s[1]), dm / m, n1
      } else
        printf "%s: max|phi_avg_mpi - phi_avg_ser| / max = %.2e (%d shells)\n", f, dm / m, n1
      if (!(dm <= 1e-6 * m)) bad = 1
      exit bad
    }' ser/$f mpi/$f || fail "$f: serial and distributed differ"
done
# the snapshot rows: 0.03 and 0.05 from the row t = 0.05, 0.12 from t = 0.15
for p in "t0.03 0.05" "t0.05 0.05" "t0.12 0.15" "t0.2 0.2"; do
  set -- $p
  awk -v x="$2" 'NR == 1 { for (i = 1; i <= NF; i++) if (index($i, "t=") == 1) t = substr($i, 3) + 0
                  d = t - x; exit !(d < 1e-12 && d > -1e-12) }' mpi/snapshot_0_$1.tsv ||
    fail "snapshot_0_$1.tsv: not the row at t = $2: $(head -1 mpi/snapshot_0_$1.tsv)"
done
echo "mpi_snapshots: ok"
