# Fuzz harnesses (tests/fuzz, docs/fuzzing.md) replayed without libFuzzer:
# fuzz_replay_<name> runs every committed corpus and regression input once
# through the harness (tiny main in tests/fuzz/replay_main.c), in the normal
# build and under -DKS_SANITIZE=ON.  The libFuzzer builds: -DKS_FUZZ=ON
# (cmake/KsFuzz.cmake).
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/harnesses.cmake)
foreach(h ${KS_FUZZ_HARNESSES})
  add_executable(fuzz_replay_${h} ${KS_FUZZ_DIR}/replay_main.c)
  ks_fuzz_harness(fuzz_replay_${h} ${h})
  target_compile_options(fuzz_replay_${h} PRIVATE -Wall -Wextra)
  set(inputs ${KS_FUZZ_DIR}/corpus/${h})
  if(EXISTS ${KS_FUZZ_DIR}/regressions/${h})
    list(APPEND inputs ${KS_FUZZ_DIR}/regressions/${h})
  endif()
  add_test(NAME fuzz_replay_${h} COMMAND fuzz_replay_${h} ${inputs})
  set_tests_properties(fuzz_replay_${h} PROPERTIES LABELS quick)
endforeach()
