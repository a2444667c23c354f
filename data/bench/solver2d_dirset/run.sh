#!/bin/sh
# 2D solver, product vs offset direction set (issue 11 item 2): the default
# scene (kinsolve: d = 2, alpha = 0.8, T0 = 200 and 10) at 40 times in
# (0, 10], T(t) and a2(t) errors against data/bench/solver_default/run.sh's
# N = 96, rtol = 1e-10, 32-direction reference, wall and CPU (user + sys) time of the
# command (medians of K runs), and the operator's ms per apply at the solver's grid
# (N = 64, L = 7.6, lr_tol 1e-6, 16 directions, symmetry full, 1 thread).
# Rows: the default configuration and the --tol table's rows, each with both
# sets.  Usage: run.sh KINSOLVE [K] [OUTDIR]
set -eu
KS=$1; K=${2:-3}; OUT=${3:-$(dirname "$0")}
W=$(mktemp -d)
TIMES=$(awk 'BEGIN{for(k=1;k<=40;k++) printf "%s%g", (k>1?",":""), 0.25*k}')
load0=$(cut -d' ' -f1 /proc/loadavg)
"$KS" --grid 96 --rtol 1e-10 --dirs 32 --dir-set product --times "$TIMES" --out "$W/ref" --no-plot 2>/dev/null
printf "N\tdirs\tdir_set\trtol\twall_median_s\tcpu_median_s\tmax_rel_err_T\tmax_abs_err_a2\tfund_dirs\tffts_per_apply\tcpu_ms_per_apply\n" >"$W/table"
for row in "64 16 1e-8" "48 16 1e-7" "32 12 1e-6"; do
  set -- $row
  for ds in product offset; do
    : >"$W/walls"
    for k in $(seq "$K"); do
      rm -rf "$W/run"
      s=$(date +%s.%N)
      /usr/bin/time -f "%U %S" -o "$W/cpu" "$KS" --grid "$1" --dirs "$2" --rtol "$3" --dir-set $ds --times "$TIMES" --out "$W/run" --no-plot >/dev/null 2>&1
      e=$(date +%s.%N)
      echo "$s $e" | awk '{printf "%.3f\n", $2-$1}' >>"$W/walls"
      awk '{printf "%.2f\n", $1+$2}' "$W/cpu" >>"$W/cpus"
    done
    med=$(sort -g "$W/walls" | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
    cmed=$(sort -g "$W/cpus" | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
    : >"$W/cpus"
    err=$(for i in 0 1; do paste "$W/run/run_$i.tsv" "$W/ref/run_$i.tsv" | awk -F'\t' -v n=13 '
      !/^#/ && $1 != "t" && $1 > 0 {e=$3/$(n+3)-1; if(e<0)e=-e; if(e>eT)eT=e; a=$5-$(n+5); if(a<0)a=-a; if(a>ea)ea=a}
      END{printf "%.3g %.3g\n", eT, ea}'; done | awk '{if($1>t)t=$1; if($2>a)a=$2} END{printf "%s\t%s", t, a}')
    L=$(awk -v n="$1" 'BEGIN{printf "%.6g", 2 + 0.7*sqrt(n)}')
    op=$("$KS" operator --grid "$1" --L "$L" --dirs "$2" --dir-set $ds --lr-tol 1e-6 --symmetry full --threads 1 --repeat 201 --json 2>/dev/null |
      jq -r '[.fund_dirs, .ffts_per_apply, .cpu_ms_per_apply] | map(tostring) | join("\t")')
    printf "%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n" "$1" "$2" $ds "$3" "$med" "$cmed" "$err" "$op" >>"$W/table"
    echo "N=$1 dirs=$2 $ds rtol=$3: $med s, $err, $op" >&2
  done
done
{
  echo "# kinsolve --grid N --dirs M --rtol R --dir-set S (default 2D scene) --times 0.25..10; K=$K runs per row; $("$KS" --version | head -1)"
  echo "# errors: max over 40 times and both runs against --grid 96 --rtol 1e-10 --dirs 32 --dir-set product; operator: kinsolve operator --grid N --L 2+0.7sqrt(N) --dirs M --dir-set S --lr-tol 1e-6 --symmetry full --threads 1 --repeat 201"
  echo "# machine: $(uname -srm), $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores, shared (load at start $load0, at end $(cut -d' ' -f1 /proc/loadavg))"
  cat "$W/table"
} >"$OUT/solver2d_dirset.tsv.tmp" && mv "$OUT/solver2d_dirset.tsv.tmp" "$OUT/solver2d_dirset.tsv"
cat "$OUT/solver2d_dirset.tsv"
rm -rf "$W"
