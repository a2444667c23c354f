# Finds kinsolve's dependencies; a missing one stops configuration and names
# the Debian 12 package that provides it.
macro(ks_missing what pkg)
  message(FATAL_ERROR "kinsolve: ${what} not found. On Debian 12 install it with:\n  apt-get install ${pkg}")
endmacro()

find_package(PkgConfig QUIET)
if(NOT PkgConfig_FOUND)
  ks_missing("pkg-config" "pkg-config")
endif()

find_package(SUNDIALS 6.4 CONFIG QUIET COMPONENTS cvode kinsol nvecserial sunlinsolspgmr sunnonlinsolfixedpoint)
if(NOT SUNDIALS_FOUND)
  ks_missing("SUNDIALS >= 6.4 (CMake config package with cvode, kinsol)" "libsundials-dev")
endif()
message(STATUS "kinsolve: SUNDIALS ${SUNDIALS_VERSION}")

pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET fftw3)
if(NOT FFTW3_FOUND)
  ks_missing("FFTW3 (pkg-config module fftw3)" "libfftw3-dev")
endif()
find_library(FFTW3_OMP_LIBRARY NAMES fftw3_omp HINTS ${FFTW3_LIBRARY_DIRS})
if(NOT FFTW3_OMP_LIBRARY)
  ks_missing("FFTW3 OpenMP threads library (libfftw3_omp)" "libfftw3-dev")
endif()
add_library(KS::fftw3 INTERFACE IMPORTED)
target_link_libraries(KS::fftw3 INTERFACE ${FFTW3_OMP_LIBRARY} PkgConfig::FFTW3)

find_package(GSL QUIET)
if(NOT GSL_FOUND)
  ks_missing("GSL (GNU Scientific Library)" "libgsl-dev")
endif()

# json-c (the CLI's --json output) and gnuplot (figures) serve the layers
# above the core; a KS_CORE_ONLY build needs neither.
if(NOT KS_CORE_ONLY)
  pkg_check_modules(JSONC QUIET IMPORTED_TARGET json-c)
  if(NOT JSONC_FOUND)
    ks_missing("json-c (pkg-config module json-c)" "libjson-c-dev")
  endif()
endif()

# ARPACK-ng (dnaupd/dneupd) serves `kinsolve spectrum` in the app layer;
# a KS_CORE_ONLY build does not need it.
if(NOT KS_CORE_ONLY)
  find_path(ARPACK_INCLUDE_DIR arpack/arpack.h)
  find_library(ARPACK_LIBRARY NAMES arpack)
  if(NOT ARPACK_INCLUDE_DIR OR NOT ARPACK_LIBRARY)
    ks_missing("ARPACK-ng (arpack/arpack.h and libarpack, for kinsolve spectrum)" "libarpack2-dev")
  endif()
  add_library(KS::arpack INTERFACE IMPORTED)
  target_include_directories(KS::arpack INTERFACE ${ARPACK_INCLUDE_DIR})
  target_link_libraries(KS::arpack INTERFACE ${ARPACK_LIBRARY})
endif()

find_path(RANDOM123_INCLUDE_DIR Random123/philox.h)
if(NOT RANDOM123_INCLUDE_DIR)
  ks_missing("Random123 headers (Random123/philox.h)" "librandom123-dev")
endif()

find_package(OpenMP QUIET COMPONENTS C)
if(NOT OpenMP_C_FOUND)
  ks_missing("OpenMP for C" "libgomp1 (part of gcc) or libomp-dev")
endif()

if(NOT KS_CORE_ONLY)
  find_program(GNUPLOT_EXECUTABLE gnuplot)
  if(NOT GNUPLOT_EXECUTABLE)
    message(WARNING "kinsolve: gnuplot not found; figures will not be drawn. Install: apt-get install gnuplot-nox")
  endif()
endif()

# MPI (only with -DKS_MPI=ON): Open MPI's C bindings and mpirun.
if(KS_MPI)
  find_package(MPI QUIET COMPONENTS C)
  if(NOT MPI_C_FOUND)
    ks_missing("MPI for C (-DKS_MPI=ON)" "libopenmpi-dev openmpi-bin libfftw3-mpi-dev")
  endif()
  if(NOT MPIEXEC_EXECUTABLE)
    ks_missing("mpirun (-DKS_MPI=ON)" "openmpi-bin")
  endif()
  message(STATUS "kinsolve: MPI ${MPI_C_VERSION} (${MPIEXEC_EXECUTABLE})")
  # FFTW's MPI transforms (the distributed 3D collision operator)
  find_path(FFTW3_MPI_INCLUDE_DIR fftw3-mpi.h HINTS ${FFTW3_INCLUDE_DIRS})
  find_library(FFTW3_MPI_LIBRARY NAMES fftw3_mpi HINTS ${FFTW3_LIBRARY_DIRS})
  if(NOT FFTW3_MPI_INCLUDE_DIR OR NOT FFTW3_MPI_LIBRARY)
    ks_missing("FFTW3 MPI (fftw3-mpi.h, libfftw3_mpi; -DKS_MPI=ON)" "libfftw3-mpi-dev")
  endif()
endif()
