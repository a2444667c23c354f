#!/usr/bin/env bash
# kinsolve bench --quick on the operator and scaling parts; checks the
# measured numbers that are known independently:
#  * Gaussian moments (3.14)/(A3) at d = 2, N = 64, 24 directions: error < 1e-8
#    (the operator test asserts 1e-7; measured ~4e-9), and > 0 (measured, not copied);
#  * spectral convergence: the N = 64 error is < 1e-3 of the N = 32 error;
#  * the bigauss reference error falls with the number of directions at N = 64
#    (8 -> 24) and is < 1e-3 at 24 directions;
#  * every timed row: min <= median <= max, FFT bound > 0, wall >= 0.5 x FFT bound;
#  * fitted scaling exponent for d = 2 >= 1.6 (N^2 ln N gives ~2.27 on 16..128); no
#    upper bound: on a shared machine the larger grids' times stretch with the load
#    (3.08 measured at load 16 on 2 cores), and a benchmark is not a timed test;
#  * the files carry the machine lines and the JSON summary says ok.
# Usage: bench_quick.sh KINSOLVE
set -u
bin=$1
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_bench.XXXXXX")
trap 'rm -rf "$work"' EXIT
fails=0
fail() { echo "FAIL: $*"; fails=$((fails + 1)); }

"$bin" bench --quick --only operator,scaling --repeat 5 --no-plot --json --out "$work/b" \
  >"$work/json" 2>"$work/err"
rc=$?
[ "$rc" -eq 0 ] || { fail "kinsolve bench exit status $rc"; cat "$work/err"; exit 1; }
grep -q '"status": *"ok"' "$work/json" || fail "JSON status not ok"
op=$work/b/bench_operator.tsv
sc=$work/b/bench_scaling_fit.tsv
for f in "$op" "$sc" "$work/b/bench_scaling.tsv" "$work/b/bench_tables.md"; do
  [ -s "$f" ] || fail "missing $f"
done
for k in '^# uname: ' '^# cpu: ' '^# compiler: ' '^# versions: kinsolve'; do
  grep -q "$k" "$op" || fail "no '$k' line in bench_operator.tsv"
done
grep -q INCOMPLETE "$op" && fail "bench_operator.tsv marked incomplete"

# col(file, name): column index of name in the header line
col() { awk -F'\t' -v n="$2" '!/^#/ { for (i = 1; i <= NF; i++) if ($i == n) { print i; exit } }' "$1"; }
get() { # file dim N dirs column -> value
  awk -F'\t' -v d="$2" -v n="$3" -v k="$4" -v c="$(col "$1" "$5")" -v cd="$(col "$1" dirs)" \
    '!/^#/ && $1 == d && $2 == n && $cd == k { print $c; exit }' "$1"
}
check() { # description awk-expression (x, y bound)
  awk -v x="$2" -v y="$3" "BEGIN { exit !($4) }" || fail "$1 (x = $2, y = $3)"
}
g64=$(get "$op" 2 64 24 err_gauss)
g32=$(get "$op" 2 32 24 err_gauss)
r64=$(get "$op" 2 64 24 err_ref)
r64d8=$(get "$op" 2 64 8 err_ref)
echo "err_gauss N=64: $g64, N=32: $g32; err_ref N=64 24 dirs: $r64, 8 dirs: $r64d8"
[ -n "$g64" ] && [ -n "$g32" ] && [ -n "$r64" ] && [ -n "$r64d8" ] || fail "rows d=2 N=32/64 missing"
check "Gaussian moment error at N=64, 24 dirs below 1e-8 and positive" "$g64" 0 "x < 1e-8 && x > 0"
check "spectral convergence N=32 -> 64" "$g64" "$g32" "x < 1e-3 * y"
check "bigauss reference error at N=64, 24 dirs below 1e-3" "$r64" 0 "x < 1e-3 && x > 0"
check "bigauss reference error falls from 8 to 24 directions" "$r64" "$r64d8" "x < y"

for f in "$op" "$work/b/bench_scaling.tsv"; do
  bad=$(awk -F'\t' -v a="$(col "$f" wall_ms_min)" -v m="$(col "$f" wall_ms_med)" -v b="$(col "$f" wall_ms_max)" \
    -v fb="$(col "$f" fft_bound_ms)" \
    '!/^#/ && $1 ~ /^[0-9]/ { if (!($a <= $m && $m <= $b && $fb > 0 && $m >= 0.5 * $fb)) n++ } END { print n + 0 }' "$f")
  [ "$bad" -eq 0 ] || fail "$bad rows of $(basename "$f") violate min <= median <= max or the FFT bound"
done

p2=$(awk -F'\t' '!/^#/ && $1 == 2 { print $2 }' "$sc")
pe=$(awk -F'\t' '!/^#/ && $1 == 2 { print $4 }' "$sc")
echo "scaling d=2: p = $p2 (N^2 ln N: $pe)"
check "fitted exponent d=2 >= 1.6" "${p2:-0}" 0 "x >= 1.6"
check "N^2 ln N exponent on N = 16..128 near 2.27" "${pe:-0}" 0 "x > 2.2 && x < 2.35"

[ "$fails" -eq 0 ] && echo "bench_quick: all checks passed"
exit $((fails > 0))
