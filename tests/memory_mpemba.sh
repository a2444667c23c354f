#!/bin/sh
# Reruns the solver for a committed Mpemba DSMC pair and compares crossing
# times (pass: both cross, |t_c(solver) - t_c(DSMC)| <= 3 se; kinsolve exits 1
# otherwise).  The starts are read back from the committed JSON summary.
#   memory_mpemba.sh KINSOLVE DATA_DIR P OUT
set -eu
bin=$1 data=$2 p=$3 out=$4
j="$data/$p.json"
val() { sed -n "s/^ *\"$1\":\([^,]*\),*$/\1/p" "$j" | head -1; }
exec "$bin" mpemba --alpha "$(val alpha)" --hot "$(val T0_hot),$(val a2_hot)" --cold "$(val T0_cold),$(val a2_cold)" \
  --tmax 2 --nout 321 --quiet --dsmc-data "$data/$p/mpemba_dsmc.tsv" --out "$out"
