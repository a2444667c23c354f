#!/usr/bin/env bash
# Strong scaling of the distributed 3D solver (docs/mpi.md): one run of
# `kinsolve solve --dim 3` at N = 32 (bigauss:1.4,1.0,0.6 at T0 = 3, the
# reflection group, rows every 0.25 in s to s = 1) on the serial solver (the
# MPI binary without mpirun, 1 thread), on the distributed solver with 1 rank
# (--distributed) and with 2 ranks, in mpirun's one session (dist2) and, for
# comparison, each rank in its own session (dist2own: setsid, as each rank
# would have its own node; the kernel's autogroup scheduler gives one CPU
# share per session, docs/mpi.md), alternating within each repeat.  Wall and CPU come from the run's --json (rank 0's
# MPI_Wtime and CPU over the run, the CPU of all ranks summed) and from
# /usr/bin/time around the whole command; the communication share from
# MPI_Wtime around the solver's reductions and the FFTW-MPI transforms, and a
# bare transpose (ks_par_comm, ks_par.h).
#   data/bench/mpi/run_solve.sh [KINSOLVE_MPI [MPIRUN [REPEATS [GRID]]]]
# Defaults: build-mpi/kinsolve, mpirun, 3, 32.  REPEATS = 0: only the summary
# and the figure from an existing runs file.  Writes solve_runs.tsv (every
# run), solve_scaling.tsv (medians, ratios) and solve_scaling.png here.
# Needs jq and gnuplot.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cd "$here/../../.."
KS=${1:-build-mpi/kinsolve}
MPIRUN=${2:-mpirun}
REP=${3:-3}
N=${4:-32}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
args=(solve --dim 3 --grid "$N" --T0 3 --init bigauss:1.4,1.0,0.6 --ds 0.25 --smax 1 --no-plot --quiet --json)
runs="$here/solve_runs.tsv"
header() {
  {
    echo "# kinsolve distributed 3D solver, strong scaling, $(date -u +%Y-%m-%d); $($KS --version | head -1)"
    echo "# $(nproc) cores shared with other jobs; one thread per rank; variants alternate; dist2: one session (mpirun's), dist2own: setsid per rank; sched_autogroup_enabled $(cat /proc/sys/kernel/sched_autogroup_enabled 2>/dev/null || echo '?')"
    echo "# command: [mpirun --allow-run-as-root --oversubscribe -np K] kinsolve ${args[*]} [--threads 1 | --distributed]"
    echo "# run_s, cpu0_s: rank 0's wall (MPI_Wtime) and CPU over the run; cpu_all_s: CPU summed over the ranks"
    echo "#   (serial: the whole command's, from /usr/bin/time); elapsed_s, time_cpu_s: /usr/bin/time of the whole"
    echo "#   command (mpirun + start-up + planning + run; CPU of mpirun's children); reduce_s: rank 0 in the"
    echo "#   solver's MPI_Allreduce/MPI_Bcast (reduce_n of them); drift_s, op_tr_s: rank 0 inside the FFTW-MPI"
    echo "#   transforms of the drift and the collision operator (local FFTs + transposes + waiting); op_ex_s,"
    echo "#   op_wait_s: the operator's other exchanges and the barrier before them; transforms: distributed"
    echo "#   transforms in the run; transpose_ms: one bare FFTW-MPI transpose of the grid's modes (median of 7);"
    echo "#   not timed: the reductions inside CVODE's vector operations; load1: 1-minute load before the run"
    printf 'variant\tranks\trepeat\trun_s\tcpu0_s\tcpu_all_s\telapsed_s\ttime_cpu_s\treduce_s\treduce_n\tdrift_s\top_tr_s\top_ex_s\top_wait_s\ttransforms\ttranspose_ms\trhs\tT_end\tload1\n'
  } > "$runs"
}
one() { # one VARIANT REPEAT   (serial | dist1 | dist2)
  local v=$1 rep=$2 load rc=0 np=1
  load=$(cut -d' ' -f1 /proc/loadavg)
  case $v in
    serial) /usr/bin/time -f '%e %U %S' -o "$tmp/time" "$KS" "${args[@]}" --threads 1 --out "$tmp/o" > "$tmp/json" 2> "$tmp/err" || rc=$? ;;
    dist1) /usr/bin/time -f '%e %U %S' -o "$tmp/time" "$MPIRUN" --allow-run-as-root --oversubscribe -np 1 "$KS" "${args[@]}" \
             --distributed --out "$tmp/o" > "$tmp/json" 2> "$tmp/err" || rc=$? ;;
    dist2) np=2
           /usr/bin/time -f '%e %U %S' -o "$tmp/time" "$MPIRUN" --allow-run-as-root --oversubscribe -np 2 "$KS" "${args[@]}" \
             --out "$tmp/o" > "$tmp/json" 2> "$tmp/err" || rc=$? ;;
    dist2own) np=2 # each rank in its own session (setsid; --wait: mpirun must not see the rank end early)
           /usr/bin/time -f '%e %U %S' -o "$tmp/time" "$MPIRUN" --allow-run-as-root --oversubscribe -np 2 setsid --wait \
             "$KS" "${args[@]}" --out "$tmp/o" > "$tmp/json" 2> "$tmp/err" || rc=$? ;;
  esac
  if [ "$rc" -ne 0 ]; then
    echo "# run failed: $v repeat $rep: status $rc: $(head -c 300 "$tmp/err" | tr '\n' ' ')" | tee -a "$runs" >&2
    return 0
  fi
  read -r el us sy < "$tmp/time"
  local tc
  tc=$(awk -v u="$us" -v s="$sy" 'BEGIN{printf "%.2f", u + s}')
  jq -r --arg v "$v" --arg np "$np" --arg r "$rep" --arg el "$el" --arg tc "$tc" --arg l "$load" \
    '[$v, $np, $r, (.mpi_run_wall_s // .runs[0].wall_s), (.mpi_run_cpu_s // ($tc|tonumber)),
      (.mpi_run_cpu_all_ranks_s // ($tc|tonumber)), $el, $tc, (.mpi_reduce_s // 0), (.mpi_reduce_count // 0),
      (.mpi_drift_transform_s // 0), (.mpi_operator_transform_s // 0), (.mpi_operator_exchange_s // 0),
      (.mpi_operator_wait_s // 0), (.mpi_transforms // 0), ((.mpi_transpose_s // 0) * 1000), .runs[0].rhs_evals,
      .runs[0].T_st, $l] | @tsv' "$tmp/json" >> "$runs"
  tail -1 "$runs" >&2
}
if [ "$REP" -gt 0 ]; then
  header
  for r in $(seq 1 "$REP"); do
    for v in serial dist1 dist2 dist2own; do one "$v" "$r"; done
  done
fi

sum="$here/solve_scaling.tsv"
med() { # med VARIANT COLUMN
  awk -F'\t' -v v="$1" -v k="$2" '!/^#/ && $1 == v {print $k}' "$runs" | sort -g |
    awk '{a[NR]=$1} END{if (NR) print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2); else print "nan"}'
}
{
  echo "# medians of solve_runs.tsv (made by run_solve.sh); the machine's load average per run: load1 there"
  echo "# speedup = median run_s of the distributed solver on 1 rank / this variant's; vs_serial = serial run_s / this"
  echo "# transform_share = (drift_s + op_tr_s) / run_s (transforms incl. local FFTs and waiting);"
  echo "# transpose_share = transforms x transpose_ms / run_s (the bare transposes: the data movement alone);"
  echo "# reduce_share = (reduce_s + op_ex_s) / run_s"
  printf 'variant\tranks\truns\trun_s\tcpu0_s\tcpu_all_s\telapsed_s\ttransform_share\ttranspose_share\treduce_share\tspeedup\tvs_serial\n'
  d1=$(med dist1 4)
  s1=$(med serial 4)
  for v in serial dist1 dist2 dist2own; do
    n=$(awk -F'\t' -v v="$v" '!/^#/ && $1 == v' "$runs" | wc -l)
    [ "$n" -gt 0 ] || continue
    awk -v v="$v" -v np="$(med "$v" 2)" -v n="$n" -v w="$(med "$v" 4)" -v c0="$(med "$v" 5)" -v ca="$(med "$v" 6)" \
        -v el="$(med "$v" 7)" -v dr="$(med "$v" 11)" -v tr="$(med "$v" 12)" -v ex="$(med "$v" 13)" \
        -v rs="$(med "$v" 9)" -v tf="$(med "$v" 15)" -v tp="$(med "$v" 16)" -v d1="$d1" -v s1="$s1" 'BEGIN{
      printf "%s\t%d\t%d\t%.2f\t%.2f\t%.2f\t%.2f\t%.3f\t%.4f\t%.4f\t%s\t%.3f\n", v, np, n, w, c0, ca, el,
        (v == "serial" ? 0 : (dr + tr) / w), (np > 1 ? tf * tp / 1000 / w : 0), (v == "serial" ? 0 : (rs + ex) / w),
        (v == "serial" ? "nan" : sprintf("%.3f", d1 / w)), s1 / w}'
  done
} > "$sum"
cat "$sum" >&2
load=$(awk -F'\t' '!/^#/ && $1 != "variant" {print $19}' "$runs" | sort -g | awk '{a[NR]=$1} END{printf "%s-%s", a[1], a[NR]}')
gnuplot <<GP
set terminal pngcairo noenhanced size 1000,600 font 'Sans,11'
set output '$here/solve_scaling.png'
set title "solve --dim 3 --grid $N to s = 1, medians of runs\nshared 2-core machine, load average $load"
set datafile columnheaders
set style data histograms
set style histogram clustered gap 2
set style fill solid 0.8 border -1
set ylabel 'seconds'
set yrange [0:*]
set key inside left top box
set grid ytics
f = '$sum'
plot f using 4:xtic(strcol(1).' ('.strcol(2).' rank)') title 'wall of the run (rank 0)', \
     f using 6 title 'CPU, all ranks', \
     f using (\$4*\$8) title 'in distributed transforms (rank 0)'
GP
echo "wrote $runs, $sum, $here/solve_scaling.png" >&2
