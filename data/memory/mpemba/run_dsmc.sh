#!/bin/sh
# The two Mpemba points of docs/memory.md checked by DSMC (d = 2, alpha = 0.8,
# T0_cold = 2 T_st with T_st = 21.2552091057766, the solver's; N = 1000,
# R = 20000, seed 1; DSMC rows every 1e-3 up to t = 0.2):
#   P1: T0_hot = 2.02 T_st, a2_hot = 0.5;  P2: T0_hot = 2.05 T_st, a2_hot = 0.75.
#   sh data/memory/mpemba/run_dsmc.sh [KINSOLVE] [OUT]
K=${1:-build/kinsolve}
OUT=${2:-data/memory/mpemba}
TST=21.2552091057766
cold=$(awk -v t=$TST 'BEGIN { printf "%.15g", 2 * t }')
h1=$(awk -v t=$TST 'BEGIN { printf "%.15g", 2.02 * t }')
h2=$(awk -v t=$TST 'BEGIN { printf "%.15g", 2.05 * t }')
"$K" mpemba --alpha 0.8 --hot "$h1,0.5" --cold "$cold,0" --tmax 2 --nout 321 \
  --dsmc --particles 1000 --runs 20000 --seed 1 --dsmc-tmax 0.2 --dsmc-nout 201 \
  --out "$OUT/P1" --json > "$OUT/P1.json" &&
"$K" mpemba --alpha 0.8 --hot "$h2,0.75" --cold "$cold,0" --tmax 2 --nout 321 \
  --dsmc --particles 1000 --runs 20000 --seed 1 --dsmc-tmax 0.2 --dsmc-nout 201 \
  --out "$OUT/P2" --json > "$OUT/P2.json"
