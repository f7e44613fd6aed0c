#!/usr/bin/env bash
# Installs the build into a scratch prefix and builds a C receiver against it twice: with the
# CMake package (apvt::apvt shared, apvt::apvt_static) and with pkg-config (apvt.pc).
#   test_install.sh BUILD_DIR [FLAGS]
# FLAGS go to the receiver's compile and link: a libapvt built with the sanitizers
# (APVT_SANITIZE) needs their runtime in the program that loads it.
set -euo pipefail
build="$1"
flags="${2:-}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
tmp="$(mktemp -d /tmp/apvt_install_XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" >/dev/null
test -f "$tmp/prefix/include/apvt/apvt.h"
libdir="$(dirname "$(find "$tmp/prefix" -name libapvt.so -print -quit)")"

cmake -S "$here/consumer" -B "$tmp/consumer" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_C_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$tmp/consumer" >/dev/null
LD_LIBRARY_PATH="$libdir" "$tmp/consumer/consumer"
"$tmp/consumer/consumer_static"

export PKG_CONFIG_PATH="$libdir/pkgconfig"
# shellcheck disable=SC2086  # FLAGS and pkg-config's output are lists of words
cc -std=c99 -Wall -Wextra $flags -o "$tmp/pc_shared" "$here/consumer/main.c" $(pkg-config --cflags --libs apvt)
LD_LIBRARY_PATH="$libdir" "$tmp/pc_shared"
# shellcheck disable=SC2086
cc -std=c99 $flags -o "$tmp/pc_static" "$here/consumer/main.c" $(pkg-config --cflags apvt) \
  "$libdir/libapvt.a" $(pkg-config --libs-only-l --static apvt | sed 's/-lapvt//')
"$tmp/pc_static"
# The shared library exports the C API and nothing else.
others="$(nm -D --defined-only "$libdir/libapvt.so" | awk '{print $3}' | grep -v '^apvt_' || true)"
if [ -n "$others" ]; then echo "libapvt.so exports non-API symbols: $others" >&2; exit 1; fi
echo "test_install: CMake package and pkg-config consumers built and ran (shared and static)"
