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
# the scan against alpha (ks_spectrum_scan): rows sorted by alpha, the
# hydrodynamic rate within 3 % of (3.22): they are 0.9 % apart at alpha = 0.5
# and 0.02 % at 0.9 on converged grids (docs/spectrum.md), and N = 16 moves
# the rate by 0.8 % (0.6441 against 0.6390 at N = 48); and the figure
"$KS" spectrum --grid 16 --nev 2 --alphas 0.9,0.5 --out "$OUT/s" --json --quiet >"$OUT/s.json" 2>"$OUT.err" || { echo "FAIL: --alphas exit $?"; cat "$OUT.err"; fail=1; }
grep -q '"spectra"' "$OUT/s.json" || { echo "FAIL: --alphas --json lacks spectra"; fail=1; }
awk -F'\t' '!/^#/ && $1 != "alpha" { n++; a[n] = $1; r = $5 / $3 - 1; if (r < -0.03 || r > 0.03) bad = 1 }
  END { exit !(n == 2 && a[1] == 0.5 && a[2] == 0.9 && !bad) }' "$OUT/s/spectrum_alpha.tsv" ||
  { echo "FAIL: spectrum_alpha.tsv rows"; cat "$OUT/s/spectrum_alpha.tsv"; fail=1; }
if command -v gnuplot >/dev/null 2>&1; then
  [ -s "$OUT/s/spectrum_alpha.png" ] || { echo "FAIL: no spectrum_alpha.png"; fail=1; }
fi
# kinsolve figures: the spectrum options that exclude each other
for bad in "--no-spectrum --spectrum-only" "--spectrum-only --dim 3"; do
  # shellcheck disable=SC2086
  "$KS" figures $bad --out "$OUT/badfig" >/dev/null 2>&1
  rc=$?
  [ $rc -eq 2 ] || { echo "FAIL: figures '$bad' exit $rc, want 2"; fail=1; }
  [ ! -e "$OUT/badfig" ] || { echo "FAIL: figures '$bad' wrote $OUT/badfig"; fail=1; }
done
[ $fail -eq 0 ] && echo PASSED
exit $fail
