#!/usr/bin/env bash
# Builds the I/O test suites with AddressSanitizer + UBSan (-DBLUEDART_SANITIZE=ON) in the
# instrumented build dir (BLUEDART_SANITIZE_BUILD, default build-sanitize, which scripts/fuzz.sh
# shares) and runs them: the glTF/Draco readers and writers, their malformed-input tests and the
# truncation / byte-flip sweeps.
# Any sanitizer report fails the run.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BLUEDART_SANITIZE_BUILD:-build-sanitize}

# -O1: much quicker to compile than -O2 and still fast enough for the sweeps. The tree is the
# one scripts/fuzz.sh uses too (scripts/sanitize-configure.sh).
bash scripts/sanitize-configure.sh "$build"

# Every test executable of the io and wire-format code (names containing io, gltf, draco,
# image, proto or writer as a word: everything that parses untrusted bytes, and the mesh
# writers' encoders the point writers share), the HTTP service's request
# handling (server_service_test: raw, chunked, multipart and malformed requests), and
# the io fuzz target whose seeded smoke run is a ctest test.
mapfile -t targets < <(ninja -C "$build" -t targets all |
  sed -n 's/^\([A-Za-z0-9_]*_\(test\|fuzz\)\): phony$/\1/p' | grep -v '^cmake_' |
  grep -E '(^|_)(io|gltf|draco|image|proto|writer)(_|$)|^server_service_test$' | sort -u)
if ((${#targets[@]} == 0)); then
  echo "sanitize: no io test targets found" >&2
  exit 1
fi
echo "sanitize: building ${targets[*]}" >&2
cmake --build "$build" --target "${targets[@]}" -j "${JOBS:-2}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Only the built executables register their tests (the others appear as *_NOT_BUILT).
ctest --test-dir "$build" --output-on-failure -j "${JOBS:-2}" -E '_NOT_BUILT$'

