#!/usr/bin/env bash
# `cmake --install` puts the libraries, headers, pkg-config files and the
# CMake package in a temporary prefix.  Then, against that prefix only:
#   1. the installed libraries export nothing but ks_* symbols;
#   2. the installed headers include nothing but the C library and kinsolve/;
#   3. the package files name no private dependency (shared build);
#   4. a C program builds with pkg-config alone, and
#   5. the same program builds with find_package(kinsolve) in a CMake project;
# both print the Sonine T_st, which must equal the CLI's `kinsolve sonine
# --json` value (or, when CLI is "-", the stored value 21.159745 of
# `kinsolve sonine --json`, d = 2, alpha = 0.8, to 1e-6).
#   install_check.sh BUILD_DIR TESTS_SRC_DIR CLI|-
set -eu
build=$1 src=$(cd "$2" && pwd) cli=$3
cmake=${CMAKE:-cmake} cc=${CC:-cc}
prefix=$(mktemp -d "${TMPDIR:-/tmp}/ks_inst.XXXXXX")
trap 'rm -rf "$prefix"' EXIT
fail=0 pass=0
ok() { pass=$((pass + 1)); }
bad() { echo "FAIL: $*"; fail=$((fail + 1)); }

"$cmake" --install "$build" --prefix "$prefix" >/dev/null
libdir=$(dirname "$(find "$prefix" -name kinsolve_core.pc | head -1)")/..
libdir=$(cd "$libdir" && pwd)
if [ -f "$libdir/pkgconfig/kinsolve.pc" ]; then
  pkg=kinsolve target=kinsolve::kinsolve defs=-DKS_EXAMPLE_FULL
else
  pkg=kinsolve_core target=kinsolve::kinsolve_core defs=
fi

# 1. exported symbols
for so in "$libdir"/libkinsolve*.so; do
  [ -e "$so" ] || continue
  extra=$(nm -D --defined-only "$so" | awk '$2 ~ /^[TDBRVWiu]$/ && $3 !~ /^ks_/ {print $3}')
  if [ -n "$extra" ]; then bad "$(basename "$so") exports non-ks_ symbols: $(echo $extra | head -c 300)"; else ok; fi
done

# 2. public headers: only <std...>/<stddef.h>-style C headers and kinsolve/
if grep -Hn '^[[:space:]]*#[[:space:]]*include' "$prefix"/include/kinsolve/*.h \
    | grep -Ev '#[[:space:]]*include[[:space:]]*(<(stddef|stdint|stdio|stdbool|stdlib|string|math|signal|mpi)\.h>|"kinsolve/ks_[a-z_]+\.h")'; then
  bad "a public header includes a dependency (lines above)"
else ok; fi

# 3. no private dependency in the package's link interface (shared libraries)
if ls "$libdir"/libkinsolve*.so >/dev/null 2>&1; then
  if grep -El 'SUNDIALS|fftw|GSL|json|OpenMP' "$libdir"/cmake/kinsolve/kinsolveTargets*.cmake; then
    bad "kinsolveTargets names a private dependency"
  else ok; fi
fi

# reference value
if [ "$cli" = "-" ]; then
  want=21.159745 tol=1e-6
else
  want=$("$cli" sonine --json 2>/dev/null | sed -n 's/.*"T_st": *\([-0-9.eE]*\).*/\1/p')
  tol=$(awk -v w="$want" 'BEGIN{print 1e-9*w}')
fi
check() {  # check HOW VALUE
  if awk -v g="$2" -v w="$want" -v t="$tol" 'BEGIN{d=g-w; if(d<0)d=-d; exit !(g!="" && d<=t)}'; then ok
  else bad "$1: installed T_st=$2 vs reference $want"; fi
}

# 4. pkg-config (--static when only static libraries were installed)
export PKG_CONFIG_PATH="$libdir/pkgconfig"
static=
ls "$libdir"/libkinsolve*.so >/dev/null 2>&1 || static=--static
# shellcheck disable=SC2046
if "$cc" $defs "$src/install_example.c" $(pkg-config $static --cflags --libs $pkg) -Wl,-rpath,"$libdir" \
     -o "$prefix/example_pc" 2>"$prefix/pc.log"; then
  check "pkg-config $pkg" "$("$prefix/example_pc")"
else cat "$prefix/pc.log"; bad "build with pkg-config $pkg"; fi

# 5. find_package(kinsolve)
mkdir -p "$prefix/proj"
cat >"$prefix/proj/CMakeLists.txt" <<CML
cmake_minimum_required(VERSION 3.20)
project(ks_consumer C)
find_package(kinsolve 0.1 REQUIRED CONFIG)
add_executable(example "$src/install_example.c")
target_compile_definitions(example PRIVATE $(echo "${defs#-D}"))
target_link_libraries(example PRIVATE $target)
CML
if "$cmake" -S "$prefix/proj" -B "$prefix/proj/b" -DCMAKE_PREFIX_PATH="$prefix" \
     -DCMAKE_C_COMPILER="$cc" -DCMAKE_BUILD_RPATH="$libdir" >"$prefix/cm.log" 2>&1 &&
   "$cmake" --build "$prefix/proj/b" >>"$prefix/cm.log" 2>&1; then
  check "find_package(kinsolve) $target" "$("$prefix/proj/b/example")"
else cat "$prefix/cm.log"; bad "build with find_package(kinsolve) $target"; fi

echo "install: $pass passed, $fail failed (T_st reference $want)"
[ "$fail" -eq 0 ]
