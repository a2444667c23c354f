#!/usr/bin/env bash
# Interruption (issue 15 item 3): real runs of `solve` and `dsmc` killed at
# K random moments each (default 20; SIGKILL, SIGINT and SIGTERM in turn).
#  * SIGINT/SIGTERM: exit 130/143 (or 0 when the run had already finished),
#    within 30 s of the signal (one output interval; generous for a loaded
#    machine), no temp file left, every file complete: whole rows, and an
#    "# INCOMPLETE: interrupted ..." line only as the last line;
#  * SIGKILL: no partial file under a final name (only complete files and
#    temp files *.tmp-PID-*); the same command run again in the same folder
#    succeeds, leaves every file complete and unmarked, and removes the
#    dead run's temp files.
# Usage: cli_kill.sh KINSOLVE [K] [SEED]
set -u
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
K=${2:-20}
RANDOM=${3:-15}
. "$(dirname "$0")/ks_files_check.sh"
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_kill.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
passes=0 fails=0 nint=0 nkill=0 nfinished=0
ok() { passes=$((passes + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }

cmds=("solve --grid 32 --T0 200,10 --no-plot --quiet"
      "dsmc --particles 500 --runs 1000 --seed 3 --quiet")
sigs=(KILL INT TERM)
for c in "${cmds[@]}"; do
  # the full run's duration sets the range of the random moments
  t0=$(date +%s%N)
  "$bin" $c --out full > /dev/null 2>&1 || bad "$c: the reference run failed"
  dur=$(( ($(date +%s%N) - t0) / 1000000 ))   # ms
  [ "$dur" -lt 200 ] && dur=200
  for ((i = 0; i < K; i++)); do
    sig=${sigs[$((i % 3))]}
    delay=$((RANDOM % dur))
    d=run_$i
    rm -rf "$d"
    "$bin" $c --out "$d" > /dev/null 2> "$d.err" &
    pid=$!
    sleep "$(printf '%d.%03d' $((delay / 1000)) $((delay % 1000)))"
    ts=$(date +%s%N)
    if ! kill -"$sig" "$pid" 2> /dev/null; then # finished first
      wait "$pid"; nfinished=$((nfinished + 1))
      check_tsv_dir "$d" || bad "$c: finished run has a bad file"
      ok; continue
    fi
    wait "$pid"; rc=$?
    waited=$(( ($(date +%s%N) - ts) / 1000000 ))
    case $sig in
      KILL)
        nkill=$((nkill + 1))
        [ $rc -eq 137 ] || [ $rc -eq 0 ] || bad "$c: SIGKILL at $delay ms: exit $rc"
        [ -d "$d" ] || mkdir "$d"
        check_tsv_dir "$d" || { bad "$c: SIGKILL at $delay ms left a partial file ($(ls "$d" | tr '\n' ' '))"; continue; }
        "$bin" $c --out "$d" > /dev/null 2>&1 || { bad "$c: rerun after SIGKILL failed"; continue; }
        check_tsv_dir "$d" || { bad "$c: rerun after SIGKILL: bad file"; continue; }
        if grep -l "^# INCOMPLETE" "$d"/*.tsv > /dev/null 2>&1; then bad "$c: rerun marked incomplete"; continue; fi
        if ls "$d" | grep -q '\.tmp-'; then bad "$c: rerun left temp files: $(ls "$d" | grep '\.tmp-')"; continue; fi
        ok ;;
      INT|TERM)
        nint=$((nint + 1))
        want=$([ $sig = INT ] && echo 130 || echo 143)
        if [ $rc -ne "$want" ] && [ $rc -ne 0 ]; then bad "$c: SIG$sig at $delay ms: exit $rc (want $want): $(tail -2 "$d.err")"; continue; fi
        [ "$waited" -le 30000 ] || bad "$c: SIG$sig: stopped $waited ms after the signal"
        if [ -d "$d" ]; then
          check_tsv_dir "$d" interrupted || { bad "$c: SIG$sig at $delay ms: bad file"; continue; }
          if ls "$d" | grep -q '\.tmp-'; then bad "$c: SIG$sig left temp files"; continue; fi
        fi
        echo "  $c: SIG$sig at $delay ms: exit $rc after $waited ms; $(cat "$d"/*.tsv 2>/dev/null | grep -c '^# INCOMPLETE: interrupted') file(s) marked"
        ok ;;
    esac
  done
done
echo "kill: $passes passed, $fails failed ($nkill SIGKILL, $nint SIGINT/SIGTERM, $nfinished finished before the signal)"
[ $fails -eq 0 ]
