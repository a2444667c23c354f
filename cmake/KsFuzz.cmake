# Optional libFuzzer builds of the harnesses in tests/fuzz (docs/fuzzing.md):
#   CC=clang cmake -S . -B build-fuzz -DKS_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo
# builds fuzz_<name> (libFuzzer + ASan + UBSan) for every harness, with the
# library instrumented for coverage and the sanitizers.  Needs clang and
# libclang-rt-14-dev (Debian 12); not part of CI, which replays the corpora
# instead (tests/fuzz.cmake).
option(KS_FUZZ "Build the libFuzzer harnesses of tests/fuzz (requires clang)" OFF)
if(KS_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "kinsolve: -DKS_FUZZ=ON needs clang: configure a fresh build folder with CC=clang "
                        "(Debian 12: apt-get install clang libclang-rt-14-dev)")
  endif()
  include(CheckCSourceCompiles)
  set(CMAKE_REQUIRED_FLAGS "-fsanitize=fuzzer")
  check_c_source_compiles("#include <stddef.h>
#include <stdint.h>
int LLVMFuzzerTestOneInput(const uint8_t *d, size_t n) { (void)d; (void)n; return 0; }" KS_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_FLAGS)
  if(NOT KS_HAVE_LIBFUZZER)
    message(FATAL_ERROR "kinsolve: clang cannot link -fsanitize=fuzzer (Debian 12: apt-get install libclang-rt-14-dev)")
  endif()
  set(KS_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)
  target_compile_options(kinsolve PRIVATE -fsanitize=fuzzer-no-link ${KS_FUZZ_SAN})
  target_link_options(kinsolve PUBLIC -fsanitize=address,undefined)
  include(${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/harnesses.cmake)
  foreach(h ${KS_FUZZ_HARNESSES})
    add_executable(fuzz_${h})
    ks_fuzz_harness(fuzz_${h} ${h})
    target_compile_options(fuzz_${h} PRIVATE -fsanitize=fuzzer ${KS_FUZZ_SAN} -Wall -Wextra)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer,address,undefined)
  endforeach()
endif()
