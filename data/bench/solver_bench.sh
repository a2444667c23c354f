#!/bin/sh
# Run-time-against-error table of the default scene (d = 2, alpha = 0.8,
# Gaussian T0 = 200 and 10) over grid x rtol, against an N = 96,
# rtol = 1e-10 reference, on a common grid of physical times (t <= TMAX).
# Usage: data/bench/solver_bench.sh [KINSOLVE] [OUTDIR]   (from the repo root;
# env GRIDS, RTOLS, METHODS select the table).  L = sqrt(N) (solver default).
# Writes data/bench/solver_bench.tsv.  Timings depend on machine load.
set -eu
KS=${1:-build/kinsolve}
OUT=${2:-bench_solver_out}
TMAX=12
NOUT=60
METHODS=${METHODS:-"bdf adams"}
GRIDS=${GRIDS:-"32 48 64"}
RTOLS=${RTOLS:-"1e-6 1e-7 1e-8"}
TSV=data/bench/solver_bench.tsv
mkdir -p "$OUT"
run() { # name grid rtol method
  "$KS" --grid "$2" --rtol "$3" --method "$4" --tmax $TMAX --nout $NOUT --no-plot \
        --out "$OUT/$1" --json 2>/dev/null > "$OUT/$1.json"
}
[ -f "$OUT/ref/run_0.tsv" ] || run ref 96 1e-10 bdf
maxerr() { # file_a file_b column -> max relative (T) or absolute (a2) difference
  awk -v col="$3" -v rel="$4" 'FNR==1{f++} /^#/||/^t/{next} f==1{a[FNR]=$col; next}
       (FNR in a){d=$col-a[FNR]; if(d<0)d=-d; if(rel)d/=a[FNR]; if(d>m)m=d} END{printf "%.3e", m}' "$1" "$2"
}
{
  printf '# kinsolve default scene (d=2 alpha=0.8 T0=200,10), t <= %s, %s rows; reference N=96 rtol=1e-10 bdf\n' $TMAX $NOUT
  printf '# machine: %s cores, load at start: %s (shared machine: timings noisy)\n' "$(nproc)" "$(cut -d' ' -f1-3 /proc/loadavg)"
  printf 'method\tgrid\trtol\twall_s\trhs_evals\tmax_rel_err_T\tmax_abs_err_a2\n'
  for m in $METHODS; do for g in $GRIDS; do for r in $RTOLS; do
    n="${m}_${g}_${r}"
    run "$n" "$g" "$r" "$m" || true
    w=$(grep -o '"wall_s": *[0-9.e+-]*' "$OUT/$n.json" | awk -F: '{s+=$2} END{printf "%.3f", s}')
    e=$(grep -o '"rhs_evals": *[0-9]*' "$OUT/$n.json" | awk -F: '{s+=$2} END{print s}')
    eT=$( (maxerr "$OUT/ref/run_0.tsv" "$OUT/$n/run_0.tsv" 3 1; echo; maxerr "$OUT/ref/run_1.tsv" "$OUT/$n/run_1.tsv" 3 1) | sort -g | tail -1)
    ea=$( (maxerr "$OUT/ref/run_0.tsv" "$OUT/$n/run_0.tsv" 5 0; echo; maxerr "$OUT/ref/run_1.tsv" "$OUT/$n/run_1.tsv" 5 0) | sort -g | tail -1)
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$m" "$g" "$r" "$w" "$e" "$eT" "$ea"
  done; done; done
} > "$TSV.tmp" && mv "$TSV.tmp" "$TSV"
cat "$TSV"
