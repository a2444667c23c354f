# Tests: labels "quick" (every CI run) and "long"; each module's tests live in
# tests/<module>.cmake.  ks_add_test(name source label [args...]).
function(ks_add_test name src label)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE kinsolve)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  add_test(NAME ${name} COMMAND ${name} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${label}")
endfunction()

set(KS_CLI $<TARGET_FILE:kinsolve_cli>)
foreach(mod model sonine cli collision dsmc solver scene bench table fuzz)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${mod}.cmake OPTIONAL)
endforeach()
