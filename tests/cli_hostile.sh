#!/usr/bin/env bash
# Outside text is data (issue 15 item 4): hostile output folders and scene
# values reach gnuplot only as quoted literals.  For every payload and every
# command that draws figures, the figures are drawn (valid PNGs) or cleanly
# refused (non-zero status, a message, no PNG or temp file under the final
# name), and no payload ever runs: no marker file appears anywhere.
set -u
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
work=$(mktemp -d "${TMPDIR:-/tmp}/ks_hostile.XXXXXX")
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
passes=0 fails=0
nl=$'\n'
payloads=(
  "x'; system('touch PWNED'); print '"
  "x\"; system(\"touch PWNED\"); print \""
  "\$(touch PWNED)"
  "\`touch PWNED\`"
  "a'${nl}system('touch PWNED')${nl}print 'b"
  "x' . system('touch PWNED') . '"
  "@PWNED; ! touch PWNED"
  "q'';system('touch PWNED');'"
  "back\\'; system('touch PWNED'); #"
  "semi;colon|pipe&amp>gt<lt"
)
pngs_ok() { # dir: every PNG present is a real PNG; no temp files left
  local d=$1 f
  for f in "$d"/*.png; do
    [ -e "$f" ] || continue
    head -c 8 "$f" | od -An -tx1 | tr -d ' \n' | grep -q '^89504e470d0a1a0a$' || return 1
  done
  ! ls "$d" 2>/dev/null | grep -q '\.tmp'
}
verdict() { # name status dir expected_pngs...
  local name=$1 rc=$2 d=$3; shift 3
  local drawn=1 p
  for p in "$@"; do [ -s "$d/$p" ] || drawn=0; done
  if [ -n "$(find "$work" -name 'PWNED*' -print -quit)" ]; then
    fails=$((fails+1)); echo "FAIL ($name): a payload ran"; find "$work" -name 'PWNED*' -delete
  elif ! pngs_ok "$d"; then
    fails=$((fails+1)); echo "FAIL ($name): invalid PNG or temp file left in '$d'"
  elif [ "$rc" -eq 0 ] && [ $drawn -eq 1 ]; then passes=$((passes+1))
  elif [ -s err ] && [ $drawn -eq 0 ] && grep -q -i "error\|warning" err; then passes=$((passes+1))
  else
    fails=$((fails+1)); echo "FAIL ($name): status $rc, drawn $drawn: $(head -3 err)"
  fi
}
i=0
for p in "${payloads[@]}"; do
  i=$((i+1))
  d="$work/s$i-$p"
  "$bin" sonine --out "$d" >/dev/null 2>err; verdict "sonine $i" $? "$d" sonine_fig1.png sonine_temperature.png
  d="$work/d$i-$p"
  "$bin" dsmc --particles 50 --runs 2 --tmax 0.5 --nout 4 --plot --hist --out "$d" >/dev/null 2>err
  verdict "dsmc $i" $? "$d" dsmc_T.png dsmc_a2.png dsmc_hist.png
  # A scene file holds one value per line, so newline payloads cannot be written into one.
  case $p in *"$nl"*) continue ;; esac
  d="x$i-$p"
  printf 'alpha = 0.8\nstate = gauss 10\nmodules = sonine\ntmax = 1\nout = %s\n' "$d" > "evil$i.scene"
  dd=${d%%#*}; dd=${dd%"${dd##*[! ]}"} # '#' starts a comment in a scene file
  "$bin" --scene "evil$i.scene" >/dev/null 2>err; verdict "scene file $i" $? "$work/$dd" scene.png
  d="y$i-$p"
  "$bin" scene fig1 --set "out=$d" --set sonine.points=50 >/dev/null 2>err; verdict "scene --set out $i" $? "$work/$d" fig1.png
done
echo "cli_hostile: $passes passed, $fails failed"
[ $fails -eq 0 ]
