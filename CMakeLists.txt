cmake_minimum_required(VERSION 3.20)
project(kinsolve VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build libkinsolve as a shared library" ON)
option(KS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(KS_WERROR "Treat warnings as errors" OFF)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(KsDependencies)
add_compile_definitions(_DEFAULT_SOURCE)

# Layers (src/): core computes (no files, processes, environment or global
# state); output writes TSV/JSON and figures; app holds scenes, table and
# bench; cli parses and calls.  Explicit lists: a new file is added here.
set(KS_CORE_SOURCES
  src/core/model.c src/core/collision_grid.c src/core/collision.c
  src/core/solver.c src/core/solver_run.c src/core/solver_steady.c
  src/core/sonine.c src/core/dsmc.c src/core/version.c)
set(KS_OUTPUT_SOURCES src/output/io.c src/output/solver_out.c)
set(KS_APP_SOURCES src/app/scene.c src/app/scene_run.c src/app/solve.c src/app/table.c src/app/bench.c)
set(KS_CLI_SOURCES
  src/cli/main.c src/cli/opts.c src/cli/cmd_solve.c src/cli/cmd_steady.c
  src/cli/cmd_operator.c src/cli/cmd_sonine.c src/cli/cmd_dsmc.c src/cli/cmd_scene.c
  src/cli/cmd_table.c src/cli/cmd_bench.c)

add_library(kinsolve ${KS_CORE_SOURCES} ${KS_OUTPUT_SOURCES} ${KS_APP_SOURCES})
target_include_directories(kinsolve PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(kinsolve PRIVATE ${RANDOM123_INCLUDE_DIR})
target_compile_definitions(kinsolve PRIVATE KS_VERSION_STRING="${PROJECT_VERSION}")
target_link_libraries(kinsolve PUBLIC
  SUNDIALS::cvode SUNDIALS::kinsol SUNDIALS::nvecserial
  SUNDIALS::sunlinsolspgmr SUNDIALS::sunnonlinsolfixedpoint
  KS::fftw3 GSL::gsl PkgConfig::JSONC OpenMP::OpenMP_C m)
set_target_properties(kinsolve PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

set(KS_WARN -Wall -Wextra -Wformat=2 -Wformat-security)
if(KS_WERROR)
  list(APPEND KS_WARN -Werror)
endif()
target_compile_options(kinsolve PRIVATE ${KS_WARN})
if(KS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  target_compile_options(kinsolve PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(kinsolve PUBLIC -fsanitize=address,undefined)
endif()

add_executable(kinsolve_cli ${KS_CLI_SOURCES})
set_target_properties(kinsolve_cli PROPERTIES OUTPUT_NAME kinsolve)
target_link_libraries(kinsolve_cli PRIVATE kinsolve)
target_compile_options(kinsolve_cli PRIVATE ${KS_WARN})
target_compile_definitions(kinsolve_cli PRIVATE KS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# Install: library, headers, CLI and a pkg-config file.
install(TARGETS kinsolve kinsolve_cli
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/kinsolve DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
configure_file(cmake/kinsolve.pc.in ${CMAKE_CURRENT_BINARY_DIR}/kinsolve.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kinsolve.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
