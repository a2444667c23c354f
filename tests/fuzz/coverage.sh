#!/usr/bin/env bash
# Line coverage of the readers reached by the committed fuzz corpora:
# builds the replay drivers with clang source-based coverage into BUILD_DIR
# (default build-cov), replays tests/fuzz/corpus/<h> and regressions/<h>,
# and prints llvm-cov's report for each harness's reader sources.
# Usage: tests/fuzz/coverage.sh [HARNESS...]   (needs clang, llvm-14)
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${BUILD_DIR:-build-cov}
cov="-fprofile-instr-generate -fcoverage-mapping"
CC=clang cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_C_FLAGS="$cov" \
  -DCMAKE_EXE_LINKER_FLAGS=-fprofile-instr-generate -DCMAKE_SHARED_LINKER_FLAGS=-fprofile-instr-generate >/dev/null
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(scene init table opts)
for h in "${harnesses[@]}"; do
  cmake --build "$build" -j"$(nproc)" --target "fuzz_replay_$h" >/dev/null
done
lib=$(find "$build" -maxdepth 1 -name 'libkinsolve.so*' -type f | head -1)
for h in "${harnesses[@]}"; do
  # the reader sources, and the reader functions (regex) inside them
  case $h in
    scene) src=(src/app/scene.c) fn='.' ;;
    init) src=(src/core/model.c src/output/solver_out.c) fn='^([a-z_]+[.]c:)?(ks_init_parse|ks_init_a2|ks_snapshot_load) ' ;;
    table) src=(src/output/io.c src/app/scene_run.c) fn='^([a-z_]+[.]c:)?(ks_table_read|table_add_comment|ks_table_col|ks_table_free|scene_from_table|ks_scene_compare_file) ' ;;
    opts) src=(src/cli/opts.c) fn='.' ;;
  esac
  inputs=(tests/fuzz/corpus/$h)
  [ -d tests/fuzz/regressions/$h ] && inputs+=(tests/fuzz/regressions/$h)
  rm -f "$build/$h".profraw
  LLVM_PROFILE_FILE="$build/$h.profraw" "$build/tests/fuzz_replay_$h" "${inputs[@]}" >/dev/null 2>&1
  llvm-profdata-14 merge -sparse "$build/$h.profraw" -o "$build/$h.profdata"
  echo "== $h"
  llvm-cov-14 report "$build/tests/fuzz_replay_$h" -object "$lib" -instr-profile="$build/$h.profdata" \
    -show-functions "${src[@]}" | grep -E "^Name|$fn|^TOTAL" | grep -v '^---'
done
