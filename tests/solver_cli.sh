#!/bin/sh
# CLI checks of `kinsolve solve` and `kinsolve steady`: strict parsing (exit 2,
# nothing written), --help, JSON keys, --dim 3, --hcs, and a forced CVODE
# failure (exit 1, TSV kept and marked INCOMPLETE).  Usage: solver_cli.sh KINSOLVE TMPDIR
set -u
KS=$1
T=$2/solver_cli
rm -rf "$T"; mkdir -p "$T"
fail=0
bad() { # args...: must exit 2 and create nothing
  out="$T/bad_out"
  "$KS" "$@" --out "$out" >/dev/null 2>"$T/err.txt"; rc=$?
  if [ $rc -ne 2 ] || [ -e "$out" ]; then echo "FAIL: '$*' gave rc=$rc or wrote $out"; fail=1;
  else echo "ok   '$*' -> 2: $(head -1 "$T/err.txt")"; fi
}
bad --grid 7
bad --grid 63
bad --grid 1000
bad --alpha 0
bad --rtol 1
bad --T0 -5
bad --T0 10,abc
bad --init nosuch
bad --init file:/nonexistent/x.tsv
bad --hcs --alpha 1
bad --hcs --T0 5
bad --times 3,2
bad --tmax 5 --times 1,2
bad --filter 3
bad --method rk4
bad --bogus
bad steady --alpha 1
bad steady --grid 9
bad --tol 1e-9
bad --dim 3 --tol 1e-8
bad --tol 1e-3 --grid 32
"$KS" --help >/dev/null || { echo "FAIL: --help"; fail=1; }
"$KS" steady --help >/dev/null || { echo "FAIL: steady --help"; fail=1; }
# small runs
"$KS" --grid 24 --T0 10 --smax 4 --ds 1 --json --out "$T/a" > "$T/a.json" 2>/dev/null || { echo "FAIL: small 2D run"; fail=1; }
for k in T0 T_st Delta_star_st a2_st lambda_fit wall_s rhs_evals; do
  grep -q "\"$k\"" "$T/a.json" || { echo "FAIL: JSON key $k missing"; fail=1; }
done
for f in run_0.tsv snapshot_0_final.tsv radial_0_final.tsv; do
  [ -s "$T/a/$f" ] || { echo "FAIL: $f missing"; fail=1; }
done
head -3 "$T/a/run_0.tsv" | grep -q "^t	s	T	Delta_star	a2	a3	zeta_star	mass_err	min_phi" || { echo "FAIL: TSV header"; fail=1; }
# the snapshot is a valid initial state
"$KS" --grid 24 --T0 10 --smax 1 --init "file:$T/a/snapshot_0_final.tsv" --no-plot --out "$T/f" 2>/dev/null || { echo "FAIL: file: init from a snapshot"; fail=1; }
"$KS" --dim 3 --grid 16 --T0 10 --smax 1 --no-plot --out "$T/d3" 2>/dev/null || { echo "FAIL: --dim 3"; fail=1; }
"$KS" --grid 24 --hcs --smax 2 --no-plot --out "$T/h" 2>/dev/null || { echo "FAIL: --hcs"; fail=1; }
# forced failure: exit 1, rows kept, INCOMPLETE marker
"$KS" --grid 24 --T0 200 --max-steps 3 --no-plot --out "$T/x" 2>"$T/x.err"; rc=$?
if [ $rc -ne 1 ] || ! grep -q "^# INCOMPLETE" "$T/x/run_0.tsv" 2>/dev/null; then
  echo "FAIL: forced CVODE failure: rc=$rc"; fail=1
else echo "ok   forced failure -> 1, TSV kept: $(grep '^# INCOMPLETE' "$T/x/run_0.tsv" | head -1)"; fi
[ $fail -eq 0 ] && echo PASSED || echo FAILED
exit $fail
