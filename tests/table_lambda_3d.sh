#!/bin/sh
# 3D relaxation rate (issue 11 item 3): the solver's lambda at alpha = 0.8
# (kinsolve table --dim 3, grid N, the library's default 3D absorber, rate 20)
# against the committed DSMC lambda (data/dsmc/lambda_3d: N -> inf fit of
# N = 1000, 4000, 16000, independent numerics).
#  1. |lambda_solver - lambda_DSMC| <= 3 sqrt(se_DSMC^2 + err_solver^2): both
#     are statistical / fit errors; the solver's grid error is far below them
#     (N = 48 against (3.22), DSMC and the spectrum: docs/solver3d.md).
#  2. The solver's fit error <= 1 % of lambda: the late decay is one clean
#     exponential.  With the old 3D absorber (rate 1) its slow edge modes made
#     the fit 0.348 +- 0.004 on the cooling branch (N = 48) and 0.06 at N = 16.
# Usage: table_lambda_3d.sh KINSOLVE TMPDIR GRID DSMC_TSV
set -u
KS=$1
T=$2/table_lambda_3d
N=$3
REF=$4
rm -rf "$T"; mkdir -p "$T"
col() { # file alpha column -> value
  awk -v a="$2" -v c="$3" '/^#/ {next} !h {for (i = 1; i <= NF; i++) k[$i] = i; h = 1; next}
    ($1 + 0 == a + 0) {print $(k[c])}' "$1"
}
nice "$KS" table --dim 3 --alphas 0.8 --no-dsmc --grid "$N" --out "$T/sol" 2>"$T/sol.log" ||
  { echo "FAIL: kinsolve table --dim 3 (solver)"; cat "$T/sol.log"; exit 1; }
ls=$(col "$T/sol/steady_table.tsv" 0.8 sol_lambda)
le=$(col "$T/sol/steady_table.tsv" 0.8 sol_lambda_err)
lm=$(sed -n 's/^# fit: lambda_inf = \([0-9.eE+-]*\) +- \([0-9.eE+-]*\),.*/\1/p' "$REF")
se=$(sed -n 's/^# fit: lambda_inf = \([0-9.eE+-]*\) +- \([0-9.eE+-]*\),.*/\2/p' "$REF")
[ -n "$ls" ] && [ -n "$lm" ] && [ -n "$se" ] || { echo "FAIL: no solver or DSMC lambda ($ls, $lm, $se)"; exit 1; }
if awk -v s="$ls" -v e="$le" -v m="$lm" -v d="$se" \
    'BEGIN {x = s - m; if (x < 0) x = -x; exit !(e > 0 && e <= 0.01 * s && d > 0 && x <= 3 * sqrt(d * d + e * e))}'; then
  echo "ok   3D alpha = 0.8: solver lambda $ls +- $le, DSMC $lm +- $se"
else
  echo "FAIL: 3D alpha = 0.8: solver lambda $ls +- $le against DSMC $lm +- $se"; exit 1
fi
