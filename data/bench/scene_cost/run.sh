#!/bin/sh
# A scene pays only for what it asks (issue 7): wall time of the fig2 scene
# (alpha = 0.8, T0 = 200 and 10, solver grid 48) as modules, observables and
# outputs are added; median of K runs each.  Usage: run.sh KINSOLVE [K] [OUTDIR]
set -eu
KS=$1; K=${2:-5}; OUT=${3:-$(dirname "$0")}
W=$(mktemp -d)
base="--set solver.grid=48 --set figure=none --set modules=solver --set observables=none"
med() { sort -g | awk '{a[NR]=$1} END{print (NR%2)? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
row() { # label, extra --set arguments
  label=$1; shift
  : >"$W/t"
  for k in $(seq "$K"); do
    s=$(date +%s.%N); "$KS" scene fig2 $base "$@" --out "$W/o" >/dev/null 2>&1; e=$(date +%s.%N)
    echo "$s $e" | awk '{printf "%.3f\n", $2-$1}' >>"$W/t"
    rm -rf "$W/o"
  done
  printf "%s\t%s\t%s\n" "$label" "$(med <"$W/t")" "$(echo "$@" | sed 's/--set //g')"
}
{
  echo "# kinsolve scene fig2 with $base; median of $K runs; $("$KS" --version | head -1)"
  echo "# machine: $(uname -srm), $(nproc) cores; load before: $(cut -d' ' -f1 /proc/loadavg)"
  printf "case\twall_median_s\textra_keys\n"
  row "T(t) only"
  row "+ a2, a3" --set observables=a2,a3
  row "+ snapshots" --set observables=a2,a3,snapshots
  row "+ Sonine and figure" --set observables=a2,a3 --set modules=solver,sonine --set figure=temperature
  row "+ DSMC 1000 x 200" --set observables=a2,a3 --set modules=solver,sonine,dsmc --set figure=temperature --set dsmc.runs=200
} >"$OUT/scene_cost.tsv.tmp" && mv "$OUT/scene_cost.tsv.tmp" "$OUT/scene_cost.tsv"
cat "$OUT/scene_cost.tsv"
rm -rf "$W"
