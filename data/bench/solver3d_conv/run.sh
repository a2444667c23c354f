#!/bin/sh
# 3D work-precision table (issue 11 item 4): the default 3D scene
# (kinsolve --dim 3: alpha = 0.8, Gaussian T0 = 200 and 10, both runs in
# parallel on 2 threads) at 40 times t = 0.1 .. 4 (the cooling transient
# from T = 200 to within 3e-4 of T_st, and the heating branch), for several
# (N, rtol) against an N = 64, rtol = 1e-9, lr_tol = 1e-7 reference (made
# with the session-4 defaults: absorber rate 1, BDF order 5, atol 1e-12), the
# rows at today's 3D defaults (absorber 20, order 3, atol 1e-10).  The table
# of session 4 (rate 1, order 5, atol 1e-12) is solver3d_conv_session4.tsv.
# Columns: the max relative T(t) error and the max absolute a2(t) error over
# the 40 times (per branch and the max of both), CVODE right-hand sides and
# the wall and CPU (user + sys, both threads) time of the whole command
# (medians of K runs; on a shared machine the CPU time is the fairer cost).
# Usage: run.sh KINSOLVE [K] [OUTDIR] [REFDIR]  (REFDIR: reuse a reference run,
# e.g. the committed ref_N64/: wall 1393 s, CPU 412 s on the shared machine)
set -eu
KS=$1; K=${2:-1}; OUT=${3:-$(dirname "$0")}; REF=${4:-}
W=$(mktemp -d)
TIMES=$(awk 'BEGIN{for(k=1;k<=40;k++) printf "%s%g", (k>1?",":""), 0.1*k}')
load0=$(cut -d' ' -f1 /proc/loadavg)
if [ -z "$REF" ]; then
  REF=$W/ref
  s=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$W/cpu" "$KS" --dim 3 --grid 64 --rtol 1e-9 --atol 1e-12 --lr-tol 1e-7 --times "$TIMES" --out "$REF" --no-plot --json >"$W/ref.json" 2>/dev/null
  e=$(date +%s.%N)
  refwall=$(echo "$s $e" | awk '{printf "%.1f s, CPU", $2-$1}')" $(awk '{printf "%.1f s", $1+$2}' "$W/cpu")"
else
  refwall="from $REF"
fi
# N rtol [extra options]
ROWS=${ROWS:-'24 1e-7
32 1e-7
40 1e-8
40 1e-7
40 1e-6
48 1e-7'}
printf "N\tdirs\trtol\tlr_tol\twall_median_s\tcpu_median_s\trhs_T200\trhs_T10\terrT_T200\terrT_T10\terra2_T200\terra2_T10\tmax_rel_err_T\tmax_abs_err_a2\n" >"$W/table"
echo "$ROWS" | while read -r n rtol; do
  : >"$W/walls"
  for k in $(seq "$K"); do
    rm -rf "$W/run"
    s=$(date +%s.%N)
    /usr/bin/time -f "%U %S" -o "$W/cpu" "$KS" --dim 3 --grid "$n" --rtol "$rtol" --times "$TIMES" --out "$W/run" --no-plot --json >"$W/run.json" 2>/dev/null
    e=$(date +%s.%N)
    echo "$s $e" | awk '{printf "%.3f\n", $2-$1}' >>"$W/walls"
    awk '{printf "%.2f\n", $1+$2}' "$W/cpu" >>"$W/cpus"
  done
  med=$(sort -g "$W/walls" | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
  min=$(sort -g "$W/cpus" | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}')
  : >"$W/cpus"
  rhs=$(jq -r '[.runs[].rhs_evals] | map(tostring) | join(" ")' "$W/run.json")
  err=$(for i in 0 1; do paste "$W/run/run_$i.tsv" "$REF/run_$i.tsv" | awk -F'\t' -v n=13 '
    !/^#/ && $1 != "t" && $1 > 0 {e=$3/$(n+3)-1; if(e<0)e=-e; if(e>eT)eT=e; a=$5-$(n+5); if(a<0)a=-a; if(a>ea)ea=a}
    END{printf "%.3g %.3g\n", eT, ea}'; done | awk '{t[NR]=$1; a[NR]=$2} END{
      mt = t[1] > t[2] ? t[1] : t[2]; ma = a[1] > a[2] ? a[1] : a[2];
      printf "%s\t%s\t%s\t%s\t%s\t%s", t[1], t[2], a[1], a[2], mt, ma}')
  printf "%s\t32\t%s\t1e-6\t%s\t%s\t%s\t%s\n" "$n" "$rtol" "$med" "$min" "$(echo $rhs | tr ' ' '\t')" "$err" >>"$W/table"
  echo "N=$n rtol=$rtol: wall $med s, $err" >&2
done
{
  echo "# kinsolve --dim 3 (default 3D scene: alpha=0.8, T0=200,10, 32 offset directions, symmetry auto, absorber 20, BDF order <= 3, atol 1e-10) --times 0.1..4 (40 times); K=$K runs per row; $("$KS" --version | head -1)"
  echo "# reference: --grid 64 --rtol 1e-9 --lr-tol 1e-7 (wall $refwall); errors: max over the 40 times, relative in T, absolute in a2"
  echo "# machine: $(uname -srm), $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores, shared (load at start $load0, at end $(cut -d' ' -f1 /proc/loadavg))"
  cat "$W/table"
} >"$OUT/solver3d_conv.tsv.tmp" && mv "$OUT/solver3d_conv.tsv.tmp" "$OUT/solver3d_conv.tsv"
cat "$OUT/solver3d_conv.tsv"
if command -v gnuplot >/dev/null 2>&1; then
  gnuplot -e "set terminal pngcairo size 800,560; set output '$OUT/solver3d_conv.png.tmp';
    set logscale xy; set grid; set key top right; set xlabel 'CPU time of kinsolve --dim 3 to t = 4 (s, user + sys, 2 threads, shared machine)';
    set ylabel 'max error over t in (0, 4] vs N = 64'; set title '3D work-precision, alpha = 0.8, T0 = 200 and 10 (N = 24..48; at N = 40 rtol 1e-6..1e-8)';
    plot '$OUT/solver3d_conv.tsv' every ::1 using 6:13 with points pt 7 ps 1.5 title 'relative T(t) error',
         '' every ::1 using 6:14 with points pt 5 ps 1.5 title 'absolute a_2(t) error',
         '' every ::1 using 6:13:(stringcolumn(3) eq '1e-7' ? sprintf('N = %d', \$1) : '') with labels offset 0,-1.2 font ',9' notitle" \
    && mv "$OUT/solver3d_conv.png.tmp" "$OUT/solver3d_conv.png"
fi
rm -rf "$W"
