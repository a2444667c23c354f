#!/bin/sh
# Convergence in N of the relaxation spectrum (d = 2, alpha = 0.8) and the
# spectrum against alpha (N = 48; alpha < 0.3 at N = 32):
# data/spectrum/convergence.tsv, data/spectrum/alpha/spectrum_alpha.{tsv,png},
# data/spectrum/alpha_low/spectrum_alpha.{tsv,png}.  About 25 min on 2 cores.
#   sh data/spectrum/run.sh build/kinsolve
set -eu
KS=${1:-build/kinsolve}
D=$(dirname "$0")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
{
  echo "# kinsolve spectrum, d = 2, alpha = 0.8, symmetry auto (full), absorb 20, tau 2, nev 6; $($KS --version | head -1)"
  echo "# command: sh data/spectrum/run.sh; rates = -Re(lambda) (s units); kinetic_k = k-th non-conserved, non-hydrodynamic mode"
  printf 'N\tL\thydro_rate\thydro_residual\tkinetic_1\tkinetic_2\tkinetic_3\tgap\n'
  for N in 24 32 48 64; do
    "$KS" spectrum --alpha 0.8 --grid "$N" --nev 6 --vectors 0 --quiet --out "$tmp/$N" >/dev/null 2>"$tmp/$N.err"
    L=$(sed -n 's/.*grid [0-9]*^2, L = \([0-9.e+-]*\).*/\1/p' "$tmp/$N/spectrum.tsv" | head -1)
    awk -F'\t' -v N="$N" -v L="$L" '!/^#/ && $1 != "rank" {
        if ($9 == 1) { h = -$2; hr = $6 }
        else if ($9 == 2 && k < 3) { k++; kin[k] = -$2 } }
      END { printf "%s\t%s\t%.12g\t%.3g\t%.10g\t%.10g\t%.10g\t%.10g\n", N, L, h, hr, kin[1], kin[2], kin[3], kin[1] - h }' \
      "$tmp/$N/spectrum.tsv"
  done
} > "$tmp/convergence.tsv"
mv "$tmp/convergence.tsv" "$D/convergence.tsv"
"$KS" spectrum --grid 48 --nev 8 --alphas 0.3,0.4,0.5,0.6,0.7,0.8,0.9,0.95,0.99 --quiet --out "$D/alpha" 2>"$tmp/alpha.err" >/dev/null
"$KS" spectrum --grid 32 --nev 8 --alphas 0.05,0.1,0.2 --quiet --out "$D/alpha_low" 2>"$tmp/alpha_low.err" >/dev/null
cat "$D/convergence.tsv"
