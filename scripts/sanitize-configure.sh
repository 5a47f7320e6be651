#!/usr/bin/env bash
# Configures the one instrumented build tree that scripts/sanitize.sh (the I/O suites under
# AddressSanitizer + UBSan) and scripts/fuzz.sh (libFuzzer on the mesh loaders) share, so CI
# compiles the instrumented code once: g++ (the code needs C++23 std::expected, which Debian's
# clang 14 cannot compile against libstdc++ 12), -O1 -g1 (line tables only: the reports' stack
# traces keep their functions, files and lines, and the tree compiles about a fifth faster than
# with -g), ASan + UBSan, and libFuzzer's edge and comparison coverage on every target
# (BLUEDART_BUILD_FUZZERS; executables other than the fuzzer link tests/fuzz/coverage_stubs.cpp,
# whose callbacks do nothing).
#
# usage: scripts/sanitize-configure.sh BUILD_DIR
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:?usage: scripts/sanitize-configure.sh BUILD_DIR}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_COMPILER=g++ \
  -DCMAKE_CXX_FLAGS="-O1 -g1" -DBLUEDART_SANITIZE=ON -DBLUEDART_BUILD_FUZZERS=ON \
  -DBLUEDART_BUILD_BENCHMARKS=OFF -DBLUEDART_WEB_TESTS=OFF >/dev/null
