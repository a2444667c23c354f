#!/bin/sh
# Kovacs protocol of docs/memory.md: alpha 0.5 -> 0.8 from a Gaussian at T0 = 200,
# solver + Sonine + DSMC (N = 4000, R = 6000, seed 1).
#   sh data/memory/kovacs/run.sh [KINSOLVE] [OUT]
K=${1:-build/kinsolve}
OUT=${2:-data/memory/kovacs}
exec "$K" kovacs --alpha1 0.5 --alpha2 0.8 --T0 200 --tmax 12 --nout 481 \
  --dsmc --particles 4000 --runs 6000 --seed 1 --out "$OUT" --json
