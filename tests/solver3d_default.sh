#!/usr/bin/env bash
# The default 3D scene, `kinsolve --dim 3` (alpha = 0.8, Gaussian T0 = 200
# and 10, N = 40, to the steady state), against the committed 3D DSMC
# (issue 11 item 3):
# 1. T(t) is monotone from both starts (down from 200, up from 10; the
#    session-4 N = 32 run undershot T_st by 0.10).  Allowed reversal: 1e-9
#    relative, the band in which T wanders at the steady state (atol 1e-10
#    on phi; docs/testing.md).
# 2. T_st and a2_st agree with DSMC extrapolated to N -> oo
#    (data/dsmc/steady_3d/steady_3d.tsv, fit line) to 0.05 % and 0.001,
#    the issue's targets, and within 3 se of the fit plus the solver's own
#    grid error (2.1e-4 in T(t) at N = 40, data/bench/solver3d_conv).
# 3. Both branches end at the same T_st to 1e-5 relative (the default stop,
#    |dT/ds|/T < 1e-7, leaves up to 1e-7/lambda ~ 3e-7 of T to go).
set -u
bin=$1 src=$2
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_s3d.XXXXXX")
trap 'rm -rf "$work"' EXIT
ok=0 bad=0
pass() { ok=$((ok+1)); }
fail() { bad=$((bad+1)); echo "FAIL: $*"; }
"$bin" --dim 3 --no-plot --json --out "$work/out" >"$work/j" 2>"$work/err" || { fail "status $?: $(tail -3 "$work/err")"; echo "solver3d_default: $ok passed, $bad failed"; exit 1; }
for i in 0 1; do
  awk -F'\t' -v i=$i '!/^#/ && $1 != "t" { if (n++) { d = ($3 - p) / p; if (i == 0 ? d > 1e-9 : d < -1e-9) { bad++; if (bad < 3) printf "run %d: T reverses at s = %s: %.10g -> %.10g\n", i, $2, p, $3 } } p = $3 }
    END { exit bad > 0 || n < 10 }' "$work/out/run_$i.tsv" && pass || fail "run $i: T(t) not monotone"
done
fit=$(grep '^# fit:' "$src/data/dsmc/steady_3d/steady_3d.tsv")
Tinf=$(echo "$fit" | sed 's/.*T_inf = \([0-9.e+-]*\) +- \([0-9.e+-]*\),.*/\1/')
Tse=$(echo "$fit" | sed 's/.*T_inf = [0-9.e+-]* +- \([0-9.e+-]*\),.*/\1/')
Ainf=$(echo "$fit" | sed 's/.*a2_inf = \([0-9.e+-]*\) +- .*/\1/')
Ase=$(echo "$fit" | sed 's/.*a2_inf = [0-9.e+-]* +- \([0-9.e+-]*\).*/\1/')
jv() { grep -o "\"$1\":[^,}]*" "$work/j" | sed -n "$(($2 + 1))p" | cut -d: -f2; } # jv KEY RUN
for i in 0 1; do
  T=$(jv T_st $i); A=$(jv a2_st $i)
  awk -v T="$T" -v Ti="$Tinf" -v Ts="$Tse" -v A="$A" -v Ai="$Ainf" -v As="$Ase" 'BEGIN {
    dT = T - Ti; if (dT < 0) dT = -dT; dA = A - Ai; if (dA < 0) dA = -dA
    printf "T_st %.7f (DSMC %.6f +- %.6f, rel %.2g), a2_st %.6f (DSMC %.6f +- %.6f)\n", T, Ti, Ts, dT / Ti, A, Ai, As
    exit !(dT / Ti <= 5e-4 && dT <= 3 * Ts + 2.1e-4 * Ti && dA <= 1e-3 && dA <= 3 * As + 3.5e-4) }' && pass || fail "run $i: steady state against DSMC"
done
awk -v a="$(jv T_st 0)" -v b="$(jv T_st 1)" 'BEGIN { d = a / b - 1; exit !(d < 1e-5 && d > -1e-5) }' && pass || fail "the branches end apart: $(jv T_st 0) $(jv T_st 1)"
echo "solver3d_default: $ok passed, $bad failed"
[ $bad -eq 0 ]
