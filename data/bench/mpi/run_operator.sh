#!/usr/bin/env bash
# Strong scaling of the distributed 3D collision operator (docs/mpi.md):
# one apply at N = 64 (offset directions, 32 asked, 2 fundamental, rank 11),
# 1 and 2 ranks, both splits (slabs: FFTW-MPI transforms; items: gain items
# over the ranks), ranks in one session or each in its own (setsid; the
# kernel's autogroup scheduler gives one CPU share per session), and the
# serial build's operator as reference.  All variants alternate within each
# repeat (the machine's load is shared by all); each run times 5 applies
# (median, the slowest rank's time per apply).
#   data/bench/mpi/run_operator.sh [KINSOLVE_MPI [KINSOLVE_SERIAL [MPIRUN [REPEATS]]]]
# Defaults: build-mpi/kinsolve, build/kinsolve ("-" skips it), mpirun, 5.
# REPEATS = 0: only the summary of an existing runs file.  Writes
# operator_runs.tsv (every run), operator_scaling.tsv (medians, speed-up)
# and operator_scaling.png into this folder.  Needs jq and gnuplot.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cd "$here/../../.."
KS=${1:-build-mpi/kinsolve}
KSS=${2:-build/kinsolve}
MPIRUN=${3:-mpirun}
REP=${4:-5}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
op_args=(operator --dim 3 --grid 64 --dir-set offset --dirs 32 --lr-tol 1e-6 --threads 1 --repeat 5 --json)
runs="$here/operator_runs.tsv"
header() {
{
  echo "# kinsolve distributed 3D operator, strong scaling, $(date -u +%Y-%m-%d); $($KS --version | head -1)"
  echo "# $(nproc) cores shared with other jobs; one thread per rank; all variants alternate; sched_autogroup_enabled $(cat /proc/sys/kernel/sched_autogroup_enabled 2>/dev/null || echo '?')"
  echo "# command: [mpirun --allow-run-as-root --oversubscribe -np K [setsid]] kinsolve ${op_args[*]} [--mpi-split S]"
  echo "# ms: median over 5 applies of the slowest rank's wall time per apply (MPI_Wtime, barrier before each);"
  echo "#   cpu_ms: the same for CPU time (includes MPI's busy waiting); tr_ms: rank 0 inside the fftw_execute calls"
  echo "#   of the MPI plans (local FFTs + transposes + waiting for the other rank); ex_ms: rank 0 in the other"
  echo "#   exchanges (gathers, MPI_Allreduce; after a barrier); wait_ms: rank 0 at that barrier (items: load imbalance);"
  echo "#   transpose_ms: one bare FFTW-MPI transpose of the 64x64x33 complex"
  echo "#   array (median of 7); tr_ms and ex_ms are medians over the 5 applies as well"
  echo "#   load1: 1-minute load average before the run; M2: the moment, the same in every variant"
  printf 'variant\tsplit\tsession\tranks\trepeat\tms\tcpu_ms\ttr_ms\tex_ms\twait_ms\ttranspose_ms\tffts\tM2\tload1\n'
} > "$runs"
}
one() { # one SPLIT SESSION NP REPEAT   (SPLIT serial: the serial build)
  local split=$1 ses=$2 np=$3 rep=$4 load pre=()
  load=$(cut -d' ' -f1 /proc/loadavg)
  [ "$ses" = own ] && pre=(setsid --wait) # --wait: setsid may fork, and mpirun must not see the rank end early
  local rc=0
  if [ "$split" = serial ]; then
    "$KSS" "${op_args[@]}" > "$tmp/json" 2> "$tmp/err" || rc=$?
  else
    "$MPIRUN" --allow-run-as-root --oversubscribe -np "$np" "${pre[@]}" "$KS" "${op_args[@]}" \
      --mpi-split "$split" > "$tmp/json" 2> "$tmp/err" || rc=$?
  fi
  if [ "$rc" -ne 0 ]; then # recorded as a failed run, not a time
    echo "# run failed: $split $ses $np repeat $rep: status $rc: $(head -c 300 "$tmp/err" | tr '\n' ' ')" | tee -a "$runs" >&2
    return 0
  fi
  jq -r --arg v "$split-$ses-$np" --arg s "$split" --arg ses "$ses" --arg np "$np" --arg r "$rep" --arg l "$load" \
    '[$v, $s, $ses, $np, $r, .ms_per_apply, .cpu_ms_per_apply, (.mpi_transform_ms_per_apply // 0),
      (.mpi_exchange_ms_per_apply // 0), (.mpi_wait_ms_per_apply // 0), (.mpi_transpose_ms // 0), .ffts_per_apply,
      .M2, $l] | @tsv' \
    "$tmp/json" >> "$runs"
  tail -1 "$runs" >&2
}
if [ "$REP" -gt 0 ]; then
  header
  for r in $(seq 1 "$REP"); do
    [ "$KSS" != - ] && one serial one 1 "$r"
    for ses in one own; do
      for split in slabs items; do one "$split" "$ses" 1 "$r"; one "$split" "$ses" 2 "$r"; done
    done
  done
