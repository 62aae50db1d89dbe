#!/usr/bin/env bash
# The C interface (crates/texspace-c): install into a scratch prefix with
# install.sh, check the header against the exported symbols, then build the
# C99 test and example and the C++17 test and example through pkg-config and
# through CMake's find_package, and run them: against the Rust core's output
# on random meshes (bit for bit), SPEC section 9 and every error code. Then
# the C and C++ tests once more under AddressSanitizer + UndefinedBehavior-
# Sanitizer (the static library), and the C test under valgrind memcheck.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
work=$root/target/c-test
prefix=$work/prefix
rm -rf "$work"
mkdir -p "$work"

have() { command -v "$1" >/dev/null 2>&1; }
need_apt() { # need_apt TOOL PACKAGE: install PACKAGE when TOOL is missing and we are root
  if ! have "$1" && [ "$(id -u)" = 0 ] && have apt-get; then
    echo "installing $2 (for $1)"
    (apt-get install -y -qq "$2" >/dev/null 2>&1 || { apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq "$2" >/dev/null 2>&1; }) || true
  fi
}
for t in cc:gcc c++:g++ pkg-config:pkg-config cmake:cmake nm:binutils valgrind:valgrind; do
  need_apt "${t%%:*}" "${t#*:}"
done
if ! have cc || ! have c++; then
  echo "skipped: the C interface suite needs a C and a C++ compiler (cc, c++)"
  exit 0
fi
CC=${CC:-cc}
CXX=${CXX:-c++}
cflags=(-std=c99 -Wall -Wextra -Werror -pedantic -O2 -g)
cxxflags=(-std=c++17 -Wall -Wextra -Werror -pedantic -O2 -g)

echo "-- the vectors: random meshes through the Rust core"
cargo run -q --release --locked -p texspace-c --example vectors -- "$work/vectors.bin"
cargo run -q --release --locked -p texspace-c --example vectors -- "$work/vectors-small.bin" --small

echo "-- install.sh $prefix"
bash crates/texspace-c/install.sh "$prefix" | tail -1
for f in include/texspace.h lib/libtexspace.a lib/libtexspace.so lib/pkgconfig/texspace.pc \
  lib/cmake/texspace/texspaceConfig.cmake lib/cmake/texspace/texspaceConfigVersion.cmake; do
  [ -e "$prefix/$f" ] || { echo "FAIL: install.sh did not install $f"; exit 1; }
done
soname=$(readelf -d "$prefix/lib/libtexspace.so" | sed -n 's/.*Library soname: \[\(.*\)\].*/\1/p')
[ -e "$prefix/lib/$soname" ] || { echo "FAIL: SONAME '$soname' is not installed"; exit 1; }
echo "SONAME $soname"

echo "-- the header declares exactly what the libraries export"
sed -n 's/^\(void\|int\|const char\*\) \(texspace_[a-z0-9_]*\)(.*/\2/p' "$prefix/include/texspace.h" | sort >"$work/declared"
nm -D --defined-only "$prefix/lib/libtexspace.so" | awk '$2 == "T" && $3 ~ /^texspace_/ { print $3 }' | sort >"$work/exported"
nm --defined-only "$prefix/lib/libtexspace.a" 2>/dev/null | awk '$2 == "T" && $3 ~ /^texspace_/ { print $3 }' | sort -u >"$work/static"
if ! diff -u "$work/declared" "$work/exported" || ! diff -u "$work/declared" "$work/static"; then
  echo "FAIL: texspace.h and the libraries disagree (- header, + library)"
  exit 1
fi
extra=$(nm -D --defined-only "$prefix/lib/libtexspace.so" | awk '$2 ~ /^[TDBR]$/ && $3 !~ /^texspace_/ { print $3 }')
[ -z "$extra" ] || { echo "FAIL: the shared library exports more than the header: $extra"; exit 1; }
echo "$(wc -l <"$work/declared") functions, declared = exported (shared and static)"

# The README's example, cut out of its "From C and C++" section.
sed -n '/^## From C and C++/,/^## Python/p' README.md | awk '/^```c$/ { f = 1; next } /^```$/ { f = 0 } f' |
  grep -v '^#include' >"$work/readme_snippet.h"
[ -s "$work/readme_snippet.h" ] || { echo "FAIL: no C example in the README's From C and C++ section"; exit 1; }

run_all() { # run_all DIR: the tests and examples built into DIR
  "$1/test_c" "$work/vectors.bin"
  "$1/test_cpp"
  "$1/frames" | diff - examples/c/frames.expected
  "$1/interleaved" >/dev/null
}

