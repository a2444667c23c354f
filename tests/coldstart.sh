#!/bin/sh
# Cold starts (issue 12) through the CLI.  Usage: coldstart.sh KINSOLVE TMP DATA quick|long
#  quick: `kinsolve solve` refuses a cold start it cannot resolve (exit 2,
#         nothing written); `coldstart --compare` refuses a DSMC file with the
#         hand-off's seed (not independent) or another time grid (exit 2);
#         the scene coldstart rejects other keys and is listed.
#  long:  d = 2, alpha = 0.8, T0 in {1, 0.1, 0.01, 1e-3} at the default
#         settings against DATA/dsmc_gauss_T<T0>.tsv (N = 1000, R = 2000,
#         seed 1; the hand-off uses seeds 7000001/7000002): every solver row
#         within 3 se (both ensembles' errors) + the finite-N allowance of
#         `kinsolve compare` (2|T|/N, 1/N), edge mass <= 1e-8 (no warning),
#         wall <= 60 s, and the TSV says it is coupled and logs the hand-off.
#         Also alpha = 0.5, T0 = 0.01 (Delta*_st = 0.37 > 0.3: the hand-off
#         threshold follows the pilot's end state).
set -u
KS=$1; T=$2/coldstart_$4; DATA=$3
rm -rf "$T"; mkdir -p "$T"
fail=0
bad() { echo "FAIL: $*"; fail=1; }
jv() { tr ',{}' '\n\n\n' <"$1" | grep "\"$2\":" | head -1 | sed 's/.*://; s/ //g'; }
if [ "$4" = quick ]; then
  "$KS" --T0 0.02 --grid 16 --out "$T/solve" 2>"$T/solve.err"; rc=$?
  [ $rc -eq 2 ] || bad "solve --T0 0.02 exited $rc (expected 2)"
  grep -q "cold start" "$T/solve.err" || bad "solve --T0 0.02: no clear refusal: $(cat "$T/solve.err")"
  [ ! -e "$T/solve" ] || bad "solve --T0 0.02 created its output folder"
  "$KS" coldstart --T0 0.1 --seed 1 --compare "$DATA/dsmc_gauss_T0.1.tsv" --out "$T/seed" 2>"$T/seed.err"; rc=$?
  [ $rc -eq 2 ] || bad "coldstart with the comparison's seed exited $rc (expected 2)"
  grep -q "not be independent" "$T/seed.err" || bad "seed clash: no clear message"
  [ ! -e "$T/seed" ] || bad "seed clash: output folder created"
  "$KS" coldstart --T0 0.1 --nout 20 --compare "$DATA/dsmc_gauss_T0.1.tsv" --out "$T/grid" 2>"$T/grid.err"; rc=$?
  [ $rc -eq 2 ] || bad "coldstart with another time grid exited $rc (expected 2)"
  "$KS" scene coldstart --set solver.grid=32 --out "$T/scene" 2>"$T/scene.err"; rc=$?
  [ $rc -eq 2 ] && [ ! -e "$T/scene" ] || bad "scene coldstart with an unknown --set exited $rc or wrote"
  "$KS" scene --list | grep -qx coldstart || bad "scene --list does not name coldstart"
else
  for T0 in 1 0.1 0.01 0.001 a0.5_T0.01; do
    D=$T/T$T0; args="--T0 $T0"; data=$DATA/dsmc_gauss_T$T0.tsv
    [ $T0 = a0.5_T0.01 ] && { D=$T/$T0; args="--alpha 0.5 --T0 0.01"; data=$DATA/dsmc_gauss_$T0.tsv; }
    "$KS" coldstart $args --compare "$data" --json --out "$D" >"$D.json" 2>"$D.err"; rc=$?
    zT=$(jv "$D.json" max_z_T); za=$(jv "$D.json" max_z_a2); w=$(jv "$D.json" wall_s); tm=$(jv "$D.json" tail_max)
    echo "T0 = $T0: rc=$rc max z T $zT a2 $za (solver rows), t_h $(jv "$D.json" t_handoff), tail $tm, wall $w s"
    [ $rc -eq 0 ] || bad "T0 = $T0 exited $rc: $(tail -3 "$D.err")"
    [ "$(jv "$D.json" pass)" = true ] || bad "T0 = $T0: solver rows outside 3 se + allowance"
    awk -v x="$tm" 'BEGIN{exit !(x <= 1e-8)}' || bad "T0 = $T0: edge mass $tm"
    awk -v x="$w" 'BEGIN{exit !(x <= 60)}' || bad "T0 = $T0: wall $w s > 60 s"
    ! grep -qi warning "$D.err" || bad "T0 = $T0: a warning: $(grep -i warning "$D.err")"
    grep -q "^# COUPLED TO DSMC" "$D/coldstart.tsv" || bad "T0 = $T0: TSV does not say it is coupled"
    grep -q "^# handoff t=.* old=dsmc(N=.* new=grid(L=.*,N=" "$D/coldstart.tsv" || bad "T0 = $T0: no hand-off line"
  done
fi
[ $fail -eq 0 ] && echo ok
exit $fail
