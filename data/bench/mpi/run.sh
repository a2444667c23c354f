#!/usr/bin/env bash
# Strong scaling of the MPI build with 1 and 2 ranks (docs/mpi.md): a DSMC
# ensemble and a 16-point alpha table, each rank with one OpenMP thread.
# Runs of 1 and 2 ranks alternate (the machine's load is shared by both);
# every run is repeated and the medians are reported.
#   data/bench/mpi/run.sh [KINSOLVE [MPIRUN [REPEATS_DSMC [REPEATS_TABLE [setsid]]]]]
# With "setsid" every rank (also the single one) starts in its own session:
# with the kernel's autogroup scheduling (sched_autogroup_enabled = 1) all
# processes of one session share one CPU share, so on a loaded machine two
# ranks of one session get no more CPU than one; in separate sessions each
# rank gets its own share, as on separate nodes.  Output files then end in
# _setsid.
# KINSOLVE defaults to build-mpi/kinsolve (BUILD_DIR=build-mpi
# CMAKE_ARGS=-DKS_MPI=ON tools/setup.sh).  Writes scaling_runs.tsv (every
# run), scaling.tsv (medians, speed-up, communication share) and
# scaling.png into this folder.  Needs jq and gnuplot.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cd "$here/../../.."
KS=${1:-build-mpi/kinsolve}
MPIRUN=${2:-mpirun}
RD=${3:-5}
RT=${4:-3}
SS=${5:-}
sfx=""; pre=()
if [ "$SS" = setsid ]; then sfx=_setsid; pre=(setsid); fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
alphas=0.5,0.532,0.564,0.596,0.628,0.66,0.692,0.724,0.756,0.788,0.82,0.852,0.884,0.916,0.948,0.98
dsmc_args=(dsmc --particles 1000 --runs 400 --tmax 4 --nout 40 --seed 1 --threads 1 --quiet --json)
table_args=(table --alphas "$alphas" --grid 32 --particles 300 --runs 40 --batches 4 --threads 1 --quiet)
runs="$here/scaling_runs$sfx.tsv"
header() {
{
  echo "# kinsolve MPI strong scaling, $(date -u +%Y-%m-%d); $($KS --version | head -1)"
  echo "# $(nproc) cores; one OpenMP thread per rank; 1- and 2-rank runs alternate; sched_autogroup_enabled $(cat /proc/sys/kernel/sched_autogroup_enabled 2>/dev/null || echo '?'); ranks ${SS:-in one session}"
  echo "# dsmc: ${dsmc_args[*]}"
  echo "# table: ${table_args[*]}"
  echo "# wall_s: mpirun start to end (MPI start-up included); inner_s: rank 0's own time (dsmc: ks_dsmc_run;"
  echo "#   table: MPI_Init to MPI_Finalize); comm_s: rank 0 in MPI_Allgatherv/MPI_Allreduce of the data;"
  echo "#   wait_s: rank 0 at the barrier before each exchange (load imbalance); cpu_s: user+sys of all ranks;"
  echo "#   load1: 1-minute load average before the run (the machine is shared)"
  printf 'case\tranks\trepeat\twall_s\tinner_s\tcomm_s\twait_s\tcpu_s\tload1\n'
} > "$runs"
}
one() { # one CASE NP REPEAT
  local c=$1 np=$2 rep=$3 load t0 t1 inner comm wait cpu
  load=$(cut -d' ' -f1 /proc/loadavg)
  rm -rf "$tmp/out"
  t0=$(date +%s.%N)
  if [ "$c" = dsmc ]; then
    /usr/bin/time -f '%U %S' -o "$tmp/time" "$MPIRUN" --allow-run-as-root --oversubscribe -np "$np" \
      "${pre[@]}" "$KS" "${dsmc_args[@]}" --out "$tmp/out" > "$tmp/json" 2> "$tmp/err"
  else
    /usr/bin/time -f '%U %S' -o "$tmp/time" "$MPIRUN" --allow-run-as-root --oversubscribe -np "$np" \
      "${pre[@]}" "$KS" "${table_args[@]}" --out "$tmp/out" > /dev/null 2> "$tmp/err"
  fi
  t1=$(date +%s.%N)
  cpu=$(awk '{print $1 + $2}' "$tmp/time")
  [ -n "$SS" ] && cpu=nan # setsid may fork: the ranks' CPU time escapes /usr/bin/time
  if [ "$c" = dsmc ]; then
    inner=$(jq .wall_seconds "$tmp/json"); comm=$(jq .mpi_comm_seconds "$tmp/json"); wait=$(jq .mpi_wait_seconds "$tmp/json")
  elif [ "$np" -gt 1 ]; then
    read -r inner comm wait < <(sed -n 's/^kinsolve: MPI .* rank 0 wall \([0-9.]*\) s, exchanges \([0-9.]*\) s, waiting for other ranks \([0-9.]*\) s$/\1 \2 \3/p' "$tmp/err")
  else
    inner=$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b - a}'); comm=0; wait=0
  fi
  printf '%s\t%d\t%d\t%.3f\t%.3f\t%.5f\t%.4f\t%.2f\t%s\n' "$c" "$np" "$rep" \
    "$(awk -v a="$t0" -v b="$t1" 'BEGIN{print b - a}')" "$inner" "$comm" "$wait" "$cpu" "$load" >> "$runs"
  tail -1 "$runs" >&2
}
# REPEATS_DSMC = REPEATS_TABLE = 0: only the summary of an existing runs file
if [ "$RD" -gt 0 ] || [ "$RT" -gt 0 ]; then
  header
  for r in $(seq 1 "$RD"); do one dsmc 1 "$r"; one dsmc 2 "$r"; done
  for r in $(seq 1 "$RT"); do one table 1 "$r"; one table 2 "$r"; done
