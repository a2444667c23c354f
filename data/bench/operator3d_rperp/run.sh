#!/bin/sh
# Gaussian moment error of the 3D operator against the cylinder's radius across
# each direction, R_perp = kappa R (R = 2L/(1+sqrt 2), L = 1.28 sqrt(N)), with the
# solver's 3D operator: 32 offset directions, lr_tol 1e-6, alpha = 0.8.
# err_gauss = max over Delta* in {0, 0.15, 0.5} of the relative M2, M4 errors
# against (3.14) and (A3) (the bench's measure); err_all adds Mxx against M2/3.
# Usage: run.sh KINSOLVE [OUTDIR]
set -eu
KS=$1; OUT=${2:-$(dirname "$0")}
T=$(mktemp)
printf "N\tL\tR\tkappa\tR_perp\trank\terr_gauss\terr_all\n" >"$T.tab"
for N in 32 36 40 48; do
  for k in 0.85 0.88 0.90 0.92 0.94 0.96 0.98 1.00; do
    e2=0; ea=0
    for D in 0 0.15 0.5; do
      L=$(awk -v n="$N" 'BEGIN{printf "%.10g", 1.28*sqrt(n)}')
      R=$(awk -v l="$L" 'BEGIN{printf "%.10g", 2*l/(1+sqrt(2))}')
      RP=$(awk -v r="$R" -v k="$k" 'BEGIN{printf "%.10g", k*r}')
      "$KS" operator --dim 3 --grid "$N" --dirs 32 --dir-set offset --lr-tol 1e-6 --L "$L" --R "$R" \
        --R-perp "$RP" --delta-star "$D" --repeat 1 --estimate --json 2>/dev/null >"$T"
      v=$(tr -d ' ",' <"$T" | awk -F: '$1=="M2_error"{a=$2} $1=="M4_error"{b=$2} $1=="Mxx_error"{c=$2} $1=="rank"{r=$2}
            END{m=a>b?a:b; x=m>c?m:c; printf "%s %s %s", m, x, r}')
      set -- $v
      e2=$(awk -v a="$e2" -v b="$1" 'BEGIN{print (b>a)?b:a}')
      ea=$(awk -v a="$ea" -v b="$2" 'BEGIN{print (b>a)?b:a}')
      rank=$3
    done
    printf "%s\t%s\t%s\t%s\t%s\t%s\t%.3g\t%.3g\n" "$N" "$L" "$R" "$k" "$RP" "$rank" "$e2" "$ea" >>"$T.tab"
    echo "N=$N kappa=$k: err_gauss $e2, with Mxx $ea" >&2
  done
done
{
  echo "# kinsolve operator --dim 3 --dirs 32 --dir-set offset --lr-tol 1e-6 --R-perp kappa*R --estimate, Gaussian input; $("$KS" --version | head -1)"
  echo "# errors: max over Delta* = 0, 0.15, 0.5; err_gauss of M2, M4 (relative, as bench_operator_sym.tsv); err_all also Mxx; made by data/bench/operator3d_rperp/run.sh"
  cat "$T.tab"
} >"$OUT/operator3d_rperp.tsv.tmp" && mv "$OUT/operator3d_rperp.tsv.tmp" "$OUT/operator3d_rperp.tsv"
rm -f "$T" "$T.tab"
if command -v gnuplot >/dev/null 2>&1; then
  gnuplot -e "set terminal pngcairo size 800,560 noenhanced; set output '$OUT/operator3d_rperp.png.tmp'; set format y '%.0e';
    set logscale y; set grid; set key top left; set xlabel 'kappa = R_perp / R';
    set ylabel 'Gaussian moment error (max over Delta*, M2 and M4)';
    set title '3D operator, 32 offset directions, lr_tol 1e-6, alpha = 0.8';
    plot for [n in '32 36 40 48'] '$OUT/operator3d_rperp.tsv' using (\$1==n+0 ? \$4 : 1/0):7 with linespoints pt 7 title 'N = '.n,
         1e-5 with lines dt 2 lc rgb 'black' title 'issue 11 target at N = 32'" \
    && mv "$OUT/operator3d_rperp.png.tmp" "$OUT/operator3d_rperp.png"
fi
