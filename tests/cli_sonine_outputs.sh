#!/usr/bin/env bash
# `kinsolve sonine --out DIR --json` writes every documented file, each TSV
# with a header line, and prints JSON whose keys carry the theory's numbers
# (compared here with van Noije-Ernst's HCS a2, an independent formula).
set -u
bin=$1
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_son.XXXXXX")
trap 'rm -rf "$work"' EXIT
fails=0
"$bin" sonine --alpha 0.9 --T0 200,10 --out "$work/o" --json >"$work/j" 2>"$work/e" || { echo "FAIL: run"; cat "$work/e"; exit 1; }
for f in sonine_curve.tsv sonine_trajectories.tsv sonine_T_200.tsv sonine_T_10.tsv; do
  [ -s "$work/o/$f" ] || { echo "FAIL: missing $f"; fails=$((fails+1)); continue; }
  grep -v '^#' "$work/o/$f" | head -1 | grep -q '^[A-Za-z_]' || { echo "FAIL: $f has no header line"; fails=$((fails+1)); }
done
if command -v gnuplot >/dev/null; then
  for f in sonine_fig1.png sonine_temperature.png; do
    head -c 8 "$work/o/$f" | od -An -c | grep -q 'P   N   G' || { echo "FAIL: $f is not a PNG"; fails=$((fails+1)); }
  done
fi
[ -z "$(ls "$work/o" | grep tmp)" ] || { echo "FAIL: temp files left"; fails=$((fails+1)); }
for k in Delta_star_st T_st a2_st Delta_star_st_gauss gamma gamma_gauss lambda a2_hcs; do
  grep -q "\"$k\":" "$work/j" || { echo "FAIL: JSON key $k missing"; fails=$((fails+1)); }
done
a2=$(sed -n 's/.*"a2_hcs":\([-0-9.eE]*\).*/\1/p' "$work/j")
awk -v a="$a2" 'BEGIN{al=0.9; d=2; v=16*(1-al)*(1-2*al*al)/(9+24*d-al*(41-8*d)+30*al*al*(1-al)); e=a-v; if (e<0) e=-e; exit !(e<1e-12)}' \
  || { echo "FAIL: JSON a2_hcs=$a2 differs from van Noije-Ernst"; fails=$((fails+1)); }
echo "cli_sonine: $((fails==0)) passed, $fails failed"
[ $fails -eq 0 ]
