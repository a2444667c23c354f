# The fuzz harnesses (tests/fuzz/fuzz_<name>.c), shared by tests/fuzz.cmake
# (corpus replay tests) and cmake/KsFuzz.cmake (libFuzzer builds).
# ks_fuzz_harness(target name) adds the sources and includes a harness needs
# beyond the library: opts compiles the CLI's src/cli/opts.c.
set(KS_FUZZ_HARNESSES scene init table opts)
set(KS_FUZZ_DIR ${CMAKE_CURRENT_LIST_DIR})
get_filename_component(KS_FUZZ_TOP ${CMAKE_CURRENT_LIST_DIR}/../.. ABSOLUTE)

function(ks_fuzz_harness target name)
  target_sources(${target} PRIVATE ${KS_FUZZ_DIR}/fuzz_${name}.c)
  target_include_directories(${target} PRIVATE ${KS_FUZZ_DIR})
  target_link_libraries(${target} PRIVATE kinsolve)
  ks_target_flags(${target})
  if(name STREQUAL "opts")
    target_sources(${target} PRIVATE ${KS_FUZZ_TOP}/src/cli/opts.c)
    target_include_directories(${target} PRIVATE ${KS_FUZZ_TOP}/src/cli)
    target_link_libraries(${target} PRIVATE PkgConfig::JSONC)
  endif()
endfunction()
