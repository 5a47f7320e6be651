#pragma once
// Runs a piece of third-party decoding in a child process under CPU-time and memory limits.
//
// Used for Draco: libdraco 1.5 trusts counts it reads from the stream (a 4-byte orientation
// count in the texture-coordinate predictor makes it allocate 256 MB and loop 2^31 times), so
// a crafted file of a few kilobytes can hold a CPU for seconds per attribute and exhaust
// memory. In a child the decoder can be stopped; a crash there is an error, not our crash.
// Private to core/src/io.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "bluedart/core/error.h"

namespace bluedart::core::io::detail {

struct IsolationLimits {
  double cpu_seconds = 10.0;  ///< CPU time of the child (RLIMIT_CPU: rounded, at least 1 s)
  std::size_t memory_bytes = 1u << 30;  ///< address space the child may add to what it inherits
};

/// Child side of the transfer: writes straight into the pipe (no staging copy).
class ChildWriter {
 public:
  explicit ChildWriter(int fd) : fd_(fd) {}
  bool write(const void* data, std::size_t size);
  template <class T>
  bool put(const T& value) {
    return write(&value, sizeof(T));
  }
  template <class Vector>
  bool put_vector(const Vector& values) {
    return put<std::uint64_t>(values.size()) &&
           write(values.data(), values.size() * sizeof(typename Vector::value_type));
  }
  bool started() const { return started_; }

 private:
  friend class IsolatedRun;
  int fd_;
  bool started_ = false;
};

/// Parent side: reads straight into the destination, under the run's wall-clock deadline.
class ParentReader {
 public:
  bool read(void* out, std::size_t size);
  template <class T>
  bool get(T& value) {
    return read(&value, sizeof(T));
  }
  /// Reads a vector written by put_vector; refuses counts over `max_count`.
  template <class Vector>
  bool get_vector(Vector& values, std::uint64_t max_count) {
    std::uint64_t count = 0;
    if (!get(count) || count > max_count) return false;
    values.resize(count);
    return read(values.data(), count * sizeof(typename Vector::value_type));
  }
  bool timed_out() const { return timed_out_; }
  bool ended() const { return ended_; }  ///< the child closed the pipe before a read was done

 private:
  friend class IsolatedRun;
  int fd_ = -1;
  long long deadline_ms_ = 0;  // steady-clock milliseconds
  bool timed_out_ = false;
  bool ended_ = false;
};

/// Runs `work` in a forked child and `receive` here on what it writes. The child's `work`
/// first does everything that can fail and returns an error or writes its result through the
/// writer; `receive` reads that result back (called only when the child reported success).
/// Failures of the child itself: over the CPU limit or killed -> kLimitExceeded; over the
/// memory limit (std::bad_alloc) -> kLimitExceeded; crashed (a signal) -> kBadInput; fork or
/// pipe failure, or a result that does not read back -> kInternal. Messages start with
/// `context` (the child's own errors are passed through as it made them). The child runs only
/// `work` and leaves with _exit (no atexit handlers, no flushing of the parent's streams).
Result<void> run_isolated(const IsolationLimits& limits,
                          const std::function<Result<void>(ChildWriter&)>& work,
                          const std::function<bool(ParentReader&)>& receive,
                          std::string_view context);

}  // namespace bluedart::core::io::detail
