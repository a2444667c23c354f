# Tests: labels "quick" (every CI run) and "long"; each module's tests live in
# tests/<module>.cmake.  ks_add_test(name source label [args...]).
# Some tests call FFTW and GSL themselves (fftw_malloc, GSL's error handler,
# reference quadratures); the library keeps those dependencies private, so
# the tests link them directly.
function(ks_add_test name src label)
  add_executable(${name} ${src})
  ks_target_flags(${name})
  target_link_libraries(${name} PRIVATE kinsolve KS::fftw3 GSL::gsl m)
  add_test(NAME ${name} COMMAND ${name} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS "${label}")
endfunction()

# Layer rule of src/core (issue 13): no output/app header, no system, popen,
# getenv or fopen.  Names each offending FILE:LINE.
add_test(NAME layer_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layer_check.sh
         ${PROJECT_SOURCE_DIR}/src/core)
set_tests_properties(layer_check PROPERTIES LABELS quick)

# Install tree: tests/install_check.sh installs into a temporary prefix and
# builds programs against it with pkg-config and with find_package(kinsolve).
# The full build registers it in cli.cmake (install_pkgconfig: it compares
# with the CLI); the core-only build, which has no CLI, registers it here.
# Never under sanitizers: the programs are built plainly.
if(KS_CORE_ONLY AND NOT KS_SANITIZE)
  add_test(NAME install_check_core COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh
           ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR} -)
  set_tests_properties(install_check_core PROPERTIES LABELS quick)
endif()

if(KS_CORE_ONLY)
  return()
endif()

set(KS_CLI $<TARGET_FILE:kinsolve_cli>)

foreach(mod model sonine cli collision dsmc solver scene bench table fuzz coldstart memory spectrum mpi)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${mod}.cmake OPTIONAL)
endforeach()
