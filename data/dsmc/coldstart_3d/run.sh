#!/bin/sh
# Comparison DSMC for the 3D cold start (issue 12, item 1): d = 3,
# alpha = 0.8, Gaussian T0 = 0.1, N = 1000 particles, R = 2000 runs,
# t in [0, 4] at 41 times, seed 1 (the hand-off of kinsolve coldstart uses
# seeds 7000001/7000002, so this ensemble is independent of it).
#   sh data/dsmc/coldstart_3d/run.sh build/kinsolve [OUTDIR]
# writes OUTDIR/dsmc_gauss_T0.1.tsv (default data/dsmc/coldstart_3d);
# about 6 s on 2 cores.
set -eu
bin=$1
out=${2:-data/dsmc/coldstart_3d}
mkdir -p "$out"
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ks_cs3.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
"$bin" dsmc --dim 3 --alpha 0.8 --T0 0.1 --particles 1000 --runs 2000 --tmax 4 --nout 40 \
  --seed 1 --quiet --out "$tmp"
sed "1s|--out $tmp|--out DIR|; 1s|$| (DIR/dsmc.tsv stored as data/dsmc/coldstart_3d/dsmc_gauss_T0.1.tsv)|" "$tmp/dsmc.tsv" \
  >"$out/dsmc_gauss_T0.1.tsv.tmp"
mv "$out/dsmc_gauss_T0.1.tsv.tmp" "$out/dsmc_gauss_T0.1.tsv"
