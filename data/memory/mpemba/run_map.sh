#!/bin/sh
# Mpemba crossing maps of docs/memory.md (solver + Sonine, d = 2, alpha = 0.8):
# cooling family (T0_cold = 2 T_st) and heating family (T0_cold = T_st/2).
#   sh data/memory/mpemba/run_map.sh [KINSOLVE] [OUT]
K=${1:-build/kinsolve}
OUT=${2:-data/memory/mpemba}
"$K" mpemba --map --alpha 0.8 --cold-ratio 2 --ratios 2.002,2.005,2.01,2.02,2.05 \
  --da2 -0.5,0.25,0.5,0.75,1 --tmax 8 --nout 321 --out "$OUT/cooling" --quiet &&
"$K" mpemba --map --alpha 0.8 --cold-ratio 0.5 --ratios 0.501,0.5025,0.505,0.51,0.52 \
  --da2 -0.5,0.25,0.5,0.75,1 --tmax 8 --nout 321 --out "$OUT/heating" --quiet
