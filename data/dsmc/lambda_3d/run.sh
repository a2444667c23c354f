#!/bin/sh
# DSMC relaxation rate lambda in 3D at alpha = 0.8 (issue 11 item 3), by
# `kinsolve table`'s DSMC fit T(s) = T_st + A exp(-lambda s) over
# |T/T_st - 1| <= 0.05 (error: max of jackknife over 10 batches, chi^2).
# Cooling branch (T0 = 1.3 T_st) at N = 1000, 4000, 16000 particles, each with
# N x R = 4e6 particle-runs, for the O(1/N) bias (table's --t0-factor must
# be > 1, so no heating-branch row).  Then a weighted fit
# lambda(N) = lambda_inf - b/N over the three rows, and their weighted mean.
#   sh data/dsmc/lambda_3d/run.sh build/kinsolve [OUTDIR]
# writes OUTDIR/{cool_N1000,cool_N4000,cool_N16000}/steady_table.tsv
# (+ relax_dsmc_0.8.tsv curves) and OUTDIR/lambda_3d.tsv (default OUTDIR =
# data/dsmc/lambda_3d).  About 4 min CPU on one thread.
set -eu
bin=$1
out=${2:-data/dsmc/lambda_3d}
mkdir -p "$out"
run() { # tag N R seed t0-factor
  "$bin" table --dim 3 --alphas 0.8 --no-solver --particles "$2" --runs "$3" --batches 10 \
    --seed "$4" --t0-factor "$5" --threads 1 --curves --quiet --out "$out/$1" >/dev/null 2>"$out/$1.log" || { cat "$out/$1.log" >&2; exit 1; }
  rm -f "$out/$1.log"
}
# tag, particles N, runs R, seed, T0 / T_st
cases="cool_N1000:1000:4000:301:1.3 cool_N4000:4000:1000:302:1.3 cool_N16000:16000:250:303:1.3"
for c in $cases; do
  IFS=: read -r tag N R seed F <<CASE
$c
CASE
  run "$tag" "$N" "$R" "$seed" "$F"
done
tmp=$(mktemp "${TMPDIR:-/tmp}/ks_lam3.XXXXXX")
trap 'rm -f "$tmp"' EXIT
{
  echo "# DSMC lambda, d = 3, alpha = 0.8, kinsolve table --no-solver (10 batches); T0 = F T_st"
  echo "# command: sh data/dsmc/lambda_3d/run.sh $(basename "$bin"); $("$bin" --version 2>/dev/null | head -1)"
  printf 'case\tparticles\truns\tt0_factor\tlambda\tlambda_se\tT_st\tT_st_se\tson_lambda_3_22\tson_lambda_3_24\n'
  for c in $cases; do
    IFS=: read -r tag N R seed F <<CASE
$c
CASE
    awk -F'\t' -v c="$tag" -v N="$N" -v R="$R" -v f="$F" '$1 == "alpha" { for (i = 1; i <= NF; i++) k[$i] = i; next }
      !/^#/ && k["alpha"] { printf "%s\t%s\t%s\t%s\t%.6f\t%.2g\t%.5f\t%.2g\t%.6f\t%.6f\n", c, N, R, f,
        $k["mc_lambda"], $k["mc_lambda_se"], $k["mc_T"], $k["mc_T_se"], $k["son_lambda"], $k["son_lambda_gauss"] }' \
      "$out/$tag/steady_table.tsv"
  done
} > "$tmp"
# weighted least squares lambda = c0 + c1 / N; the weighted mean (the
# lambda to quote when b is within its error)
awk -F'\t' '!/^#/ && $1 != "case" { x = 1/$2; w = 1/($6*$6); S += w; Sx += w*x; Sy += w*$5; Sxx += w*x*x; Sxy += w*x*$5 }
  !/^#/ && $1 != "case" { v = 1/($6*$6); M += v; My += v*$5 }
  END { D = S*Sxx - Sx*Sx; c0 = (Sxx*Sy - Sx*Sxy)/D; c1 = (S*Sxy - Sx*Sy)/D
        printf "# fit: lambda_inf = %.5f +- %.2g, b = %.3g +- %.2g (lambda = lambda_inf - b/N)\n", c0, sqrt(Sxx/D), -c1, sqrt(S/D)
        printf "# weighted mean of the rows: lambda = %.5f +- %.2g\n", My/M, sqrt(1/M) }' "$tmp" >> "$tmp"
mv "$tmp" "$out/lambda_3d.tsv"
trap - EXIT
cat "$out/lambda_3d.tsv"
