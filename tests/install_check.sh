#!/usr/bin/env bash
# `cmake --install` puts the library, headers and kinsolve.pc in a prefix; a
# C program then builds with pkg-config alone and agrees with the CLI.
set -eu
build=$1 src=$2 cli=$3
prefix=$(mktemp -d "${TMPDIR:-/tmp}/ks_inst.XXXXXX")
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" >/dev/null
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
cc "$src/install_example.c" $(pkg-config --cflags --libs kinsolve) -Wl,-rpath,"$prefix/lib" -o "$prefix/example"
got=$("$prefix/example")
want=$("$cli" sonine --json 2>/dev/null | sed -n 's/.*"T_st":\([-0-9.eE]*\).*/\1/p')
awk -v g="$got" -v w="$want" 'BEGIN{d=g-w; if(d<0)d=-d; exit !(d<=1e-9*w)}' || { echo "FAIL: installed T_st=$got vs CLI $want"; exit 1; }
echo "install: 1 passed, 0 failed (T_st = $got)"
