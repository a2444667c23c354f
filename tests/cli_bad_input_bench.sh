#!/usr/bin/env bash
# kinsolve bench: every bad option exits with status 2, names the option on
# stderr, and leaves no output folder behind.
# Usage: cli_bad_input_bench.sh KINSOLVE
set -u
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_bench_bad.XXXXXX")
trap 'rm -rf "$work"' EXIT
fails=0
expect_usage() { # option-named-in-message args...
  local opt=$1; shift
  rm -rf "$work/out"
  (cd "$work" && "$bin" bench "$@" --out "$work/out" >"$work/stdout" 2>"$work/stderr")
  local rc=$? ok=1
  [ "$rc" -eq 2 ] || ok=0
  grep -q -- "$opt" "$work/stderr" || ok=0
  [ ! -e "$work/out" ] || ok=0
  if [ $ok -eq 0 ]; then
    fails=$((fails + 1))
    echo "FAIL: kinsolve bench $* -> status $rc, stderr: $(head -c 300 "$work/stderr")"
  fi
}
expect_usage --repeat --repeat 4
expect_usage --repeat --repeat 1001
expect_usage --repeat --repeat 5.5
expect_usage --repeat --repeat ""
expect_usage --repeat --repeat
expect_usage --only --only foo
expect_usage --only --only operator,
expect_usage --only --only ""
expect_usage --only --only operator,,dsmc
expect_usage --threads --threads 0
expect_usage --threads --threads two
expect_usage --bogus --bogus
expect_usage --quick --quick=1
# the range is stated in the message
"$bin" bench --repeat 3 --out "$work/out" 2>"$work/stderr" >/dev/null
grep -q '5' "$work/stderr" && grep -q '1000' "$work/stderr" || { fails=$((fails + 1)); echo "FAIL: range not in '$(cat "$work/stderr")'"; }
# --help works and exits 0
"$bin" bench --help >"$work/help" 2>&1 || { fails=$((fails + 1)); echo "FAIL: --help status"; }
grep -q -- '--quick' "$work/help" || { fails=$((fails + 1)); echo "FAIL: --help text"; }
[ "$fails" -eq 0 ] && echo "cli_bad_input_bench: all cases passed"
exit $((fails > 0))
