# Sourced by the reliability tests.  check_tsv_dir DIR [interrupted]:
# every file under its final name in DIR is complete: a *.tsv has a header
# line, every data row has the header's number of fields, the file ends
# with a newline, and an "# INCOMPLETE:" line can only be the last line
# (with "interrupted": it must say "interrupted").  Prints what is wrong;
# returns the number of bad files.  Temp files (*.tmp-*) are skipped.
check_tsv_dir() {
  local dir=$1 want=${2:-} bad=0 f
  for f in "$dir"/*.tsv; do
    [ -e "$f" ] || continue
    if [ -n "$(tail -c1 "$f")" ]; then echo "  $f: no final newline"; bad=$((bad + 1)); continue; fi
    awk -v want="$want" '
      /^#/ { if (inc) { print FILENAME ": a line after # INCOMPLETE"; bad = 1 }
             if ($0 ~ /^# INCOMPLETE:/) { inc = 1; if (want != "" && $0 !~ /interrupted/) { print FILENAME ": " $0; bad = 1 } }
             next }
      !hdr { hdr = NF; next }
      { if (inc) { print FILENAME ": a row after # INCOMPLETE"; bad = 1 }
        if (NF != hdr) { print FILENAME ":" NR ": " NF " fields, header has " hdr; bad = 1 } }
      END { if (!hdr) { print FILENAME ": no header line"; bad = 1 } exit bad }' "$f" || bad=$((bad + 1))
  done
  return $bad
}
