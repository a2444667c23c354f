#!/bin/sh
# DSMC steady state in 3D (alpha = 0.8) against N, extrapolated to N -> inf
# by a weighted fit T_st(N) = T_inf - b/N (same protocol as kinsolve bench's
# 2D bias part): Gaussian start at the Sonine T_st, t in [0, 8], 80 outputs;
# per repeat (seeds 101..105) the plateau mean over t >= 3; N x R = 2e6.
#   sh data/dsmc/steady_3d/run.sh build/kinsolve [OUTDIR]
# writes OUTDIR/steady_3d.tsv (default data/dsmc/steady_3d).
set -eu
bin=$1
out=${2:-data/dsmc/steady_3d}
mkdir -p "$out"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ks_st3.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
Tson=$("$bin" sonine --dim 3 --alpha 0.8 --json --out "$tmp/son" 2>/dev/null | sed -n 's/.*"T_st":\([0-9.eE+-]*\),.*/\1/p')
{
  echo "# DSMC steady state against N, d = 3, alpha = 0.8; start gauss at T0 = $Tson (Sonine T_st); t in [0, 8], 80 outputs"
  echo "# per repeat (seeds 101..105) the plateau mean over t >= 3; T_st, a2_st: mean over repeats, *_se: sd/sqrt(repeats)"
  echo "# command: sh data/dsmc/steady_3d/run.sh $bin; $("$bin" --version 2>/dev/null | head -1)"
  printf 'particles\truns\trepeats\tT_st\tT_st_se\ta2_st\ta2_st_se\n'
} > "$tmp/steady_3d.tsv"
for N in 250 1000 4000; do
  R=$((2000000 / N))
  for seed in 101 102 103 104 105; do
    "$bin" dsmc --dim 3 --alpha 0.8 --T0 "$Tson" --tmax 8 --nout 80 --particles $N --runs $R \
      --seed $seed --quiet --out "$tmp/r" >/dev/null 2>&1 || "$bin" dsmc --dim 3 --alpha 0.8 --T0 "$Tson" \
      --tmax 8 --nout 80 --particles $N --runs $R --seed $seed --out "$tmp/r" >/dev/null
    awk -F'\t' '!/^#/ && $1 != "t" && $1 >= 3 { T += $2; a += $5; n++ } END { printf "%.17g\t%.17g\n", T/n, a/n }' \
      "$tmp/r/dsmc.tsv"
  done > "$tmp/rep_$N"
  awk -F'\t' -v N=$N -v R=$R '{ T[NR] = $1; a[NR] = $2; sT += $1; sa += $2 } END {
      n = NR; mT = sT/n; ma = sa/n
      for (i = 1; i <= n; i++) { vT += (T[i]-mT)^2; va += (a[i]-ma)^2 }
      printf "%d\t%d\t%d\t%.10f\t%.3g\t%.8f\t%.3g\n", N, R, n, mT, sqrt(vT/(n-1)/n), ma, sqrt(va/(n-1)/n) }' \
    "$tmp/rep_$N" >> "$tmp/steady_3d.tsv"
done
# weighted least squares y = c0 + c1 x, x = 1/N, for T and a2
awk -F'\t' '!/^#/ && $1 != "particles" { x = 1/$1
    w = 1/($5*$5); S += w; Sx += w*x; Sy += w*$4; Sxx += w*x*x; Sxy += w*x*$4
    v = 1/($7*$7); A += v; Ax += v*x; Ay += v*$6; Axx += v*x*x; Axy += v*x*$6 }
  END { D = S*Sxx - Sx*Sx; c0 = (Sxx*Sy - Sx*Sxy)/D; c1 = (S*Sxy - Sx*Sy)/D
        E = A*Axx - Ax*Ax; d0 = (Axx*Ay - Ax*Axy)/E; d1 = (A*Axy - Ax*Ay)/E
        printf "# fit: T_inf = %.6f +- %.2g, b = %.4g; a2_inf = %.6f +- %.2g (weighted, 1/se^2)\n", c0, sqrt(Sxx/D), -c1, d0, sqrt(Axx/E) }' \
  "$tmp/steady_3d.tsv" >> "$tmp/steady_3d.tsv"
mv "$tmp/steady_3d.tsv" "$out/steady_3d.tsv"
cat "$out/steady_3d.tsv"
