#!/usr/bin/env bash
# Builds the I/O test suites with AddressSanitizer + UBSan (-DBLUEDART_SANITIZE=ON) in their own
# build dir (BLUEDART_SANITIZE_BUILD, default build-sanitize) and runs them: the glTF/Draco
# readers and writers, their malformed-input tests and the truncation / byte-flip sweeps.
# Any sanitizer report fails the run.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BLUEDART_SANITIZE_BUILD:-build-sanitize}

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBLUEDART_SANITIZE=ON \
  -DBLUEDART_BUILD_BENCHMARKS=OFF >/dev/null

# Every test executable of the io code: names containing io, gltf or draco as a word.
mapfile -t targets < <(ninja -C "$build" -t targets all |
  sed -n 's/^\([A-Za-z0-9_]*_test\): phony$/\1/p' | grep -E '(^|_)(io|gltf|draco)(_|$)' | sort -u)
if ((${#targets[@]} == 0)); then
  echo "sanitize: no io test targets found" >&2
  exit 1
fi
echo "sanitize: building ${targets[*]}" >&2
cmake --build "$build" --target "${targets[@]}" -j "${JOBS:-2}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Only the built executables register their tests, so this runs exactly the io suites.
ctest --test-dir "$build" --output-on-failure -j "${JOBS:-2}"
