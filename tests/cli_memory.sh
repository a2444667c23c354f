#!/usr/bin/env bash
# Memory guards (issue 15 item 2).  1. Requests that cannot fit are refused
# fast (exit 2, a message with the estimate and the limit, no output folder);
# 2. --max-memory / --max-time are parsed strictly; 3. under `ulimit -v`
# (the guard bypassed with --max-memory 1T, so that the allocations really
# fail) every exit is 0, 1 or 2 with a message, never a signal or a hang,
# and no partial file appears under a final name.
set -u
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
. "$(dirname "$0")/ks_files_check.sh"
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_memory.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
passes=0 fails=0
ok() { passes=$((passes + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

# 1. refusals, before anything is allocated or written.  The bound is on the
#    CPU time (user + sys, bash's `time`), not the wall time, which a loaded
#    machine stretches: the refusal allocates nothing, but the estimate of a
#    large 2D grid computes the operator's low-rank SVD to know its rank
#    (1.8 s CPU at N = 512, measured); 5 s is that with a margin.
refuse() { # refuse PATTERN ARGS...
  local pat=$1; shift
  local TIMEFORMAT='%3U %3S' rc cpu
  cpu=$( { time "$bin" "$@" --out r > /dev/null 2> err; echo "rc=$?" > rcfile; } 2>&1 | awk '{ printf "%.3f", $1 + $2 }')
  rc=$(sed 's/rc=//' rcfile)
  if [ "$rc" -ne 2 ]; then bad "$* exited $rc (want 2)"; return; fi
  if ! grep -q "$pat" err; then bad "$*: no '$pat' in: $(cat err)"; return; fi
  if [ -e r ]; then bad "$*: created the output folder"; rm -rf r; return; fi
  if awk -v d="$cpu" 'BEGIN { exit !(d > 5) }'; then bad "$*: took $cpu s CPU"; return; fi
  ok
}
refuse "needs an estimated .* more than the limit of" solve --dim 3 --grid 512
refuse "needs an estimated .* more than the limit of" --max-memory 64M solve --grid 256
refuse "more than --max-time" dsmc --particles 10000000 --runs 1000000000
refuse "more than --max-time" --max-time 1m dsmc --particles 100000 --runs 100000
refuse "needs an estimated" --max-memory 100M dsmc --particles 10000000 --runs 10 --threads 2
refuse "needs an estimated" --max-memory 20M scene fig2 --set solver.grid=256
refuse "needs an estimated" --max-memory 64M table --grid 256
refuse "needs an estimated" --max-memory 64M mpemba --grid 512
refuse "needs an estimated" --max-memory 64M mpemba --map --ratios 2.1 --da2 0.5 --grid 512
refuse "needs an estimated" --max-memory 64M kovacs --grid 512
refuse "needs an estimated" --max-memory 64M steady --grid 512
refuse "needs an estimated" --max-memory 64M spectrum --grid 512
refuse "needs an estimated" --max-memory 64M coldstart --grid 256
refuse "needs an estimated" --max-memory 32M operator --dim 3 --grid 128
refuse "needs an estimated" --max-memory 32M bench --quick

# 2. strict parsing of the global options
for v in "" 2X 1e9 -1G 0.5K 1M5 " 1G" "1G " 1.G .5G 2GB 99999999999999999999G 2000000G; do
  "$bin" --max-memory "$v" sonine --out r > /dev/null 2> err; rc=$?
  if [ $rc -eq 2 ] && grep -q "max-memory" err && [ ! -e r ]; then ok; else bad "--max-memory '$v': exit $rc"; fi
done
for v in "" 0 -1 1x 1e3 10y 40000d nan inf; do
  "$bin" --max-time "$v" sonine --out r > /dev/null 2> err; rc=$?
  if [ $rc -eq 2 ] && grep -q "max-time" err && [ ! -e r ]; then ok; else bad "--max-time '$v': exit $rc"; fi
done
rm -rf r
for v in 512M 2G 1.5G 1048576 3T; do
  "$bin" --max-memory "$v" sonine --out r > /dev/null 2> err || bad "--max-memory $v refused: $(cat err)"
  ok
done
"$bin" sonine --max-time 12h --out r > /dev/null 2>&1 || bad "--max-time after the command refused"

if [ "${2:-}" != "--sweep" ]; then
  echo "memory: $passes passed, $fails failed (the ulimit -v sweep: --sweep, ctest cli_memory_sweep)"
  [ $fails -eq 0 ]
  exit
fi

# 3. failing allocations: a sweep of address-space limits (KiB) across the
#    set-up of a 256^2 solver (~118 MB needed) and of a 10^7-particle DSMC
sweep() { # sweep NAME LIMITS -- ARGS...
  local name=$1; shift
  local lims=()
  while [ "$1" != "--" ]; do lims+=("$1"); shift; done
  shift
  for lim in "${lims[@]}"; do
    rm -rf u
    ( ulimit -v "$lim"; exec timeout 300 "$bin" --max-memory 1T "$@" --out u ) > /dev/null 2> err
    rc=$?
    if [ $rc -gt 2 ]; then bad "$name under ulimit -v $lim: exit $rc (signal or hang): $(tail -2 err)"; continue; fi
    if [ $rc -ne 0 ] && ! grep -qiE "out of memory|cannot|Thread creation failed" err; then
      bad "$name under ulimit -v $lim: exit $rc without a clear message: $(tail -2 err)"; continue
    fi
    if [ -d u ] && ! check_tsv_dir u; then bad "$name under ulimit -v $lim: partial file"; continue; fi
    ok
  done
}
sweep solve 60000 90000 100000 104000 108000 112000 116000 125000 -- \
  solve --grid 256 --T0 10 --smax 0.5 --no-plot --quiet
sweep dsmc 60000 120000 160000 200000 -- \
  dsmc --particles 10000000 --runs 2 --tmax 0.001 --nout 2 --threads 2 --quiet

echo "memory: $passes passed, $fails failed"
[ $fails -eq 0 ]
