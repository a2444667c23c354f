#!/bin/sh
# kinsolve table: the hydrodynamic decay rate lambda.
#  1. Solver (grid N) at alpha = 0.9 and 0.99 against the Sonine closed form
#     (3.22), an independent number: |lambda_solver / lambda_(3.22) - 1| <= TOL.
#     (Measured at N = 64: 3e-4 at 0.9, 3e-3 at 0.99; the fit that this
#     replaced was off by a factor 10 at 0.99.)  The fit error must be small.
#  2. DSMC (small ensemble) against the solver at alpha = 0.5: |difference|
#     within 3 of DSMC's quoted error, which must itself be below 15 %.
# Usage: table_lambda.sh KINSOLVE TMPDIR GRID TOL
set -u
KS=$1
T=$2/table_lambda
N=$3
TOL=$4
rm -rf "$T"; mkdir -p "$T"
fail=0
col() { # file alpha column -> value
  awk -v a="$2" -v c="$3" '/^#/ {next} !h {for (i = 1; i <= NF; i++) k[$i] = i; h = 1; next}
    ($1 + 0 == a + 0) {print $(k[c])}' "$1"
}
nice "$KS" table --alphas 0.9,0.99 --no-dsmc --grid "$N" --out "$T/sol" 2>"$T/sol.log" ||
  { echo "FAIL: kinsolve table (solver)"; cat "$T/sol.log"; exit 1; }
for a in 0.9 0.99; do
  ls=$(col "$T/sol/steady_table.tsv" $a sol_lambda)
  le=$(col "$T/sol/steady_table.tsv" $a sol_lambda_err)
  lt=$(col "$T/sol/steady_table.tsv" $a son_lambda)
  if awk -v s="$ls" -v e="$le" -v t="$lt" -v tol="$TOL" \
      'BEGIN {r = s / t - 1; exit !(r <= tol && r >= -tol && e > 0 && e <= tol * t)}'; then
    echo "ok   alpha = $a: solver lambda $ls +- $le, (3.22) $lt"
  else
    echo "FAIL: alpha = $a: solver lambda $ls +- $le against (3.22) $lt (tolerance $TOL)"; fail=1
  fi
done
nice "$KS" table --alphas 0.5 --grid 32 --particles 500 --runs 200 --batches 10 --seed 5 --out "$T/mc" \
  2>"$T/mc.log" || { echo "FAIL: kinsolve table (DSMC)"; cat "$T/mc.log"; exit 1; }
ls=$(col "$T/mc/steady_table.tsv" 0.5 sol_lambda)
lm=$(col "$T/mc/steady_table.tsv" 0.5 mc_lambda)
se=$(col "$T/mc/steady_table.tsv" 0.5 mc_lambda_se)
jk=$(col "$T/mc/steady_table.tsv" 0.5 mc_lambda_jk_se)
if awk -v s="$ls" -v m="$lm" -v e="$se" -v j="$jk" \
    'BEGIN {d = m - s; if (d < 0) d = -d; exit !(e > 0 && j > 0 && e <= 0.15 * s && d <= 3 * e)}'; then
  echo "ok   alpha = 0.5: DSMC lambda $lm +- $se (jackknife $jk), solver $ls"
else
  echo "FAIL: alpha = 0.5: DSMC lambda $lm +- $se (jackknife $jk) against solver $ls"; fail=1
fi
exit $fail
