#!/usr/bin/env bash
# Installs maherp to a temporary prefix, builds examples/load_tables and examples/filter_online
# against the installed package (find_package(maherp REQUIRED COMPONENTS runtime), maherp::runtime)
# and runs them on a compiled task, then checks that a runtime-only consumer gets no OpenCV and
# that a tables-only consumer that sets no C++ standard builds and runs: install/export keep
# working.
#
# usage: scripts/test-install.sh [BUILD_DIR]   (default build/dev; it must be configured and built,
#                                               including the maherp executable)
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build/dev}"
[[ "$build" = /* ]] || build="$root/$build"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
cmake -S "$root/examples/load_tables" -B "$tmp/example" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log"
cmake --build "$tmp/example" -j2 > "$tmp/build.log"

"$tmp/prefix/bin/maherp" compile "$root/tasks/handover.task" -o "$tmp/handover.tables.json" -q
"$tmp/example/load_tables" "$tmp/handover.tables.json" > "$tmp/out.txt"
grep -q '^task handover:' "$tmp/out.txt"
grep -q ' level 0 ' "$tmp/out.txt"
# A broken file is rejected with the field and exit code 1.
sed 's/"maherp.tables"/"maherp.other"/' "$tmp/handover.tables.json" > "$tmp/bad.json"
if "$tmp/example/load_tables" "$tmp/bad.json" 2> "$tmp/err.txt"; then
  echo "test-install: a file of another format was accepted" >&2
  exit 1
fi
grep -q '/format' "$tmp/err.txt"

# The on-line filter example: binary tables, synthetic evidence, one step per sample.
cmake -S "$root/examples/filter_online" -B "$tmp/filter_online" -G Ninja \
  -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_BUILD_TYPE=Release > "$tmp/configure2.log"
cmake --build "$tmp/filter_online" -j2 > "$tmp/build2.log"
"$tmp/prefix/bin/maherp" compile "$root/tasks/handover.task" -o "$tmp/handover.tables.bin" \
  --format binary -q
"$tmp/prefix/bin/maherp" sample "$tmp/handover.tables.bin" --seed 3 --duration 5s \
  -o "$tmp/truth.json" --evidence "$tmp/evidence.csv" -q
"$tmp/filter_online/filter_online" "$tmp/handover.tables.bin" "$tmp/evidence.csv" > "$tmp/online.txt"
grep -q '^task handover: exact mode' "$tmp/online.txt"
grep -q '^t =   4.00 s  right_hand: ' "$tmp/online.txt"
grep -q '^250 samples, log p(X) = ' "$tmp/online.txt"

# A consumer that asks for the runtime alone (as a robot application does) needs no OpenCV: the
# package does not look it up, the consumer's include path has no OpenCV headers, and asking for
# a part that does not exist fails.
mkdir -p "$tmp/runtime_only"
cat > "$tmp/runtime_only/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(runtime_only LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(maherp REQUIRED COMPONENTS runtime)
if(NOT maherp_runtime_FOUND)
  message(FATAL_ERROR "maherp_runtime_FOUND is not set")
endif()
if(OpenCV_FOUND OR TARGET opencv_core)
  message(FATAL_ERROR "find_package(maherp COMPONENTS runtime) looked up OpenCV")
endif()
add_executable(probe probe.cpp)
target_link_libraries(probe PRIVATE maherp::runtime)
CMAKE
cat > "$tmp/runtime_only/probe.cpp" <<'CPP'
#include <cstdio>
#include "maherp/runtime/tables.hpp"
#if __has_include(<opencv2/core.hpp>)
#error "OpenCV headers are on the include path of a runtime-only consumer"
#endif
int main() {
  // before (bit 0) and after (bit 7) are each other's converse
  std::printf("%d\n", maherp::runtime::converse_mask(1) == (1 << 7) ? 0 : 1);
  return maherp::runtime::converse_mask(1) == (1 << 7) ? 0 : 1;
}
CPP
cmake -S "$tmp/runtime_only" -B "$tmp/runtime_only/build" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON > "$tmp/runtime_only.log"
if grep -qi opencv "$tmp/runtime_only/build/compile_commands.json"; then
  echo "test-install: OpenCV on the compile line of a runtime-only consumer" >&2
  exit 1
fi
cmake --build "$tmp/runtime_only/build" > "$tmp/runtime_only_build.log"
"$tmp/runtime_only/build/probe" > /dev/null
sed -i 's/COMPONENTS runtime)/COMPONENTS runtime no_such_part)/' "$tmp/runtime_only/CMakeLists.txt"
if cmake -S "$tmp/runtime_only" -B "$tmp/runtime_only/build2" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  > "$tmp/runtime_only2.log" 2>&1; then
  echo "test-install: a component that does not exist was found" >&2
  exit 1
fi
# A consumer that asks for the tables alone (as a tool reading compiled tasks does) and sets no C++
# standard itself: the targets ask for C++20, the package looks up neither Eigen nor libpng nor
# OpenCV, the consumer links no filter, and no header of the installation includes a
# `detail/` header that is not installed.
if find "$tmp/prefix/include" -path '*/detail/*' | grep -q .; then
  echo "test-install: detail/ headers installed: $(find "$tmp/prefix/include" -path '*/detail/*')" >&2
  exit 1
fi
mkdir -p "$tmp/tables_only"
cat > "$tmp/tables_only/CMakeLists.txt" <<'CMAKE'
cmake_minimum_required(VERSION 3.25)
project(tables_only LANGUAGES CXX)
find_package(maherp REQUIRED COMPONENTS tables)
foreach(package Eigen3 PNG OpenCV)
  if(${package}_FOUND)
    message(FATAL_ERROR "find_package(maherp COMPONENTS tables) looked up ${package}")
  endif()
endforeach()
add_executable(probe probe.cpp)
target_link_libraries(probe PRIVATE maherp::tables)
CMAKE
cat > "$tmp/tables_only/probe.cpp" <<'CPP'
#include <cstdio>
#include "maherp/runtime/tables_json.hpp"
int main(int argc, char** argv) {
  if (argc != 2) return 2;
  auto loaded = maherp::runtime::load_tables_file(argv[1]);
  if (!loaded.value) return 1;
  std::printf("%zu labels\n", loaded.value->labels.size());
  return 0;
}
CPP
cmake -S "$tmp/tables_only" -B "$tmp/tables_only/build" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$tmp/tables_only.log"
cmake --build "$tmp/tables_only/build" > "$tmp/tables_only_build.log"
if grep -q 'maherp_filter\|libmaherp_filter' "$tmp/tables_only/build/build.ninja"; then
  echo "test-install: a tables-only consumer links the filter" >&2
  exit 1
fi
"$tmp/tables_only/build/probe" "$tmp/handover.tables.json" | grep -q ' labels$'

echo "test-install: ok ($(head -1 "$tmp/out.txt"); $(tail -1 "$tmp/online.txt"); runtime-only consumer without OpenCV; tables-only consumer without a C++ standard of its own)"
