#!/usr/bin/env bash
# A full disk (issue 15 item 3): outputs written to a small tmpfs (mounted
# in a private user and mount namespace: `unshare -rm`, no real root needed)
# of 4 KiB .. 256 KiB, so that the disk fills at every stage (run rows,
# snapshots, Sonine files, DSMC table); and --json to /dev/full.  Each run
# exits non-zero with a message naming the file and "No space left on
# device" (or exits 0 when everything fitted), and no file under its final
# name is truncated.  Skipped (77) where unshare cannot mount.
set -u
if [ "${1:-}" != "--inside" ]; then
  bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
  if ! unshare -rm true 2> /dev/null; then echo "SKIP: unshare -rm unavailable"; exit 77; fi
  exec unshare -rm "$0" --inside "$bin"
fi
bin=$2
. "$(dirname "$0")/ks_files_check.sh"
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_full.XXXXXX")
trap 'umount "$work/m" 2> /dev/null; rm -rf "$work"' EXIT
cd "$work" || exit 1
mkdir m
passes=0 fails=0 nfull=0
ok() { passes=$((passes + 1)); }
bad() { echo "FAIL: $*"; fails=$((fails + 1)); }
for c in "solve --grid 32 --T0 200,10 --no-plot --quiet" "dsmc --particles 200 --runs 50 --hist --quiet"; do
  for kb in 4 16 32 64 256; do
    mount -t tmpfs -o size=${kb}k tmpfs m || { echo "SKIP: cannot mount tmpfs"; exit 77; }
    "$bin" $c --out m/o > /dev/null 2> err; rc=$?
    if [ $rc -ne 0 ]; then
      nfull=$((nfull + 1))
      if [ $rc -ne 1 ]; then bad "$c on ${kb}k: exit $rc (want 1)"
      elif ! grep -q "m/o" err || ! grep -q "No space left on device" err; then
        bad "$c on ${kb}k: the message does not name the file and the reason: $(grep error err | head -2)"
      else ok; fi
    else ok; fi
    [ -d m/o ] && { check_tsv_dir m/o || bad "$c on ${kb}k: truncated file under its final name"; }
    [ $rc -ne 0 ] && echo "  $c on ${kb}k: exit $rc: $(grep -m1 error err | cut -c1-150)"
    umount m
  done
done
"$bin" sonine --json --out s > /dev/full 2> err; rc=$?
if [ $rc -eq 1 ] && grep -q "standard output" err; then ok; else bad "--json > /dev/full: exit $rc"; fi
echo "full disk: $passes passed, $fails failed ($nfull runs hit the full disk)"
[ $fails -eq 0 ] && [ $nfull -ge 4 ]
