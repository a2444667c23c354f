#!/usr/bin/env bash
# Runs examples/sonine_steady and compares its T_st with a reference: the
# value `kinsolve sonine --json` prints (CLI given), or else 21.159745, the
# stored value of `kinsolve sonine --json` (d = 2, alpha = 0.8), to 1e-6.
#   run_example.sh EXAMPLE CLI|-
set -eu
ex=$1 cli=$2
out=$("$ex") || { echo "$out"; echo "FAIL: $ex exited non-zero"; exit 1; }
echo "$out"
got=$(printf '%s\n' "$out" | sed -n 's/^T_st = \([-0-9.eE]*\)$/\1/p')
if [ "$cli" = "-" ]; then
  want=21.159745 tol=1e-6
else
  want=$("$cli" sonine --json 2>/dev/null | sed -n 's/.*"T_st": *\([-0-9.eE]*\).*/\1/p')
  tol=1e-8
fi
awk -v g="$got" -v w="$want" -v t="$tol" 'BEGIN{d=g-w; if(d<0)d=-d; exit !(g!="" && w!="" && d<=t)}' ||
  { echo "FAIL: example T_st=$got, reference $want (tolerance $tol)"; exit 1; }
echo "example: T_st = $got agrees with $want"
