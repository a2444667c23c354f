#!/bin/sh
# DSMC benchmark (issue 5): accepted collisions per second and wall time.
# Usage: data/bench/dsmc_bench.sh path/to/kinsolve [out.tsv] [repeats]
# Appends one row per run to out (default: dsmc_bench.tsv next to this
# script; the header is written when the file is new).  The 1-minute load average before each run is recorded: the
# machine may be shared, so compare rows with similar load.
set -eu
bin=$1
out=${2:-$(dirname "$0")/dsmc_bench.tsv}
rep=${3:-1}
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_dsmc_bench.XXXXXX")
trap 'rm -rf "$work"' EXIT
tmp="$work/bench.tsv"
printf 'case\tdim\tparticles\truns\tT0\ttmax\tthreads\twall_s\tcollisions\tcandidates\tcollisions_per_s\tload1_before\tnproc\tdate_utc\tcpu_s\tcollisions_per_cpu_s\n' > "$tmp"
field() { awk -v k="\"$1\":" 'index($1, k) == 1 { v = substr($1, length(k) + 1); sub(/,$/, "", v); print v; exit }' "$2"; }
run() { # case dim N R T0 tmax threads
  load=$(cut -d' ' -f1 /proc/loadavg)
  "$bin" dsmc --dim "$2" --alpha 0.8 --T0 "$5" --particles "$3" --runs "$4" --tmax "$6" \
    --nout 40 --seed 1 --threads "$7" --quiet --json --out "$work/o" > "$work/j.json" 2>/dev/null
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" "$5" "$6" \
    "$(field threads "$work/j.json")" "$(field wall_seconds "$work/j.json")" \
    "$(field collisions "$work/j.json")" "$(field candidates "$work/j.json")" \
    "$(field collisions_per_second "$work/j.json")" "$load" "$(nproc)" "$(date -u +%FT%TZ)" \
    "$(field cpu_seconds "$work/j.json")" "$(field collisions_per_cpu_second "$work/j.json")" >> "$tmp"
}
i=0
while [ "$i" -lt "$rep" ]; do
  run paper_T0_200 2 1000 5000 200 4 2
  run paper_T0_10 2 1000 5000 10 4 2
  run one_thread_T0_200 2 1000 1000 200 4 1
  run d3_T0_200 3 1000 1000 200 4 2
  i=$((i + 1))
done
if [ -s "$out" ]; then tail -n +2 "$tmp" >> "$out"; else cp "$tmp" "$out"; fi
cat "$tmp"
