// Edge coverage for libFuzzer from g++'s -fsanitize-coverage=trace-pc. The core library needs
// C++23 std::expected, which Debian's clang 14 cannot compile with libstdc++ 12, so g++
// instruments the code; libFuzzer 14 no longer reads trace-pc itself, so this file hashes
// (previous block, block) pairs into inline 8-bit counters that libFuzzer does read.
// Linked before libFuzzer with --allow-multiple-definition to replace its trace-pc stub.

#include <cstddef>
#include <cstdint>

extern "C" void __sanitizer_cov_8bit_counters_init(std::uint8_t* start, std::uint8_t* stop);

namespace {

constexpr std::size_t kCounterBits = 18;
alignas(64) std::uint8_t counters[std::size_t{1} << kCounterBits];

struct Register {
  Register() { __sanitizer_cov_8bit_counters_init(counters, counters + sizeof(counters)); }
} register_counters;

thread_local std::uintptr_t previous_block = 0;

}  // namespace

extern "C" __attribute__((no_sanitize_coverage, no_sanitize_address, no_sanitize_undefined)) void
__sanitizer_cov_trace_pc() {
  const auto block = reinterpret_cast<std::uintptr_t>(__builtin_return_address(0));
  const std::uint64_t edge = (block ^ (previous_block >> 1)) * 0x9E3779B97F4A7C15ull;
  previous_block = block;
  ++counters[edge >> (64 - kCounterBits)];
}

// g++ also traces floating-point comparisons, which libFuzzer has no use for.
extern "C" __attribute__((no_sanitize_coverage)) void __sanitizer_cov_trace_cmpf(float, float) {}
extern "C" __attribute__((no_sanitize_coverage)) void __sanitizer_cov_trace_cmpd(double, double) {}
