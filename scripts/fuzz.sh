#!/usr/bin/env bash
# Fuzzes the mesh loaders (tests/fuzz/fuzz_mesh_loader.cpp) for SECONDS (default 120) under
# AddressSanitizer + UBSan, in the instrumented build tree it shares with scripts/sanitize.sh
# (BLUEDART_FUZZ_BUILD, default build-sanitize; configured by scripts/sanitize-configure.sh).
# Exits non-zero when the fuzzer finds a crash, a leak, a timeout or an out-of-memory input;
# the reproducer is left in $BUILD/artifacts/.
#
# Compiler: the code needs C++23 std::expected, which Debian's clang 14 cannot compile against
# libstdc++ 12, so g++ instruments it (-fsanitize-coverage=trace-pc,trace-cmp) and links the
# libFuzzer engine from libclang-rt-14-dev; tests/fuzz/coverage_shim.cpp feeds the edges to it.
#
# Seed corpus: tests/fuzz/seeds plus the small .glb/.gltf/.drc files of ../shared/data (skipped
# when absent). New inputs accumulate in $BUILD/corpus between runs.
#
# Memory: a single allocation over 512 MB fails (ASan max_allocation_size_mb) and throws
# std::bad_alloc (tests/fuzz/throwing_new.cpp), as it does in the product, whose Draco decoder
# child has a 1 GiB address-space budget; the loaders turn that into kLimitExceeded. libdraco
# 1.5 sizes buffers from counts it reads from the stream, so without this a crafted count is an
# "out-of-memory" finding in libdraco, not in our code. The whole process may use 2 GB.
#
# BLUEDART_FUZZ_TIMEOUT: seconds per input before libFuzzer reports a hang (default 10).
set -euo pipefail

seconds=${1:-120}
if ! [[ $seconds =~ ^[0-9]+$ ]]; then
  echo "usage: scripts/fuzz.sh [SECONDS]" >&2
  exit 1
fi
cd "$(dirname "$0")/.."
build=${BLUEDART_FUZZ_BUILD:-build-sanitize}
shared=${BLUEDART_SHARED_DATA:-../shared/data}

bash scripts/sanitize-configure.sh "$build"
cmake --build "$build" --target fuzz_mesh_loader -j "${JOBS:-2}"

seeds="$build/seeds"
corpus="$build/corpus"
artifacts="$build/artifacts"
rm -rf "$seeds"
mkdir -p "$seeds" "$corpus" "$artifacts"
cp tests/fuzz/seeds/* "$seeds/"
if [[ -d $shared ]]; then
  while IFS= read -r -d '' file; do
    cp "$file" "$seeds/$(printf '%s' "$file" | md5sum | cut -c1-16)${file##*.}"
  done < <(find "$shared/gltf" "$shared/meshes" -type f \
             \( -name '*.glb' -o -name '*.gltf' -o -name '*.drc' \) -size -64k -print0 2>/dev/null)
else
  echo "fuzz: $shared absent, seeding from tests/fuzz/seeds only" >&2
fi
echo "fuzz: $(ls "$seeds" | wc -l) seed files, running for ${seconds}s" >&2

export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:allocator_may_return_null=1:max_allocation_size_mb=512}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
"$build/tests/fuzz/fuzz_mesh_loader" "$corpus" "$seeds" \
  -max_total_time="$seconds" -timeout="${BLUEDART_FUZZ_TIMEOUT:-10}" -rss_limit_mb=2048 -malloc_limit_mb=2048 \
  -max_len=65536 -dict=tests/fuzz/gltf.dict -use_value_profile=1 \
  -artifact_prefix="$artifacts/" -print_final_stats=1
