// No-op coverage callbacks for the executables of the instrumented build tree that are not the
// libFuzzer target (the sanitizer suites and the standalone fuzz drivers; see
// scripts/sanitize-configure.sh). g++'s -fsanitize-coverage=trace-pc,trace-cmp calls these and
// libasan does not define them; the integer comparison callbacks it does define (weakly).
// fuzz_mesh_loader links tests/fuzz/coverage_shim.cpp instead, which counts the edges.

extern "C" __attribute__((no_sanitize_coverage)) void __sanitizer_cov_trace_pc() {}
extern "C" __attribute__((no_sanitize_coverage)) void __sanitizer_cov_trace_cmpf(float, float) {}
extern "C" __attribute__((no_sanitize_coverage)) void __sanitizer_cov_trace_cmpd(double, double) {}
