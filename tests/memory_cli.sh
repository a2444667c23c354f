#!/usr/bin/env bash
# kinsolve mpemba / kovacs refuse bad input: exit 2, a message naming the
# option, nothing left in the output folder.  Usage: memory_cli.sh KINSOLVE
set -u
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
fails=0; passes=0
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_mem.XXXXXX")
trap 'rm -rf "$work"' EXIT
expect_usage() { # OPTION-named-in-message cmd...
  local opt=$1; shift
  local out="$work/out"
  rm -rf "$out"
  (cd "$work" && "$bin" "$@" --out "$out" >"$work/stdout" 2>"$work/stderr")
  local rc=$? ok=1
  [ "$rc" -eq 2 ] || ok=0
  grep -q -- "$opt" "$work/stderr" || ok=0
  [ ! -e "$out" ] || ok=0
  if [ $ok -eq 1 ]; then passes=$((passes+1)); else
    fails=$((fails+1)); echo "FAIL: kinsolve $* -> status $rc, stderr: $(head -c 300 "$work/stderr")"; fi
}
expect_usage --hot mpemba --hot 40,-0.1            # negative a2: sonine:A2 is negative at large c
expect_usage --hot mpemba --hot 40,1.01            # above 4/(d+2) = 1 in 2D
expect_usage --cold mpemba --dim 3 --cold 20,0.9   # above 4/(d+2) = 0.8 in 3D
expect_usage --hot mpemba --hot 10,0.5 --cold 20,0 # T0_hot must exceed T0_cold
expect_usage --hot mpemba --hot 40                 # not a pair
expect_usage --alpha mpemba --alpha 1              # no finite T_st
expect_usage --ratios mpemba --map --ratios 1.5 --da2 0.5 --cold-ratio 2
expect_usage --da2 mpemba --map --ratios 2.1 --da2 1.5
expect_usage --map mpemba --map --ratios 2.1
expect_usage --dsmc-nout mpemba --dsmc-tmax 1 --dsmc-nout 1
expect_usage --bogus mpemba --bogus
expect_usage --alpha1 kovacs --alpha1 1
expect_usage --alpha2 kovacs --alpha2 0
expect_usage --alpha2 kovacs --alpha1 0.5 --alpha2 0.5
expect_usage --a2 kovacs --a2 -0.2
expect_usage --T0 kovacs --T0 0
expect_usage --bogus kovacs --bogus 1
expect_usage "never passes" kovacs --grid 16 --T0 10   # T_st(0.5) ~ 3.7 and T0 = 10 both below T_st(0.8) ~ 21
echo "memory_cli: $passes passed, $fails failed"
exit $((fails > 0))
