#!/bin/sh
# Stress suite of the deterministic solver (issue 7), through the CLI:
#  1. Delta* from 1e-4 to 5 (T0 = 1e5 and 0.02): no failure, one attractor
#     (both T_st equal to 1e-6), and the unresolved cold transient is
#     reported (tail-mass warning; --cold-unresolved, since solve refuses
#     Delta*_0 > 1 by default, issue 12); with --strict it is an error that keeps
#     the rows written so far, marked INCOMPLETE.
#  2. extreme alpha: 0.05 (cooling and heating ends equal to 1e-6) and 1
#     (heats for ever; the scaled state tends to the Maxwellian, |a2| < 1e-3).
#  3. square and bigauss:100,1 starts reach the Gaussian start's T_st (1e-6;
#     1e-5 for bigauss:100,1, whose narrow axis, sigma = 0.1, is not resolved
#     on the N = 48 grid: measured 1.1e-6).
#  4. a box too small for the tails (L = 3): warning; --strict: exit 1.
#  5. long runs at the steady state (s to 1e4) against KINSOL: the 1e-10
#     drift target met at --atol 1e-14; at the default atol 1e-12 the bound
#     that atol sets (1.5e-9), asserted with its measurement (below).
#  6. no NaN or Inf in any output file.
#  7. T0 in {1e-3, 1e5} x alpha in {0.1, 0.5, 0.9, 0.99}: T_st = KINSOL's to
#     1e-6, no mass lost, no NaN (issue 12; cold starts via coldstart).
# Usage: stress.sh KINSOLVE TMPDIR
set -u
KS=$1
T=$2/stress
rm -rf "$T"; mkdir -p "$T"
fail=0
note() { echo "$*"; }
bad() { echo "FAIL: $*"; fail=1; }
# json VALUE of key $2 (k-th occurrence $3, default 1) in file $1
jv() { tr ',{}[]' '\n\n\n\n\n' <"$1" | grep "\"$2\":" | sed -n "${3:-1}p" | sed 's/.*://'; }
# |a/b - 1| <= tol ?
rel_ok() { awk -v a="$1" -v b="$2" -v t="$3" 'BEGIN{d=a/b-1; if(d<0)d=-d; exit !(d<=t)}'; }
abs_ok() { awk -v a="$1" -v t="$2" 'BEGIN{if(a<0)a=-a; exit !(a<=t)}'; }
finite_files() { # every data field (not '#' comment lines) in the TSVs of dir $1 is finite
  for f in "$1"/*.tsv; do
    if grep -v '^#' "$f" | grep -qi -E '(^|[[:space:]])[-+]?(nan|inf)'; then
      bad "non-finite values in $f"
    fi
  done
}

# 1. extreme Delta*
D=$T/delta; "$KS" --grid 48 --T0 1e5,0.02 --cold-unresolved --steady-tol 1e-8 --no-plot --json --out "$D" >"$D.json" 2>"$D.err"; rc=$?
a=$(jv "$D.json" T_st 1); b=$(jv "$D.json" T_st 2)
note "T0 = 1e5 / 0.02: rc=$rc T_st = $a / $b"
[ $rc -eq 0 ] || bad "T0 = 1e5,0.02 exited $rc: $(tail -2 "$D.err")"
rel_ok "$a" "$b" 1e-6 || bad "T0 = 1e5 and 0.02 end at different T_st: $a vs $b"
grep -q "T0 = 0.02: mass .* near the box edge" "$D.err" || bad "cold transient not reported"
finite_files "$D"
D=$T/strict; "$KS" --grid 48 --T0 0.02 --cold-unresolved --strict --no-plot --out "$D" >/dev/null 2>"$D.err"; rc=$?
rows=$(grep -vc '^#' "$D/run_0.tsv" 2>/dev/null || echo 0)
note "--strict T0 = 0.02: rc=$rc, $rows lines kept, $(grep -c INCOMPLETE "$D/run_0.tsv" 2>/dev/null) INCOMPLETE marker"
[ $rc -eq 1 ] || bad "--strict cold start exited $rc (expected 1)"
grep -q INCOMPLETE "$D/run_0.tsv" || bad "--strict: run_0.tsv not marked INCOMPLETE"
[ "$rows" -ge 2 ] || bad "--strict: rows written so far not kept"
grep -q "too small for the tails" "$D.err" || bad "--strict: no clear message"

# 2. extreme alpha
D=$T/a005; "$KS" --grid 48 --alpha 0.05 --T0 100,0.5 --steady-tol 1e-8 --no-plot --json --out "$D" >"$D.json" 2>"$D.err"; rc=$?
a=$(jv "$D.json" T_st 1); b=$(jv "$D.json" T_st 2)
note "alpha = 0.05: rc=$rc T_st = $a (cooling) / $b (heating)"
[ $rc -eq 0 ] || bad "alpha = 0.05 exited $rc"
rel_ok "$a" "$b" 1e-6 || bad "alpha = 0.05: branches end at $a vs $b"
finite_files "$D"
D=$T/a1; "$KS" --grid 48 --alpha 1 --T0 10 --smax 200 --no-plot --json --out "$D" >"$D.json" 2>"$D.err"; rc=$?
a2=$(jv "$D.json" a2_st 1); Te=$(jv "$D.json" T_st 1)
note "alpha = 1, s = 200: rc=$rc T = $Te a2 = $a2"
[ $rc -eq 0 ] || bad "alpha = 1 exited $rc"
abs_ok "$a2" 1e-3 || bad "alpha = 1: a2 = $a2 does not tend to 0"
finite_files "$D"

# 3. rough and anisotropic starts
D=$T/gauss; "$KS" --grid 48 --T0 20 --steady-tol 1e-8 --no-plot --json --out "$D" >"$D.json" 2>/dev/null
Tg=$(jv "$D.json" T_st 1)
for init in square bigauss:100,1; do
  D=$T/$(echo "$init" | tr ':,' '__'); "$KS" --grid 48 --T0 20 --init "$init" --steady-tol 1e-8 --no-plot --json --out "$D" >"$D.json" 2>"$D.err"; rc=$?
  Ti=$(jv "$D.json" T_st 1)
  note "$init: rc=$rc T_st = $Ti (gauss $Tg)"
  [ $rc -eq 0 ] || bad "$init exited $rc: $(tail -1 "$D.err")"
  tol=1e-6; [ "$init" = square ] || tol=1e-5
  rel_ok "$Ti" "$Tg" $tol || bad "$init ends at T_st = $Ti, gauss at $Tg"
  finite_files "$D"
done

# 4. box too small
D=$T/small; "$KS" --grid 32 --L 3 --T0 20 --no-plot --out "$D" >/dev/null 2>"$D.err"; rc=$?
note "L = 3: rc=$rc: $(grep -o 'warning: .*box[^;]*' "$D.err" | head -1)"
[ $rc -eq 0 ] || bad "L = 3 (warning only) exited $rc"
grep -q "warning: .*near the box edge" "$D.err" || bad "L = 3: no tail-mass warning"
D=$T/small_strict; "$KS" --grid 32 --L 3 --T0 20 --strict --no-plot --out "$D" >/dev/null 2>"$D.err"; rc=$?
[ $rc -eq 1 ] || bad "L = 3 --strict exited $rc (expected 1)"
grep -q INCOMPLETE "$D/run_0.tsv" 2>/dev/null || bad "L = 3 --strict: TSV not marked INCOMPLETE"

# 5. long runs at the steady state (s = 2000 -> 1e4, N = 32), against KINSOL's
#    T_st on the same grid (Newton to a residual of 1e-14; two starts agree to
#    2e-13).  T(s) does not drift away: it wanders in a band around the
#    discrete fixed point, and the band is set by CVODE's absolute tolerance
#    on phi (atol x max phi, which the sparse tails carry as noise that moves
#    zeta).  Measured (rtol 1e-8): atol 1e-12 (default): band -6.5e-10..5.1e-10,
#    max |zeta| 3.2e-11, |T(1e4)/T(2e3) - 1| = 8.3e-10; atol 1e-13: band
#    -7.2e-11..9.6e-11, |zeta| 4.8e-12, 2.1e-11; atol 1e-14: +-2.4e-11, 1.5e-11.
#    rtol alone does not set it (rtol 1e-10 at atol 1e-12: band +-9.5e-10).
#    Those numbers are for the product direction set; with the offset set
#    (the 2D default since session 4) atol 1e-13 gives two-point 1.8e-10 and
#    band 2.4e-10, atol 1e-14 two-point 5.6e-12 and band 2.0e-10: the band
#    no longer shrinks with atol, a fixed 2e-10 offset between KINSOL's fixed
#    point and the integrator's, not a drift.
#    Asserted: the 1e-10 target at --atol 1e-14 (two-point < 1e-10; band
#    within 4e-10 of KINSOL: twice the measured offset), and at the default
#    atol the bound it sets (two-point and band <= 1.5e-9, 1.5x the largest
#    band measured over rtol 1e-8..1e-10 and FFTW plan choices).
D=$T/kin32; "$KS" steady --grid 32 --tol 1e-14 --json --out "$D" >"$D.json" 2>"$D.err"
Tk=$(jv "$D.json" T_st 1)
for cfg in "default 1e-12 1.5e-9 1.5e-9" "atol14 1e-14 1e-10 4e-10"; do
  set -- $cfg
  D=$T/long_$1; "$KS" --grid 32 --T0 21.25 --atol $2 --steady-tol 0 --smax 10000 --ds 100 --no-plot --out "$D" >/dev/null 2>"$D.err"; rc=$?
  r=$(awk -F'\t' -v K="$Tk" '!/^#/ && $1 != "t" && $2 >= 2000 {d=$3/K-1; if(d<0)d=-d; if(d>b)b=d; z=$7<0?-$7:$7; if(z>zm)zm=z; if($2==2000)T2=$3; if($2==10000)T4=$3}
    END{if(T2==""||T4==""){print "missing"; exit} d=T4/T2-1; if(d<0)d=-d; printf "%.3g %.3g %.3g", d, b, zm}' "$D/run_0.tsv" 2>/dev/null)
  set -- $cfg $r
  note "steady run, atol $2: rc=$rc |T(1e4)/T(2e3)-1| = $5, max |T/T_KINSOL-1| over s >= 2000 = $6 (KINSOL $Tk), max |zeta| $7"
  [ $rc -eq 0 ] || bad "long steady run (atol $2) exited $rc"
  if [ "$5" = missing ] || [ -z "$5" ]; then bad "long steady run (atol $2): rows at s = 2000 / 10000 missing"; continue; fi
  abs_ok "$5" "$3" || bad "atol $2: T(1e4)/T(2e3) - 1 = $5 > $3"
  abs_ok "$6" "$4" || bad "atol $2: T leaves KINSOL's T_st by $6 > $4"
  finite_files "$D"
done

# 6. (no NaN or Inf: finite_files after every run above)

# 7. T0 in {1e-3, 1e5} x alpha in {0.1, 0.5, 0.9, 0.99} (issue 12, item 4),
#    d = 2, the default grid (N = 64) of all three commands.  Each run goes
#    to |dlnT/ds| < 1e-9, so its remaining relaxation |zeta| T/lambda is
#    < 1e-7 T even at alpha = 0.99 (lambda of (3.22) 0.0125), inside the 1e-6
#    asked (1e-10 is at the level of the atol noise of zeta at N = 64, see 5);
#    it must equal KINSOL's T_st (kinsolve steady, an independent Newton
#    solve of J = 0 on the same grid) to 1e-6, keep its mass to 1e-12 (the
#    projection holds it at round-off, measured <= 2.5e-14) and write no NaN.
#    T0 = 1e5 goes through `kinsolve solve` (Delta*_0 = 0.002).  T0 = 1e-3
#    (Delta*_0 = 22) goes through `kinsolve coldstart --steady-tol`, the path
#    a user has: solve refuses Delta*_0 > 1 and coldstart resolves the
#    transient (DSMC hand-off, coupled, then the solver to the steady state;
#    an edge mass above 1e-8 there is an error, so rc = 0 also means resolved).
#    The edge-mass warning of solve is reported, not failed on (alpha = 0.1
#    from T0 = 1e5 passes through an HCS-like state with a2 = 0.2 whose tail
#    reaches the N = 64 box edge: 9.1e-8).
now() { date +%s.%N; }
for a in 0.1 0.5 0.9 0.99; do
  D=$T/kin_$a; "$KS" steady --alpha $a --json --out "$D" >"$D.json" 2>"$D.err"
  Tk=$(jv "$D.json" T_st 1)
  [ -n "$Tk" ] || { bad "alpha = $a: kinsolve steady gave no T_st: $(tail -1 "$D.err")"; continue; }
  D=$T/hot_$a; w0=$(now)
  "$KS" --alpha $a --T0 1e5 --steady-tol 1e-9 --smax 1e5 --no-plot --json --out "$D" >"$D.json" 2>"$D.err"; rc=$?
  w=$(echo "$(now) $w0" | awk '{printf "%.1f", $1-$2}')
  Th=$(jv "$D.json" T_st 1); stop=$(jv "$D.json" stop 1)
  mh=$(awk -F'\t' '!/^#/ && $1 != "t" {m=$8<0?-$8:$8; if(m>x)x=m} END{printf "%.2g", x}' "$D/run_0.tsv" 2>/dev/null)
  warn=$(grep -c 'warning: .*near the box edge' "$D.err")
  note "alpha = $a, T0 = 1e5 (solve): rc=$rc T_st = $Th KINSOL $Tk rel $(awk -v a="$Th" -v b="$Tk" 'BEGIN{printf "%.2g", a/b-1}') stop $stop max|mass_err| $mh edge warning $warn wall $w s"
  [ $rc -eq 0 ] || bad "alpha = $a, T0 = 1e5 exited $rc: $(tail -1 "$D.err")"
  [ "$stop" = '"steady"' ] || bad "alpha = $a, T0 = 1e5: stopped by $stop, not at the steady state"
  rel_ok "$Th" "$Tk" 1e-6 || bad "alpha = $a, T0 = 1e5: T_st = $Th, KINSOL $Tk"
  abs_ok "${mh:-1}" 1e-12 || bad "alpha = $a, T0 = 1e5: mass error $mh"
  finite_files "$D"
  # alpha = 0.99 heats through a state with a2 = +0.09 at the hand-off: on
  # N = 64 its first solver row has edge mass 1.16e-8 > 1e-8 (refused, "box
  # too small"), N = 80 (L = 8.26) keeps it at 1.2e-9; so the user's next
  # step, --grid 80, and KINSOL on that grid
  g=64; [ "$a" = 0.99 ] && g=80
  if [ $g -ne 64 ]; then
    D=$T/kin_${a}_$g; "$KS" steady --alpha $a --grid $g --json --out "$D" >"$D.json" 2>"$D.err"
    Tk=$(jv "$D.json" T_st 1)
  fi
  D=$T/cold_$a; w0=$(now)
  "$KS" coldstart --alpha $a --T0 1e-3 --grid $g --steady-tol 1e-9 --json --out "$D" >"$D.json" 2>"$D.err"; rc=$?
  w=$(echo "$(now) $w0" | awk '{printf "%.1f", $1-$2}')
  Tc=$(jv "$D.json" T_st 1); mc=$(jv "$D.json" mass_err_max 1); th=$(jv "$D.json" t_handoff 1)
  note "alpha = $a, T0 = 1e-3 (coldstart, N = $g, hand-off at t = $th): rc=$rc T_st = $Tc KINSOL $Tk rel $(awk -v a="$Tc" -v b="$Tk" 'BEGIN{printf "%.2g", a/b-1}') max|mass_err| $mc edge max $(jv "$D.json" tail_max 1) wall $w s"
  [ $rc -eq 0 ] || bad "alpha = $a, T0 = 1e-3 exited $rc: $(grep -m1 'coldstart T0' "$D.err")"
  [ "$(jv "$D.json" steady 1)" = true ] || bad "alpha = $a, T0 = 1e-3: steady state not reached"
  rel_ok "$Tc" "$Tk" 1e-6 || bad "alpha = $a, T0 = 1e-3: T_st = $Tc, KINSOL $Tk"
  abs_ok "${mc:-1}" 1e-12 || bad "alpha = $a, T0 = 1e-3: mass error $mc"
  finite_files "$D"
done

[ $fail -eq 0 ] && echo PASSED || echo FAILED
exit $fail