echo "-- through pkg-config"
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
if have pkg-config; then
  pc=$work/pkg-config
  mkdir -p "$pc"
  read -r -a tflags <<<"$(pkg-config --cflags texspace)"
  read -r -a tlibs <<<"$(pkg-config --libs texspace)"
  read -r -a slibs <<<"$(pkg-config --static --libs texspace | sed 's/ -ltexspace / /')"
  rpath=(-Wl,-rpath,"$prefix/lib")
  "$CC" "${cflags[@]}" "${tflags[@]}" crates/texspace-c/tests/c/test_texspace.c -o "$pc/test_c" "${tlibs[@]}" "${rpath[@]}" -lm -pthread
  "$CC" "${cflags[@]}" "${tflags[@]}" examples/c/frames.c -o "$pc/frames" "${tlibs[@]}" "${rpath[@]}"
  "$CC" "${cflags[@]}" "${tflags[@]}" -I"$work" crates/texspace-c/tests/c/readme_example.c -o "$pc/readme" "${tlibs[@]}" "${rpath[@]}"
  "$pc/readme"
  "$CXX" "${cxxflags[@]}" "${tflags[@]}" crates/texspace-c/tests/cpp/test_texspace.cpp -o "$pc/test_cpp" "${tlibs[@]}" "${rpath[@]}"
  "$CXX" "${cxxflags[@]}" "${tflags[@]}" examples/cpp/interleaved.cpp -o "$pc/interleaved" "${tlibs[@]}" "${rpath[@]}"
  run_all "$pc"
  # The static library alone, with what pkg-config --static adds.
  "$CC" "${cflags[@]}" "${tflags[@]}" crates/texspace-c/tests/c/test_texspace.c -o "$pc/test_c_static" \
    -Wl,-Bstatic -ltexspace -Wl,-Bdynamic "${slibs[@]}" -lm -pthread
  if ldd "$pc/test_c_static" | grep -q libtexspace; then echo "FAIL: the static test loads libtexspace.so"; exit 1; fi
  "$pc/test_c_static" "$work/vectors-small.bin" | tail -1
else
  echo "skipped: pkg-config is not installed (and could not be)"
fi

echo "-- through CMake find_package(texspace)"
if have cmake; then
  cm=$work/cmake
  cmake -S crates/texspace-c/tests/cmake -B "$cm" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
    -DCMAKE_C_COMPILER="$CC" -DCMAKE_CXX_COMPILER="$CXX" >"$work/cmake.log" 2>&1 || { cat "$work/cmake.log"; exit 1; }
  cmake --build "$cm" -j2 >>"$work/cmake.log" 2>&1 || { cat "$work/cmake.log"; exit 1; }
  run_all "$cm"
  "$cm/test_c_static" "$work/vectors-small.bin" | tail -1
else
  echo "skipped: cmake is not installed (and could not be)"
fi

echo "-- AddressSanitizer + UndefinedBehaviorSanitizer (static library)"
san=(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
slink=("$prefix/lib/libtexspace.a" -lgcc_s -lutil -lrt -lpthread -lm -ldl)
if echo 'int main(void){return 0;}' | "$CC" "${san[@]}" -x c - -o "$work/san-probe" 2>/dev/null; then
  "$CC" "${cflags[@]}" "${san[@]}" -I"$prefix/include" crates/texspace-c/tests/c/test_texspace.c -o "$work/test_c_asan" "${slink[@]}"
  "$CXX" "${cxxflags[@]}" "${san[@]}" -I"$prefix/include" crates/texspace-c/tests/cpp/test_texspace.cpp -o "$work/test_cpp_asan" "${slink[@]}"
  # allocator_may_return_null: the out-of-memory case asks for 192 TiB on purpose
  # (ASan warns "failed to allocate 0xc00000000000 bytes" and returns NULL).
  export ASAN_OPTIONS=allocator_may_return_null=1:detect_leaks=1:abort_on_error=0:exitcode=23
  export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
  "$work/test_c_asan" "$work/vectors.bin" | tail -1
  "$work/test_cpp_asan"
  unset ASAN_OPTIONS UBSAN_OPTIONS
else
  echo "skipped: $CC cannot build with -fsanitize=address,undefined here"
fi

echo "-- valgrind memcheck"
test_c=$work/pkg-config/test_c
[ -x "$test_c" ] || test_c=$work/cmake/test_c
if have valgrind && [ -x "$test_c" ]; then
  valgrind -q --error-exitcode=99 --leak-check=full --show-leak-kinds=definite,indirect \
    --errors-for-leak-kinds=definite,indirect \
    "$test_c" "$work/vectors-small.bin" 2>"$work/valgrind.log" | tail -1 ||
    { cat "$work/valgrind.log"; echo "FAIL: valgrind memcheck"; exit 1; }
  # Only the warning about the deliberately huge allocation may appear.
  if grep -v -e "Warning: set address range perms" -e "silly arg" -e "^==[0-9]*== *$" "$work/valgrind.log" | grep -q .; then
    cat "$work/valgrind.log"
    echo "FAIL: valgrind reported something"
    exit 1
  fi
  echo "valgrind: clean"
else
  echo "skipped: valgrind is not installed (needs root for apt-get install valgrind), or no C test was built"
fi
echo "C interface: all passed"
