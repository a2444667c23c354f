#!/usr/bin/env bash
# Scenes from the CLI:
#  1. a bad scene file is rejected with FILE:LINE, status 2, nothing written;
#  2. a reduced paper comparison (alpha = 0.8, T0 = 200 and 10, small DSMC
#     ensemble) passes: solver and DSMC agree within sigma se + bound;
#  3. the same DSMC data compared with a solver run at a different alpha
#     fails with status 1, so the comparison can fail.
# Usage: cli_scene.sh KINSOLVE GRID RUNS
set -u
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
grid=${2:-48}
runs=${3:-400}
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_scene.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
passes=0 fails=0
ok() { passes=$((passes+1)); echo "ok   $*"; }
bad() { fails=$((fails+1)); echo "FAIL $*"; }

printf '# a scene with a mistake on line 4\nalpha = 0.8\nstate = gauss 200\nsolver.grid = 600\n' > bad.scene
"$bin" --scene bad.scene --out "$work/o1" >/dev/null 2>err; rc=$?
if [ $rc -eq 2 ] && grep -q "bad.scene:4:" err && grep -q "solver.grid" err && grep -q "512" err && [ ! -e o1 ]; then
  ok "bad scene rejected: $(cat err)"; else bad "bad scene: status $rc, stderr: $(cat err)"; fi
printf 'alpha = 0.8\nstate = gauss 200\nsolver.rtol = 1e-9\nfrobnicate = 1\n' > bad2.scene
"$bin" scene bad2.scene --out "$work/o2" >/dev/null 2>err; rc=$?
if [ $rc -eq 2 ] && grep -q "bad2.scene:4: unknown key 'frobnicate'" err && [ ! -e o2 ]; then
  ok "unknown key rejected"; else bad "unknown key: status $rc, stderr: $(cat err)"; fi

cat > cmp.scene <<EOS
name = reduced_fig2
alpha = 0.8
state = gauss 200
state = gauss 10
modules = solver, dsmc
observables = a2
tmax = 2
nout = 11
solver.grid = $grid
dsmc.particles = 1000
dsmc.runs = $runs
dsmc.seed = 7
figure = none
threads = 2
EOS
"$bin" --scene cmp.scene --out "$work/o3" --json >cmp.json 2>cmp.err; rc=$?
if [ $rc -eq 0 ] && grep -q '"pass":true' cmp.json && [ -s o3/compare.tsv ]; then
  ok "reduced comparison passes: $(grep -E 'max_z_T|max_z_a2' cmp.json | tr -d ' \n')"
else bad "reduced comparison: status $rc; $(tail -5 cmp.err)"; fi

sed 's/^# scene: alpha = .*/# scene: alpha = 0.7/' o3/dsmc_gauss_T10.tsv > wrong.tsv
"$bin" compare wrong.tsv --out "$work/o4" >/dev/null 2>cmp2.err; rc=$?
if [ $rc -eq 1 ] && grep -q "overall: FAIL" cmp2.err; then ok "wrong-alpha comparison fails as it must"
else bad "wrong-alpha comparison: status $rc; $(tail -3 cmp2.err)"; fi
"$bin" compare o3/dsmc_gauss_T10.tsv --out "$work/o5" >/dev/null 2>cmp3.err; rc=$?
if [ $rc -eq 0 ] && grep -q "overall: PASS" cmp3.err; then ok "kinsolve compare on the scene's own DSMC file passes"
else bad "compare own file: status $rc; $(tail -3 cmp3.err)"; fi
echo "cli_scene: $passes passed, $fails failed"
[ $fails -eq 0 ]
