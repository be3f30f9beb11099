#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# SPDX-FileCopyrightText: 2026 The sarrt authors
# CTest examples_installed: the package as a user gets it. Installs the rt
# component of BUILD into a fresh prefix, checks that it carries no host
# dependency, builds examples/search.c with the README's pkg-config line and
# the examples with find_package(sarrt) (examples/CMakeLists.txt), runs the
# search examples on PACK and checks they print the same lines, and that
# examples/regions.c (memory in one region per piece) decides the same.
#   test_installed.sh BUILD SOURCE PACK WORKDIR CC CXX
set -euo pipefail
build=$1 src=$2 pack=$3 work=$4 cc=$5 cxx=$6
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" --component rt > "$work/install.log"

# No host library in what a user links or includes.
fail=0
# (Comment lines aside: sarrtConfig.cmake says in words what it does not need.)
if grep -rniE 'eigen|cholmod|suitesparse|gdal|toml|gtest|benchmark' "$prefix/lib/cmake/sarrt" "$prefix/lib/pkgconfig" \
    | grep -vE '^[^:]+:[0-9]+: *#'; then
  echo "examples_installed: the package names a host dependency (above)" >&2; fail=1
fi
if grep -rnE '#include *[<"](Eigen|cholmod|gdal|toml)' "$prefix/include"; then
  echo "examples_installed: an installed header includes a host library (above)" >&2; fail=1
fi
if [[ -e "$prefix/bin" ]]; then
  echo "examples_installed: the rt component installed programs: $(ls "$prefix/bin")" >&2; fail=1
fi
((fail == 0))

# 1. C, with the README's line (pkg-config, -lm from sarrt.pc).
export PKG_CONFIG_PATH=$prefix/lib/pkgconfig
"$cc" -std=c99 -Wall -Wextra -pedantic -Werror "$src/examples/search.c" \
  $(pkg-config --cflags --libs sarrt) -o "$work/search_c_pkgconfig"
# 2. Both, with find_package(sarrt) in a project of their own.
cmake -S "$src/examples" -B "$work/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_C_COMPILER="$cc" -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" > "$work/configure.log"
cmake --build "$work/build" > "$work/build.log"

"$work/search_c_pkgconfig" "$pack" > "$work/c_pkgconfig.txt"
"$work/build/search_c" "$pack" > "$work/c_cmake.txt"
"$work/build/search_cpp" "$pack" > "$work/cpp_cmake.txt"
cat "$work/cpp_cmake.txt"
diff "$work/c_pkgconfig.txt" "$work/c_cmake.txt"
diff "$work/c_pkgconfig.txt" "$work/cpp_cmake.txt"
n=$(grep -c '^decision ' "$work/c_pkgconfig.txt")
((n > 0)) || { echo "examples_installed: no decisions printed" >&2; exit 1; }
# 3. The regions API (sarrt_init_regions in static arrays per piece): the
# same first decisions as search.c in one workspace.
"$work/build/regions_c" "$pack" 3 > "$work/regions.txt"
cat "$work/regions.txt"
pick() { sed -E 's/^(decision [0-9]+):.* cell ([0-9]+)[ ,].*cost ([^ ]+).*/\1 \2 \3/'; }
diff <(grep '^decision ' "$work/regions.txt" | pick) <(grep '^decision ' "$work/c_pkgconfig.txt" | head -3 | pick) \
  || { echo "examples_installed: regions.c decided otherwise than search.c" >&2; exit 1; }
echo "examples_installed: $n decisions, identical from C (pkg-config), C and C++ (find_package); regions.c agrees"
