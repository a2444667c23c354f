#!/bin/sh
# Convergence in N of the relaxation spectrum (d = 2, alpha = 0.8 at N = 24..64
# and alpha = 0.05 at N = 32..64) and the spectrum against alpha (N = 48, the
# figure of `kinsolve figures`): data/spectrum/convergence.tsv and
# data/figures/spectrum/spectrum_alpha.{tsv,png}.  About 30 min wall on a
# loaded 2-core machine (8 min CPU).
#   sh data/spectrum/run.sh build/kinsolve
set -eu
KS=${1:-build/kinsolve}
D=$(dirname "$0")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
{
  echo "# kinsolve spectrum, d = 2, symmetry auto (full), absorb 20, tau 2, nev 6; $($KS --version | head -1)"
  echo "# command: sh data/spectrum/run.sh; rates = -Re(lambda) (s units); kinetic_k = k-th non-conserved, non-hydrodynamic mode"
  printf 'alpha\tN\tL\thydro_rate\thydro_residual\tkinetic_1\tkinetic_2\tkinetic_3\tgap\n'
  for AN in 0.8:24 0.8:32 0.8:48 0.8:64 0.05:32 0.05:48 0.05:64; do
    A=${AN%:*} N=${AN#*:}
    "$KS" spectrum --alpha "$A" --grid "$N" --nev 6 --vectors 0 --quiet --out "$tmp/$AN" >/dev/null 2>"$tmp/$AN.err"
    L=$(sed -n 's/.*grid [0-9]*^2, L = \([0-9.e+-]*\).*/\1/p' "$tmp/$AN/spectrum.tsv" | head -1)
    awk -F'\t' -v A="$A" -v N="$N" -v L="$L" '!/^#/ && $1 != "rank" {
        if ($9 == 1) { h = -$2; hr = $6 }
        else if ($9 == 2 && k < 3) { k++; kin[k] = -$2 } }
      END { printf "%s\t%s\t%s\t%.12g\t%.3g\t%.10g\t%.10g\t%.10g\t%.10g\n", A, N, L, h, hr, kin[1], kin[2], kin[3], kin[1] - h }' \
      "$tmp/$AN/spectrum.tsv"
  done
} > "$tmp/convergence.tsv"
mv "$tmp/convergence.tsv" "$D/convergence.tsv"
"$KS" figures --spectrum-only --quiet --out "$(dirname "$D")/figures"
cat "$D/convergence.tsv"
