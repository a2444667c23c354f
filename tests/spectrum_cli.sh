#!/bin/sh
# kinsolve spectrum through the CLI: --json keys, files, bad input (exit 2,
# nothing written).  Elastic N = 16 (seconds).
set -u
KS=$1
OUT=$2/spectrum_cli
rm -rf "$OUT"
fail=0
json=$("$KS" spectrum --alpha 1 --grid 16 --symmetry none --nev 3 --vectors 2 --out "$OUT/a" --json --quiet 2>"$OUT.err") || { echo "FAIL: spectrum exit $?"; cat "$OUT.err"; exit 1; }
for key in '"hydrodynamic_eigenvalue"' '"eigenvalues"' '"re"' '"im"' '"residual"' '"conserved"'; do
  echo "$json" | grep -q "$key" || { echo "FAIL: --json lacks $key"; fail=1; }
done
for f in spectrum.tsv mode_0_grid.tsv mode_0_radial.tsv mode_1_grid.tsv; do
  [ -s "$OUT/a/$f" ] || { echo "FAIL: missing $f"; fail=1; }
done
grep -q '^# kinsolve .*spectrum, d = 2, grid 16^2.*command: kinsolve spectrum' "$OUT/a/spectrum.tsv" || { echo "FAIL: header"; fail=1; }
for bad in "--nev 0" "--tau 0" "--grid 7" "--symmetry xx" "--alphas 0.5,1.5" "--fd-eps 1"; do
  # shellcheck disable=SC2086
  "$KS" spectrum $bad --out "$OUT/bad" >/dev/null 2>&1
  rc=$?
  [ $rc -eq 2 ] || { echo "FAIL: '$bad' exit $rc, want 2"; fail=1; }
  [ ! -e "$OUT/bad" ] || { echo "FAIL: '$bad' wrote $OUT/bad"; fail=1; }
done
[ $fail -eq 0 ] && echo PASSED
exit $fail
