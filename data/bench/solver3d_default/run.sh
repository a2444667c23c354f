#!/bin/sh
# The default 3D scene, `kinsolve --dim 3` (alpha = 0.8, Gaussian T0 = 200
# and 10 to the steady state, both runs in parallel, one thread each): wall
# and CPU time (user + sys) of the whole command, K runs, interleaved with a
# baseline binary when one is given (ratios in the same session), plus each
# run's right-hand sides, T_st, a2_st and lambda_fit from --json.
# Usage: run.sh KINSOLVE [K] [OUTDIR] [BASELINE_KINSOLVE]
#        run.sh --plot OUTDIR   (only redraw OUTDIR/default_3d.png from its TSV)
set -eu
plot() { # wall and CPU per run, both binaries
  command -v gnuplot >/dev/null 2>&1 || return 0
  gnuplot -e "set terminal pngcairo size 900,500; set output '$1/default_3d.png.tmp';
    set datafile separator '\t'; set grid; set key outside right; set yrange [0:*]; set offsets 0.5, 0.5, 0, 0;
    set xlabel 'run (in order; baseline runs interleaved)'; set ylabel 'seconds';
    set title 'kinsolve --dim 3 (default 3D scene): wall and CPU per run';
    plot '$1/default_3d.tsv' using (\$0):(strcol(1) eq 'new' ? \$4 : 1/0) every ::1 with points pt 7 ps 1.5 title 'new, wall',
         '' using (\$0):(strcol(1) eq 'new' ? \$5 : 1/0) every ::1 with points pt 6 ps 1.5 title 'new, CPU',
         '' using (\$0):(strcol(1) eq 'baseline' ? \$4 : 1/0) every ::1 with points pt 5 ps 1.5 title 'baseline, wall',
         '' using (\$0):(strcol(1) eq 'baseline' ? \$5 : 1/0) every ::1 with points pt 4 ps 1.5 title 'baseline, CPU',
         30 with lines dt 2 title 'issue 11 target (30 s wall)'" && mv "$1/default_3d.png.tmp" "$1/default_3d.png"
}
if [ "${1:-}" = --plot ]; then plot "$2"; exit 0; fi
KS=$1; K=${2:-3}; OUT=${3:-$(dirname "$0")}; BASE=${4:-}
W=$(mktemp -d); mkdir -p "$OUT"
trap 'rm -rf "$W"' EXIT
TAB=$W/runs
printf "binary\trun\tload_before\twall_s\tcpu_s\trhs_T200\trhs_T10\tT_st_T200\tT_st_T10\ta2_st_T200\ta2_st_T10\tlambda_T200\tlambda_err_T200\tlambda_T10\tlambda_err_T10\n" >"$TAB"
one() { # one LABEL BINARY K
  load=$(cut -d' ' -f1 /proc/loadavg)
  rm -rf "$W/out"
  s=$(date +%s.%N)
  /usr/bin/time -f "%U %S" -o "$W/cpu" "$2" --dim 3 --no-plot --json --out "$W/out" >"$W/j" 2>/dev/null
  e=$(date +%s.%N)
  wall=$(echo "$s $e" | awk '{printf "%.2f", $2-$1}')
  cpu=$(awk '{printf "%.2f", $1+$2}' "$W/cpu")
  vals=$(jq -r '[.runs[0].rhs_evals, .runs[1].rhs_evals, .runs[0].T_st, .runs[1].T_st, .runs[0].a2_st, .runs[1].a2_st,
                 .runs[0].lambda_fit, .runs[0].lambda_fit_err, .runs[1].lambda_fit, .runs[1].lambda_fit_err] | map(tostring) | join("\t")' "$W/j")
  printf "%s\t%s\t%s\t%s\t%s\t%s\n" "$1" "$3" "$load" "$wall" "$cpu" "$vals" >>"$TAB"
  echo "$1 run $3: wall $wall s, CPU $cpu s (load $load)" >&2
}
for k in $(seq "$K"); do
  one new "$KS" "$k"
  [ -n "$BASE" ] && one baseline "$BASE" "$k"
done
med() { awk -F'\t' -v b="$1" -v c="$2" '$1 == b {print $c}' "$TAB" | sort -g | awk '{a[NR]=$1} END{if (NR) print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
{
  echo "# kinsolve --dim 3 --no-plot --json (default 3D scene), $K runs per binary, interleaved; new: $("$KS" --version | head -1)"
  echo "# machine: $(uname -srm), $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), $(nproc) cores, shared; load at the end $(cut -d' ' -f1 /proc/loadavg)"
  echo "# medians: new wall $(med new 4) s, CPU $(med new 5) s${BASE:+; baseline wall $(med baseline 4) s, CPU $(med baseline 5) s}"
  cat "$TAB"
} >"$OUT/default_3d.tsv.tmp" && mv "$OUT/default_3d.tsv.tmp" "$OUT/default_3d.tsv"
cat "$OUT/default_3d.tsv"
plot "$OUT"
