#!/bin/sh
# The 3D cold start (issue 12, item 1): d = 3, alpha = 0.8, Gaussian
# T0 = 0.1 at coldstart's default settings (3D: N = 48, L = 6) against the
# committed DSMC ensemble DATA/dsmc_gauss_T0.1.tsv (N = 1000, R = 2000,
# seed 1; the hand-off uses seeds 7000001/7000002, so it is independent).
# Asserted: exit 0, which coldstart gives only when every solver row is
# within 3 se + the finite-N allowance of kinsolve compare (2|T|/N, 1/N) and
# no solver row has edge mass above 1e-8; the JSON agrees (pass, tail_max);
# mass, momentum and <c^2> across the hand-off at round-off (1e-12: the
# hand-off's moment fit is exact, measured 2.4e-14) and the mass error over
# the run <= 1e-12 (the projection, measured 2.6e-13); the TSV is marked
# coupled.  Wall time is reported, not asserted (docs/coldstart.md, 3D:
# the 60 s asked is not met).  Usage: coldstart_3d.sh KINSOLVE TMP DATA
set -u
KS=$1; T=$2/coldstart_3d; DATA=$3
rm -rf "$T"; mkdir -p "$T"
fail=0
bad() { echo "FAIL: $*"; fail=1; }
jv() { tr ',{}' '\n\n\n' <"$1" | grep "\"$2\":" | head -1 | sed 's/.*://; s/ //g'; }
small() { awk -v a="$1" -v t="$2" 'BEGIN{if(a<0)a=-a; exit !(a<=t)}'; }
"$KS" coldstart --dim 3 --T0 0.1 --compare "$DATA/dsmc_gauss_T0.1.tsv" --json --out "$T/run" \
  >"$T/run.json" 2>"$T/run.err"; rc=$?
cat "$T/run.err"
[ $rc -eq 0 ] || bad "coldstart --dim 3 --T0 0.1 exited $rc"
[ "$(jv "$T/run.json" pass)" = true ] || bad "comparison with DSMC failed"
[ "$(jv "$T/run.json" handoff)" = true ] || bad "no hand-off"
tm=$(jv "$T/run.json" tail_max); small "${tm:-1}" 1e-8 || bad "edge mass $tm > 1e-8"
for k in handoff_jump_mass handoff_jump_mom handoff_jump_m2 mass_err_max; do
  v=$(jv "$T/run.json" $k); small "${v:-1}" 1e-12 || bad "$k = $v"
done
grep -q "COUPLED TO DSMC" "$T/run/coldstart.tsv" || bad "TSV not marked coupled"
echo "3D cold start: t_h $(jv "$T/run.json" t_handoff), max z T $(jv "$T/run.json" max_z_T), a2 $(jv "$T/run.json" max_z_a2), edge $tm, wall $(jv "$T/run.json" wall_s) s"
[ $fail -eq 0 ] && echo PASSED || echo FAILED
exit $fail
