#!/bin/bash
# A/B timing of the full operator (symmetry none: the path of every state without a
# group; its cost does not depend on the data): the binary of
# the base commit 82b7e8e (BASE build dir) against this branch (NEW build dir) with
# --symmetry none, alternating, 7 rounds x 9 applies; prints wall and CPU ms medians.
# Usage: operator_nonsym_ab.sh NEW_BUILD_DIR BASE_BUILD_DIR OUT
new=$1; base=$2; out=$3
: > $out
for k in 1 2 3 4 5 6 7; do
  for b in $base $new; do
    for cfg in "--grid 64 --dirs 16 --init bigauss:1.3,0.7" "--dim 3 --grid 32 --dirs 72 --init bigauss:1.3,0.7,1.0"; do
      extra=""; [ $b = $new ] && extra="--symmetry none"
      r=$(LD_LIBRARY_PATH=$b $b/kinsolve operator $cfg --repeat 9 --json $extra | tr ',' '\n' | grep -E '"(cpu_)?ms_per_apply"' | sed 's/.*://' | tr '\n' ' ')
      echo "$([ $b = $new ] && echo new || echo base) $(echo $cfg | cut -d' ' -f1-4 | tr ' ' '_') $r" >> $out
    done
  done
done
