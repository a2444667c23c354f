#!/bin/sh
# Default scene (kinsolve --grid 64) timed for two binaries, interleaved
# (A, B, A, B, ...) K times each in one session, so that a loaded machine
# slows both alike.  Prints one row per run: wall, user and system seconds
# (/usr/bin/time), the load average before it, and the right-hand sides of
# the two runs (identical counts and rows mean identical work).
#   sh data/bench/solver_default/interleave.sh KS_A KS_B [K] > OUT.tsv
set -eu
A=$1; B=$2; K=${3:-5}
W=$(mktemp -d); trap 'rm -rf "$W"' EXIT
printf 'run\tbinary\twall_s\tuser_s\tsys_s\tload\trhs_T200\trhs_T10\n'
for k in $(seq "$K"); do
  for which in A B; do
    if [ $which = A ]; then KS=$A; else KS=$B; fi
    l=$(cut -d' ' -f1 /proc/loadavg)
    /usr/bin/time -f "%e %U %S" -o "$W/t" "$KS" --grid 64 --out "$W/o" >/dev/null 2>"$W/err"
    rhs=$(awk '$1 ~ /^[0-9]/ && NF > 8 {printf "%s ", $(NF-1)}' "$W/err")
    set -- $(cat "$W/t") $rhs
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$k" "$which" "$1" "$2" "$3" "$l" "${4:-}" "${5:-}"
  done
done
