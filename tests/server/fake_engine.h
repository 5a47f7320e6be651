#pragma once
// A controllable engine for the queue, limit and drain tests: decoding accepts any bytes
// except a few magic prefixes, and a run reports progress until a gate opens (or the server
// tells it to stop), so tests decide exactly when jobs are running or finished.

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bluedart/proto/error.h"
#include "bluedart/proto/spectrum.h"
#include "bluedart/server/engine.h"

namespace bluedart::testing {

/// Shared state of a fake engine.
struct FakeControl {
  std::mutex mutex;
  std::condition_variable changed;
  bool open = true;                          ///< runs finish when open; block while closed
  int running = 0;                           ///< runs in progress
  int started = 0;                           ///< runs started so far
  std::size_t payload_bytes = 1000;          ///< size of each encoded result
  std::string last_body;                     ///< the bytes the last decode was given
  int passes = 0;                            ///< runs that may finish while the gate is closed
  std::vector<std::uint64_t> started_seeds;  ///< the seed of every run, in start order

  void close_gate() {
    const std::lock_guard lock(mutex);
    open = false;
  }
  void open_gate() {
    {
      const std::lock_guard lock(mutex);
      open = true;
    }
    changed.notify_all();
  }
  /// Lets `count` more runs finish while the gate stays closed (one job at a time).
  void release(int count) {
    {
      const std::lock_guard lock(mutex);
      passes += count;
    }
    changed.notify_all();
  }
  /// Blocks until `count` runs have started (or 10 s pass); true when they have.
  bool wait_started(int count) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, std::chrono::seconds(10), [&] { return started >= count; });
  }
  /// Blocks until `count` runs are in progress (or 10 s pass); true when they are.
  bool wait_running(int count) {
    std::unique_lock lock(mutex);
    return changed.wait_for(lock, std::chrono::seconds(10), [&] { return running >= count; });
  }
};

/// The points a fake job produces: a fixed function of the options (so tests can check them).
inline std::string fake_points(const proto::SampleOptions& options, proto::PointFormat format,
                               std::size_t size) {
  std::string text = "points:" + std::string(proto::to_string(format)) + ":" +
                     std::to_string(options.samples) + ":" + std::to_string(options.seed) + ":";
  text.resize(std::max(size, text.size()), '.');
  return text;
}

/// The fake engine's spectrum document: empty, but of the documented shape.
inline std::string fake_spectrum_json() {
  return proto::to_text(proto::to_json(proto::Spectrum{}));
}
/// The fake engine's spectrum figure.
inline std::string fake_spectrum_svg() {
  return R"(<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><text>fake</text></svg>)";
}

inline server::Engine fake_engine(FakeControl& control) {
  server::Engine engine;
  engine.decode = [&control](std::string_view bytes,
                             const server::DecodeLimits&) -> core::Result<server::DecodedInput> {
    {
      const std::lock_guard lock(control.mutex);
      control.last_body = std::string(bytes);
    }
    if (bytes.starts_with("UNSUPPORTED")) {
      return core::make_error(core::ErrorCode::kUnsupported, "not a mesh format we read");
    }
    if (bytes.starts_with("BAD")) {
      return core::make_error(core::ErrorCode::kBadInput, "truncated at byte 3");
    }
    if (bytes.starts_with("THROW")) throw std::runtime_error("secret detail");
    server::DecodedInput input;
    input.format = "test";
    return input;
  };
  engine.run = [&control](const server::DecodedInput&, const proto::SampleOptions& options,
                          const server::JobResources&,
                          const server::ProgressSink& progress) -> core::Result<server::JobOutput> {
    if (options.seed == 666) throw std::runtime_error("engine exploded");
    {
      const std::lock_guard lock(control.mutex);
      ++control.running;
      ++control.started;
      control.started_seeds.push_back(options.seed);
    }
    control.changed.notify_all();
    struct Leave {
      FakeControl& control;
      ~Leave() {
        {
          const std::lock_guard lock(control.mutex);
          --control.running;
        }
        control.changed.notify_all();
      }
    } leave{control};
    double fraction = 0.01;
    for (;;) {
      if (!progress("throw", fraction)) {
        return core::make_error(core::ErrorCode::kCancelled, "stopped by the progress callback");
      }
      std::unique_lock lock(control.mutex);
      if (control.changed.wait_for(lock, std::chrono::milliseconds(5),
                                   [&] { return control.open || control.passes > 0; })) {
        if (!control.open) --control.passes;
        break;
      }
      fraction = std::min(0.9, fraction + 0.01);
    }
    server::JobOutput output;
    output.format = options.format;
    output.encoded = fake_points(options, options.format, control.payload_bytes);
    output.summary.count = options.samples;
    output.summary.requested = options.samples;
    output.summary.input_format = "test";
    output.summary.points_format = std::string(proto::to_string(options.format));
    output.summary.points_bytes = output.encoded.size();
    output.summary.has_spectrum = options.spectrum;
    output.points.positions.resize(1);
    if (options.spectrum) {
      output.spectrum_json = fake_spectrum_json();
      output.spectrum_svg = fake_spectrum_svg();
    }
    return output;
  };
  engine.encode = [&control](const server::JobOutput& output, proto::OutputKind,
                             proto::OutputFormat format) -> core::Result<std::string> {
    proto::SampleOptions options;
    options.samples = output.summary.count;
    return "re-encoded " + fake_points(options, format, 10);
  };
  return engine;
}

}  // namespace bluedart::testing
