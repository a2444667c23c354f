#!/usr/bin/env bash
# Bad input to scene, figures and compare: status 2, a message, nothing written.
set -u
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_bis.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
passes=0 fails=0
check() { # needle args...
  local needle=$1; shift
  "$bin" "$@" --out "$work/o" >/dev/null 2>err; local rc=$?
  if [ $rc -eq 2 ] && grep -q -- "$needle" err && [ ! -e "$work/o" ]; then passes=$((passes+1))
  else fails=$((fails+1)); echo "FAIL: kinsolve $* -> status $rc: $(cat err)"; fi
}
check "neither a built-in" --scene nosuchscene
check "neither a built-in" scene nosuch.scene
check "solver.grid" --scene fig2 --set solver.grid=4
check "unknown key 'bogus'" --scene fig2 --set bogus=1
check "expected KEY=VALUE" --scene fig2 --set alpha
check "0 < alpha <= 1" --scene fig2 --set alpha=1.5
check "T0" --scene fig2 --set "state=gauss -3"
check "--threads" --scene fig2 --threads 999
check "unknown option" scene fig2 --frob
check "unknown option" figures --frob
check "--threads" figures --threads -1
check "cannot open" compare no_such_file.tsv
printf 't\tT\n0\t1\n' > plain.tsv
check "not a kinsolve DSMC file" compare plain.tsv
printf '# scene: alpha = 3\n# scene: state = gauss 10\nt\tT\tT_se\n0\t1\t0.1\n1\t1\t0.1\n' > badscene.tsv
check "badscene.tsv:" compare badscene.tsv
echo "cli_bad_input_scene: $passes passed, $fails failed"
[ $fails -eq 0 ]
