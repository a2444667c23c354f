#!/usr/bin/env bash
# kinsolve set-up for a Debian 12 machine: installs the missing Debian
# packages (as root), then configures and builds with CMake into BUILD_DIR
# (default: build).  Safe to run again; it only does what is missing.
#   tools/setup.sh                      Release build in build/
#   BUILD_DIR=build-asan CMAKE_ARGS="-DKS_SANITIZE=ON -DCMAKE_BUILD_TYPE=Debug" tools/setup.sh
#   BUILD_DIR=build-core CMAKE_ARGS="-DKS_CORE_ONLY=ON" tools/setup.sh   core library alone
#   BUILD_DIR=build-mpi CMAKE_ARGS="-DKS_MPI=ON" tools/setup.sh          MPI build (docs/mpi.md)
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake pkg-config libsundials-dev libfftw3-dev libgsl-dev
          librandom123-dev)
# json-c (the CLI), gnuplot (figures) and ARPACK-ng (kinsolve spectrum) are
# not needed by the core alone.
case " ${CMAKE_ARGS:-} " in
  *" -DKS_CORE_ONLY=ON "*) ;;
  *) packages+=(libjson-c-dev gnuplot-nox libarpack2-dev) ;;
esac
# Open MPI and FFTW's MPI interface for the MPI build (docs/mpi.md).
case " ${CMAKE_ARGS:-} " in
  *" -DKS_MPI=ON "*) packages+=(libopenmpi-dev openmpi-bin libfftw3-mpi-dev) ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "kinsolve setup: installing ${missing[*]}" >&2
  if [ "$(id -u)" -ne 0 ]; then
    echo "kinsolve setup: run as root (or install these packages: ${missing[*]})" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

build=${BUILD_DIR:-build}
# shellcheck disable=SC2086
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release ${CMAKE_ARGS:-} >/dev/null
if ! cmake --build "$build" -j"$(nproc)" >"$build/build.log" 2>&1; then
  tail -40 "$build/build.log" >&2
  echo "kinsolve setup: build failed (full log: $build/build.log)" >&2
  exit 1
fi
grep -E 'warning:' "$build/build.log" >&2 || true
if [ -x "$build/kinsolve" ]; then
  echo "kinsolve setup: built $build/kinsolve" >&2
else
  echo "kinsolve setup: built $build (library only)" >&2
fi
