#!/usr/bin/env bash
# kinsolve figures --dim 3 --quick against the committed 3D DSMC ensemble:
# the figure is drawn and the scene's comparison passes (3 sigma + two-grid
# bound + finite-N allowance; the quick N = 24 grid carries a large bound).
set -u
bin=$1 src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_f3d.XXXXXX")
trap 'rm -rf "$work"' EXIT
"$bin" figures --dim 3 --quick --quiet --dsmc-data "$src/data/dsmc" --out "$work" >/dev/null 2>"$work/err"
rc=$?
ok=0 bad=0
if [ $rc -eq 0 ]; then ok=$((ok+1)); else bad=$((bad+1)); echo "FAIL: status $rc: $(tail -3 "$work/err")"; fi
if [ -s "$work/fig2_3d/fig2_3d.png" ]; then ok=$((ok+1)); else bad=$((bad+1)); echo "FAIL: no fig2_3d.png"; fi
if awk -F'\t' '!/^#/ && $1 != "state" { n++; if ($8 != 1) f++ } END { exit !(n == 2 && f == 0) }' \
     "$work/fig2_3d/compare.tsv" 2>/dev/null; then ok=$((ok+1)); else bad=$((bad+1)); echo "FAIL: comparison"; fi
grep -q '^# scene: dim = 3' "$work/fig2_3d/dsmc_gauss_T200.tsv" 2>/dev/null || grep -q 'dim = 3' "$work/fig2_3d/scene.txt" && ok=$((ok+1)) || { bad=$((bad+1)); echo "FAIL: not a 3D scene"; }
echo "figures_3d: $ok passed, $bad failed"
[ $bad -eq 0 ]