fi

# medians per variant; speed-up = median ms(1 rank) / median ms(2 ranks) of the same split and session
sum="$here/operator_scaling.tsv"
{
  echo "# medians of operator_runs.tsv (made by run_operator.sh); the machine's load average per run: load1 there"
  echo "# runs: the successful runs (failed ones are # lines in the runs file)"
  echo "# tr_share = tr_ms/ms; transpose_share = ffts x transpose_ms / ms (the bare transposes, a lower bound"
  echo "#   of the communication in the slab transforms); ex_share = ex_ms/ms; speedup vs 1 rank of the same variant"
  printf 'split\tsession\tranks\truns\tms\tcpu_ms\ttr_ms\tex_ms\twait_ms\ttranspose_ms\ttr_share\ttranspose_share\tex_share\twait_share\tspeedup\tspeedup_vs_serial\n'
  med() { # med SPLIT SESSION NP COLUMN
    awk -F'\t' -v s="$1" -v e="$2" -v n="$3" -v k="$4" '!/^#/ && $1 != "variant" && $2==s && $3==e && $4==n {print $k}' "$runs" |
      sort -g | awk '{a[NR]=$1} END{if (NR) print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2); else print "nan"}'
  }
  ser=$(med serial one 1 6)
  for ses in one own; do
    for split in slabs items; do
      m1=$(med "$split" "$ses" 1 6)
      for np in 1 2; do
        n=$(awk -F'\t' -v s="$split" -v e="$ses" -v n="$np" '!/^#/ && $2==s && $3==e && $4==n' "$runs" | wc -l)
        m=$(med "$split" "$ses" "$np" 6); c=$(med "$split" "$ses" "$np" 7); tr=$(med "$split" "$ses" "$np" 8)
        ex=$(med "$split" "$ses" "$np" 9); wt=$(med "$split" "$ses" "$np" 10); tp=$(med "$split" "$ses" "$np" 11)
        ff=$(med "$split" "$ses" "$np" 12)
        awk -v s="$split" -v e="$ses" -v np="$np" -v n="$n" -v m="$m" -v c="$c" -v tr="$tr" -v ex="$ex" -v tp="$tp" \
            -v wt="$wt" -v ff="$ff" -v m1="$m1" -v ser="$ser" 'BEGIN{
          printf "%s\t%s\t%d\t%d\t%.2f\t%.2f\t%.2f\t%.3f\t%.3f\t%.4f\t%.3f\t%.4f\t%.4f\t%.4f\t%.3f\t%s\n", s, e, np, n, m, c, tr,
            ex, wt, tp, tr/m, (np > 1 ? ff*tp/m : 0), ex/m, wt/m, m1/m, (ser == "nan" ? "nan" : sprintf("%.3f", ser/m))}'
      done
    done
  done
  [ "$ser" != nan ] && printf 'serial\tone\t1\t%d\t%.2f\t%.2f\t0\t0\t0\t0\t0\t0\t0\t0\t1\t1\n' \
    "$(awk -F'\t' '$2=="serial"' "$runs" | wc -l)" "$ser" "$(med serial one 1 7)"
} > "$sum"
cat "$sum" >&2
load=$(awk -F'\t' '!/^#/ && $1 != "variant" {print $14}' "$runs" | sort -g | awk '{a[NR]=$1} END{printf "%s-%s", a[1], a[NR]}')
gnuplot <<GP
set terminal pngcairo noenhanced size 1000,600 font 'Sans,11'
set output '$here/operator_scaling.png'
set title "kinsolve distributed 3D collision operator, one N = 64 apply (medians of runs)\nshared 2-core machine, load average $load during the runs"
set xlabel 'MPI ranks (1 thread each)'
set ylabel 'wall ms per apply (slowest rank)'
set xrange [0.7:2.3]
set xtics 1
set yrange [0:*]
set key outside right top box
set grid
f = '$sum'
plot f using (strcol(1) eq 'slabs' && strcol(2) eq 'one' ? \$3 : 1/0):5 with linespoints pt 7 ps 1.4 lw 2 title 'slabs, one session', \
     f using (strcol(1) eq 'items' && strcol(2) eq 'one' ? \$3 : 1/0):5 with linespoints pt 5 ps 1.4 lw 2 title 'items, one session', \
     f using (strcol(1) eq 'slabs' && strcol(2) eq 'own' ? \$3 : 1/0):5 with linespoints pt 6 ps 1.4 lw 2 dt 2 title 'slabs, own sessions (setsid)', \
     f using (strcol(1) eq 'items' && strcol(2) eq 'own' ? \$3 : 1/0):5 with linespoints pt 4 ps 1.4 lw 2 dt 2 title 'items, own sessions (setsid)', \
     f using (strcol(1) eq 'serial' ? 0.7 : 1/0):5:(1.6):(0) with vectors nohead lw 2 lc rgb 'gray40' title 'serial build, 1 process'
GP
echo "wrote $runs, $sum, $here/operator_scaling.png" >&2
