#!/usr/bin/env bash
# Every bad-input case must exit with status 2, print a message naming the
# option on stderr, and leave nothing behind in the output folder.
# Usage: cli_bad_input.sh KINSOLVE COMMAND [COMMAND...]   (commands: sonine solve ...)
set -u
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1"); shift
fails=0; passes=0
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_cli.XXXXXX")
trap 'rm -rf "$work"' EXIT

expect_usage() { # cmd... ; the last word names the option expected in the message
  local opt=$1; shift
  local out="$work/out"
  rm -rf "$out"
  (cd "$work" && "$bin" "$@" --out "$out" >"$work/stdout" 2>"$work/stderr")
  local rc=$?
  local ok=1
  [ "$rc" -eq 2 ] || ok=0
  grep -q -- "$opt" "$work/stderr" || ok=0
  [ ! -e "$out" ] || ok=0
  [ -z "$(ls -A "$work" | grep -vE '^(stdout|stderr)$')" ] || ok=0
  if [ $ok -eq 1 ]; then passes=$((passes+1)); else
    fails=$((fails+1)); echo "FAIL: kinsolve $* -> status $rc, stderr: $(head -c 300 "$work/stderr")"; fi
}

for cmd in "$@"; do
  c=(); [ "$cmd" = "default" ] || c=("$cmd")
  expect_usage --alpha "${c[@]}" --alpha 0
  expect_usage --alpha "${c[@]}" --alpha 1.5
  expect_usage --alpha "${c[@]}" --alpha -0.3
  expect_usage --alpha "${c[@]}" --alpha nan
  expect_usage --alpha "${c[@]}" --alpha inf
  expect_usage --alpha "${c[@]}" --alpha 0.8x
  expect_usage --alpha "${c[@]}" --alpha ""
  expect_usage --alpha "${c[@]}" --alpha=
  expect_usage --alpha "${c[@]}" --alpha 1e999
  expect_usage --dim "${c[@]}" --dim 4
  expect_usage --dim "${c[@]}" --dim 1
  expect_usage --dim "${c[@]}" --dim 2.5
  expect_usage --ge "${c[@]}" --ge 0
  expect_usage --ge "${c[@]}" --ge -1
  expect_usage --T0 "${c[@]}" --T0 0
  expect_usage --T0 "${c[@]}" --T0 -5
  expect_usage --T0 "${c[@]}" --T0 NaN
  expect_usage --bogus "${c[@]}" --bogus 3
  expect_usage --alpha "${c[@]}" --alpha
done
for cmd in "$@"; do
  case "$cmd" in
    sonine)
      expect_usage --nout sonine --nout 1
      expect_usage --tmax sonine --tmax 0
      expect_usage --T0 sonine --T0 200,x ;;
    solve|default)
      c=(); [ "$cmd" = "default" ] || c=("$cmd")
      expect_usage --grid "${c[@]}" --grid 7
      expect_usage --grid "${c[@]}" --grid 513
      expect_usage --grid "${c[@]}" --grid 64.5 ;;
  esac
done
# --version and --help succeed and say something.
"$bin" --version | grep -q "SUNDIALS" && passes=$((passes+1)) || { fails=$((fails+1)); echo "FAIL: --version"; }
"$bin" --help | grep -q "Usage" && passes=$((passes+1)) || { fails=$((fails+1)); echo "FAIL: --help"; }
for cmd in "$@"; do
  [ "$cmd" = default ] && continue
  "$bin" "$cmd" --help | grep -q "Usage" && passes=$((passes+1)) || { fails=$((fails+1)); echo "FAIL: $cmd --help"; }
done
"$bin" nosuchcommand >/dev/null 2>&1; [ $? -eq 2 ] && passes=$((passes+1)) || { fails=$((fails+1)); echo "FAIL: unknown command status"; }
echo "cli: $passes passed, $fails failed"
[ $fails -eq 0 ]