fi

# medians; speed-up = median wall(1) / median wall(2); comm share = comm_s / inner_s
sum="$here/scaling$sfx.tsv"
{
  echo "# medians of scaling_runs.tsv (made by run.sh); speedup and efficiency from wall_s; the machine's load average per run: load1 in the runs file"
  printf 'case\tranks\trepeats\twall_s\tinner_s\tcomm_s\twait_s\tcomm_share\twait_share\tcpu_s\tspeedup\tefficiency\n'
  for c in $(grep -v '^#' "$runs" | awk -F'\t' 'NR > 1 {print $1}' | sort -u); do
    w1=""
    for np in 1 2; do
      med() { grep -v '^#' "$runs" | awk -F'\t' -v c="$c" -v n="$np" -v k="$1" 'NR>1 && $1==c && $2==n {print $k}' |
              sort -g | awk '{a[NR]=$1} END{print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
      n=$(grep -v '^#' "$runs" | awk -F'\t' -v c="$c" -v n="$np" 'NR>1 && $1==c && $2==n' | wc -l)
      w=$(med 4); in=$(med 5); cm=$(med 6); wt=$(med 7); cp=$(med 8)
      [ -z "$w1" ] && w1=$w
      awk -v c="$c" -v np="$np" -v n="$n" -v w="$w" -v in_="$in" -v cm="$cm" -v wt="$wt" -v cp="$cp" -v w1="$w1" \
        'BEGIN{printf "%s\t%d\t%d\t%.3f\t%.3f\t%.5f\t%.4f\t%.5f\t%.4f\t%.2f\t%.3f\t%.3f\n", c, np, n, w, in_, cm, wt, cm/in_, wt/in_, cp, w1/w, w1/w/np}'
    done
  done
} > "$sum"
cat "$sum" >&2
load=$(grep -v '^#' "$runs" | awk -F'\t' 'NR > 1 {print $NF}' | sort -g | sed -n '1p;$p' | paste -sd- -)
gnuplot <<GP
set terminal pngcairo noenhanced size 900,560 font 'Sans,11'
set output '$here/scaling$sfx.png'
set title 'kinsolve MPI strong scaling (medians), 2 cores, load average $load; ranks ${SS:-in one session}'
set xlabel 'MPI ranks (1 OpenMP thread each)'
set ylabel 'speed-up  wall(1 rank) / wall(K ranks)'
set xrange [0.5:2.5]
set yrange [0:2.4]
set xtics 1
set key top left box opaque
set grid
plot x with lines dt 2 lc rgb 'gray' title 'ideal', \
     '$sum' using (strcol(1) eq 'dsmc' ? \$2 : 1/0):11 with linespoints pt 7 ps 1.4 lw 2 title 'DSMC N = 1000, R = 400', \
     '' using (strcol(1) eq 'table' ? \$2 : 1/0):11 with linespoints pt 5 ps 1.4 lw 2 title '16-point alpha table (grid 32, DSMC 300 x 40)'
GP
echo "wrote $runs, $sum, $here/scaling$sfx.png" >&2
