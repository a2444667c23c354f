#!/usr/bin/env bash
# Layer rule of the core (issue 13): no file under src/core includes an
# output or app header (ks_io.h, ks_scene.h, ks_bench.h) or calls system,
# popen, getenv or fopen.  Comments and string literals are ignored; each
# violation is printed as FILE:LINE: text.
#   layer_check.sh SRC_CORE_DIR
set -eu
dir=${1:?usage: layer_check.sh SRC_CORE_DIR}
status=0
while IFS= read -r -d '' f; do
  awk -v file="src/core/${f#"$dir"/}" '
    # Strip /* */ and // comments and "..." / '\''.'\'' literals, keeping line numbers.
    {
      raw = $0; out = ""; i = 1; n = length(raw)
      while (i <= n) {
        c = substr(raw, i, 1); c2 = substr(raw, i, 2)
        if (incomment) { if (c2 == "*/") { incomment = 0; i += 2 } else i++; continue }
        if (c2 == "/*") { incomment = 1; i += 2; continue }
        if (c2 == "//") break
        if (c == "\"" || c == "'\''") {
          q = c; lit = c; i++
          while (i <= n && substr(raw, i, 1) != q) { if (substr(raw, i, 1) == "\\") { lit = lit substr(raw, i, 1); i++ } lit = lit substr(raw, i, 1); i++ }
          i++
          # keep the header name of an #include "..."
          out = out (out ~ /^[ \t]*#[ \t]*include[ \t]*$/ ? lit q : q q)
          continue
        }
        out = out c; i++
      }
      if (out ~ /^[ \t]*#[ \t]*include[ \t]*[<"](kinsolve\/)?ks_(io|scene|bench)\.h[>"]/) {
        printf "%s:%d: includes an output/app header: %s\n", file, NR, raw; bad = 1
      }
      if (match(out, /(^|[^A-Za-z0-9_.>])(system|popen|getenv|fopen)[ \t]*\(/)) {
        printf "%s:%d: calls a process/environment/file function: %s\n", file, NR, raw; bad = 1
      }
    }
    END { exit bad }' "$f" || status=1
done < <(find "$dir" -type f \( -name '*.c' -o -name '*.h' \) -print0 | sort -z)
if [ "$status" -ne 0 ]; then
  echo "layer_check: src/core must not do I/O, run processes or read the environment (see issue 13)"
else
  echo "layer_check: src/core is clean"
fi
exit "$status"
