#!/bin/sh
# Default scene (kinsolve --grid 64: d = 2, alpha = 0.8, T0 = 200 and 10 to
# the steady state): wall time of the whole command, median of K runs, and
# the T(t), a2(t) error at 40 times in (0, 10] against an N = 96,
# rtol = 1e-10, 32-direction reference.  Usage: run.sh KINSOLVE [K] [OUTDIR]
set -eu
KS=$1; K=${2:-5}; OUT=${3:-$(dirname "$0")}
W=$(mktemp -d)
TIMES=$(awk 'BEGIN{for(k=1;k<=40;k++) printf "%s%g", (k>1?",":""), 0.25*k}')
"$KS" --grid 96 --rtol 1e-10 --dirs 32 --times "$TIMES" --out "$W/ref" --no-plot 2>/dev/null
"$KS" --grid 64 --times "$TIMES" --out "$W/def" --no-plot 2>/dev/null
err=$(for i in 0 1; do paste "$W/def/run_$i.tsv" "$W/ref/run_$i.tsv" | awk -F'\t' -v n=13 '
  !/^#/ && $1 != "t" && $1 > 0 {e=$3/$(n+3)-1; if(e<0)e=-e; if(e>eT)eT=e; a=$5-$(n+5); if(a<0)a=-a; if(a>ea)ea=a}
  END{printf "%.3g %.3g\n", eT, ea}'; done | awk '{if($1>t)t=$1; if($2>a)a=$2} END{print t, a}')
: >"$W/walls"
for k in $(seq "$K"); do
  s=$(date +%s.%N); "$KS" --grid 64 --out "$W/scene" >/dev/null 2>&1; e=$(date +%s.%N)
  echo "$s $e" | awk '{printf "%.3f\n", $2-$1}' >>"$W/walls"
done
med=$(sort -g "$W/walls" | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
min=$(sort -g "$W/walls" | head -1); max=$(sort -g "$W/walls" | tail -1)
{
  echo "# kinsolve --grid 64 (default scene), whole command, $K runs; $("$KS" --version | head -1)"
  echo "# machine: $(uname -srm), $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores; load before: $(cut -d' ' -f1 /proc/loadavg)"
  echo "# errors: max over 40 times in (0,10] and both runs, against N=96 rtol=1e-10 dirs=32"
  printf "wall_median_s\twall_min_s\twall_max_s\tmax_rel_err_T\tmax_abs_err_a2\n"
  printf "%s\t%s\t%s\t%s\t%s\n" "$med" "$min" "$max" $err
} >"$OUT/default_scene.tsv.tmp" && mv "$OUT/default_scene.tsv.tmp" "$OUT/default_scene.tsv"
cat "$OUT/default_scene.tsv"
rm -rf "$W"
