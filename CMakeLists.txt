cmake_minimum_required(VERSION 3.20)
project(kinsolve VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build the kinsolve libraries as shared libraries" ON)
option(KS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KS_WERROR "Treat warnings as errors" OFF)
option(KS_CORE_ONLY "Build only the core library (no output, app, CLI; no json-c, no gnuplot)" OFF)
# -DKS_MPI=ON: an MPI-enabled kinsolve (docs/mpi.md): `mpirun -np K kinsolve
# dsmc|table|scene` splits independent runs over the ranks.  The rank logic
# lives in src/app/par.c (compiled without MPI as a one-rank stub otherwise);
# the core never sees MPI.  MPI::MPI_C is linked privately.
option(KS_MPI "Build the MPI variant (Open MPI; docs/mpi.md)" OFF)
if(KS_MPI AND KS_CORE_ONLY)
  message(FATAL_ERROR "kinsolve: KS_MPI=ON needs the app layer; it cannot be combined with KS_CORE_ONLY=ON")
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(KsDependencies)

# Layers (src/): core computes (no files, processes, environment or global
# state); output writes TSV/JSON and figures; app holds scenes, table and
# bench; cli parses and calls.  Explicit lists: a new file is added here.
# The test `layer_check` enforces the core's rule.
set(KS_CORE_SOURCES
  src/core/model.c src/core/collision_grid.c src/core/collision.c
  src/core/solver.c src/core/solver_run.c src/core/solver_steady.c
  src/core/sonine.c src/core/dsmc.c src/core/version.c src/core/symmetry.c src/core/lebedev.c)
set(KS_OUTPUT_SOURCES src/output/io.c src/output/solver_out.c)
set(KS_APP_SOURCES src/app/scene.c src/app/scene_run.c src/app/solve.c src/app/table.c src/app/bench.c src/app/coldstart.c
  src/app/memory.c src/app/spectrum.c
  src/app/resources.c)
list(APPEND KS_APP_SOURCES src/app/par.c src/app/solve_mpi.c)
if(KS_MPI) # the distributed 3D collision operator (FFTW-MPI), core with KS_HAVE_MPI
  list(APPEND KS_CORE_SOURCES src/core/collision_mpi.c src/core/solver_mpi.c)
endif()
set(KS_CLI_SOURCES
  src/cli/main.c src/cli/opts.c src/cli/cmd_solve.c src/cli/cmd_steady.c
  src/cli/cmd_operator.c src/cli/cmd_sonine.c src/cli/cmd_dsmc.c src/cli/cmd_scene.c
  src/cli/cmd_table.c src/cli/cmd_bench.c src/cli/cmd_coldstart.c src/cli/cmd_memory.c
  src/cli/cmd_spectrum.c
  src/cli/signals.c)

# Flags, scoped to targets.  ks_target_flags(tgt): warnings and feature macros
# for one of our own targets (libraries, CLI, tests, examples).
set(KS_WARN -Wall -Wextra -Wformat=2 -Wformat-security)
if(KS_WERROR)
  list(APPEND KS_WARN -Werror)
endif()
function(ks_target_flags tgt)
  target_compile_options(${tgt} PRIVATE ${KS_WARN})
  target_compile_definitions(${tgt} PRIVATE _DEFAULT_SOURCE)
endfunction()

# Sanitizers travel as a build-tree-only usage requirement of the core
# library: everything built here that links kinsolve (CLI, tests, examples)
# is compiled and linked with them; the installed package does not carry them.
add_library(ks_sanitize INTERFACE)
if(KS_SANITIZE)
  target_compile_options(ks_sanitize INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(ks_sanitize INTERFACE -fsanitize=address,undefined)
endif()

# Only the public API (functions named ks_*) leaves the shared libraries.
set(KS_VERSION_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/cmake/kinsolve.map)
function(ks_library_setup tgt)
  ks_target_flags(${tgt})
  target_include_directories(${tgt} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  set_target_properties(${tgt} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0
    POSITION_INDEPENDENT_CODE ON)
  if(BUILD_SHARED_LIBS)
    target_link_options(${tgt} PRIVATE "LINKER:--version-script=${KS_VERSION_SCRIPT}")
    set_property(TARGET ${tgt} APPEND PROPERTY LINK_DEPENDS ${KS_VERSION_SCRIPT})
  endif()
endfunction()

# The core's own needs: Random123, SUNDIALS, FFTW, GSL, OpenMP, all private
# (no public header includes them).
function(ks_core_usage tgt)
  target_include_directories(${tgt} PRIVATE ${RANDOM123_INCLUDE_DIR})
  target_compile_definitions(${tgt} PRIVATE KS_VERSION_STRING="${PROJECT_VERSION}")
  target_link_libraries(${tgt}
    PRIVATE
      SUNDIALS::cvode SUNDIALS::kinsol SUNDIALS::nvecserial
      SUNDIALS::sunlinsolspgmr SUNDIALS::sunnonlinsolfixedpoint
      KS::fftw3 GSL::gsl OpenMP::OpenMP_C m
    PUBLIC $<BUILD_INTERFACE:ks_sanitize>)
endfunction()

if(KS_CORE_ONLY)
  # libkinsolve_core: model, grid, collision operator, solver, Sonine, DSMC,
  # alone.  It must resolve every symbol itself: a call into the output layer
  # fails here, at link time, naming the symbol.
  add_library(kinsolve_core ${KS_CORE_SOURCES})
  ks_library_setup(kinsolve_core)
  ks_core_usage(kinsolve_core)
  if(BUILD_SHARED_LIBS)
    target_link_options(kinsolve_core PRIVATE "LINKER:--no-undefined")
  endif()
  set(KS_EXPORTED kinsolve_core)
else()
  # libkinsolve: core + output (TSV, figures) + app (scenes, table, bench) in
  # one library.  (Once the core no longer calls the output layer it can
  # become its own library that libkinsolve links; see docs/build.md.)
  add_library(kinsolve ${KS_CORE_SOURCES} ${KS_OUTPUT_SOURCES} ${KS_APP_SOURCES})
  ks_library_setup(kinsolve)
  ks_core_usage(kinsolve)
  # ARPACK-ng: the eigen-solver of the app layer's `spectrum` (not the core)
  target_link_libraries(kinsolve PRIVATE KS::arpack)
  # In the build tree kinsolve_core names the library holding the core, as
  # kinsolve::kinsolve_core does in an installed package.
  if(KS_MPI)
    target_link_libraries(kinsolve PRIVATE MPI::MPI_C ${FFTW3_MPI_LIBRARY} SUNDIALS::nvecparallel_shared)
    target_include_directories(kinsolve PRIVATE ${FFTW3_MPI_INCLUDE_DIR})
    target_compile_definitions(kinsolve PRIVATE KS_HAVE_MPI=1)
  endif()
  add_library(kinsolve_core INTERFACE)
  target_link_libraries(kinsolve_core INTERFACE kinsolve)
  add_library(kinsolve::kinsolve ALIAS kinsolve)
  set(KS_EXPORTED kinsolve)

  add_executable(kinsolve_cli ${KS_CLI_SOURCES})
  set_target_properties(kinsolve_cli PROPERTIES OUTPUT_NAME kinsolve)
  ks_target_flags(kinsolve_cli)
  target_link_libraries(kinsolve_cli PRIVATE kinsolve KS::fftw3 GSL::gsl PkgConfig::JSONC
    OpenMP::OpenMP_C m)
  target_compile_definitions(kinsolve_cli PRIVATE KS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  if(KS_MPI) # `operator --dim 3` on the distributed operator (ks_collision_mpi.h)
    target_link_libraries(kinsolve_cli PRIVATE MPI::MPI_C)
    target_compile_definitions(kinsolve_cli PRIVATE KS_HAVE_MPI=1)
  endif()
endif()
add_library(kinsolve::kinsolve_core ALIAS kinsolve_core)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
  add_subdirectory(examples)
endif()

# Install: libraries, headers, CLI, pkg-config files and a CMake package
# (find_package(kinsolve) -> kinsolve::kinsolve and/or kinsolve::kinsolve_core).
install(TARGETS ${KS_EXPORTED} EXPORT kinsolveTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(TARGET kinsolve_cli)
  install(TARGETS kinsolve_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
if(KS_MPI)
  install(DIRECTORY include/kinsolve DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
else() # ks_collision_mpi.h and ks_solver_mpi.h need mpi.h and an MPI build
  install(DIRECTORY include/kinsolve DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
          PATTERN ks_collision_mpi.h EXCLUDE PATTERN ks_solver_mpi.h EXCLUDE)
endif()

set(KS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kinsolve)
install(EXPORT kinsolveTargets NAMESPACE kinsolve:: DESTINATION ${KS_CMAKE_DIR})
if(BUILD_SHARED_LIBS)
  set(KS_STATIC OFF)
else()
  set(KS_STATIC ON)
endif()
configure_package_config_file(cmake/kinsolveConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/kinsolveConfig.cmake INSTALL_DESTINATION ${KS_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kinsolveConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kinsolveConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/kinsolveConfigVersion.cmake DESTINATION ${KS_CMAKE_DIR})

if(KS_CORE_ONLY)
  set(KS_CORE_LIB kinsolve_core)
else()
  set(KS_CORE_LIB kinsolve)
endif()
configure_file(cmake/kinsolve_core.pc.in ${CMAKE_CURRENT_BINARY_DIR}/kinsolve_core.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kinsolve_core.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
if(NOT KS_CORE_ONLY)
  configure_file(cmake/kinsolve.pc.in ${CMAKE_CURRENT_BINARY_DIR}/kinsolve.pc @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kinsolve.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
endif()

# Optional libFuzzer harnesses (-DKS_FUZZ=ON, clang; docs/fuzzing.md).
include(KsFuzz)
