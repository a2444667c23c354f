#!/bin/sh
# The 3D N = 32 Gaussian error floor (issue 11, item 2 row d = 3, N = 32):
# which of the box L, the low-rank cut lr_tol and the direction set sets it.
# Relative errors of the moments M2, M4 and Mxx of J[Gaussian] against the
# exact values (kinsolve operator: (3.14) and Appendix (A3)) at
# Delta* = 0, 0.15, 0.5; the reduced operator (symmetry full), one thread.
# Columns: the configuration, the rank, the max over Delta* of each error and
# of max(M2, M4) (the "Gaussian error" of docs/operator.md), and the CPU ms
# per apply (median of 21, Delta* = 0.15).  Usage: run.sh KINSOLVE [OUTDIR]
set -eu
KS=$1; OUT=${2:-$(dirname "$0")}
W=$(mktemp -d)
load0=$(cut -d' ' -f1 /proc/loadavg)
printf "L\tlr_tol\tdirs\tdir_set\trank\tM2_err\tM4_err\tMxx_err\tgauss_err\tcpu_ms_per_apply\n" >"$W/t"
# L lr_tol dirs set
CFG='7.24 1e-4 32 offset
7.24 1e-6 32 offset
7.24 1e-7 32 offset
7.24 1e-9 32 offset
7.24 1e-6 72 offset
7.24 1e-6 128 offset
7.24 1e-6 288 offset
7.24 1e-6 72 product
7.24 1e-7 14 lebedev
7.24 1e-7 86 lebedev
6.5 1e-6 32 offset
8.0 1e-6 32 offset
6.9 1e-7 32 offset
7.0 1e-7 32 offset
7.05 1e-7 32 offset
7.1 1e-7 32 offset
7.15 1e-7 32 offset
7.2 1e-7 32 offset'
echo "$CFG" | while read -r L lr M set; do
  : >"$W/e"
  for D in 0 0.15 0.5; do
    "$KS" operator --dim 3 --grid 32 --L "$L" --lr-tol "$lr" --dirs "$M" --dir-set "$set" --delta-star "$D" \
      --symmetry full --threads 1 --repeat 1 --json 2>/dev/null | jq -r '"\(.rank) \(.M2_error) \(.M4_error) \(.Mxx_error)"' >>"$W/e"
  done
  cpu=$("$KS" operator --dim 3 --grid 32 --L "$L" --lr-tol "$lr" --dirs "$M" --dir-set "$set" --delta-star 0.15 \
      --symmetry full --threads 1 --repeat 21 --json 2>/dev/null | jq -r '.cpu_ms_per_apply')
  awk -v L="$L" -v lr="$lr" -v M="$M" -v set="$set" -v cpu="$cpu" '
    function ab(x) { return x < 0 ? -x : x }
    { r = $1; if (ab($2) > a) a = ab($2); if (ab($3) > b) b = ab($3); if (ab($4) > c) c = ab($4) }
    END { g = a > b ? a : b; printf "%s\t%s\t%s\t%s\t%s\t%.2g\t%.2g\t%.2g\t%.2g\t%.2f\n", L, lr, M, set, r, a, b, c, g, cpu }' "$W/e" >>"$W/t"
done
{
  echo "# kinsolve operator --dim 3 --grid 32 --L L --lr-tol E --dirs M --dir-set S --delta-star 0,0.15,0.5 --symmetry full --threads 1; $("$KS" --version | head -1)"
  echo "# errors: max over the three Delta* of |M - M_exact|/|M_exact|; cpu: median of 21 applies at Delta* = 0.15"
  echo "# machine: $(uname -srm), $(nproc) cores, shared (load at start $load0, at end $(cut -d' ' -f1 /proc/loadavg))"
  cat "$W/t"
} >"$OUT/operator3d_n32.tsv.tmp" && mv "$OUT/operator3d_n32.tsv.tmp" "$OUT/operator3d_n32.tsv"
cat "$OUT/operator3d_n32.tsv"
rm -rf "$W"
