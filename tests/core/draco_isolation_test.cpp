// Draco decoding in a child process under CPU and memory limits (io/isolated.h): the child
// runner itself, a crafted stream that libdraco 1.5 would spin on for seconds, and agreement
// of isolated and in-process decoding on valid, truncated and corrupted streams.

#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "crafted_draco.h"
#include "io/formats.h"
#include "io/isolated.h"
#include "io_test_support.h"
#include "test_data.h"

namespace bluedart::core::io {
namespace {

using detail::IsolationLimits;
using detail::run_isolated;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ---------------------------------------------------------------------------------------------
// The child runner.

// Runs `work` isolated; what it returns (or writes as a string) comes back as a string.
Result<std::string> run_returning(const IsolationLimits& limits,
                                  const std::function<Result<std::string>()>& work,
                                  std::string_view context) {
  std::string received;
  auto done = run_isolated(
      limits,
      [&](detail::ChildWriter& out) -> Result<void> {
        auto bytes = work();
        if (!bytes) return std::unexpected(bytes.error());
        out.put_vector(*bytes);
        return {};
      },
      [&](detail::ParentReader& in) { return in.get_vector(received, std::uint64_t{1} << 32); },
      context);
  if (!done) return std::unexpected(done.error());
  return received;
}

TEST(Isolated, ReturnsTheChildsBytesIntact) {
  std::string expected(24u << 20, '\0');
  for (std::size_t i = 0; i < expected.size(); ++i) expected[i] = static_cast<char>(i * 131 % 251);
  auto result = run_returning(
      {}, [&]() -> Result<std::string> { return expected; }, "test");
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_TRUE(*result == expected);
  result = run_returning(
      {}, []() -> Result<std::string> { return std::string(); }, "test");
  ASSERT_TRUE(result.has_value()) << result.error().message;
  EXPECT_TRUE(result->empty());
}

TEST(Isolated, PassesTheChildsErrorThrough) {
  auto result = run_returning(
      {}, []() -> Result<std::string> { return make_error(ErrorCode::kUnsupported, "no way"); },
      "test");
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kUnsupported);
  EXPECT_EQ(result.error().message, "no way");
}

TEST(Isolated, AResultThatDoesNotReadBackIsAnInternalError) {
  // The child writes 8 MB; the parent reads a count it refuses: the child is stopped, not left
  // blocked on the pipe.
  auto done = run_isolated(
      {},
      [](detail::ChildWriter& out) -> Result<void> {
        out.put_vector(std::string(8u << 20, 'x'));
        return {};
      },
      [](detail::ParentReader& in) {
        std::string small;
        return in.get_vector(small, 1000);
      },
      "short");
  ASSERT_FALSE(done.has_value());
  EXPECT_EQ(done.error().code, ErrorCode::kInternal);
  EXPECT_EQ(done.error().message, "short: the decoder process failed without a result");
}

TEST(Isolated, StopsAChildOverItsCpuLimit) {
  IsolationLimits limits;
  limits.cpu_seconds = 1;
  const auto start = std::chrono::steady_clock::now();
  auto result = run_returning(
      limits,
      []() -> Result<std::string> {
        // Spins for up to 30 s of wall time: only the CPU limit ends it sooner.
        const auto begin = std::chrono::steady_clock::now();
        volatile std::uint64_t counter = 0;
        while (std::chrono::steady_clock::now() - begin < std::chrono::seconds(30))
          counter = counter + 1;
        return std::string("finished");
      },
      "spin");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_FALSE(result.has_value()) << "the child ran to the end (" << seconds << " s)";
  EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded);
  EXPECT_TRUE(contains(result.error().message, "spin: decoding used more than 1 s of CPU time"))
      << result.error().message;
  EXPECT_LT(seconds, 25.0);
}

TEST(Isolated, StopsAChildOverItsMemoryLimit) {
  IsolationLimits limits;
  limits.memory_bytes = std::size_t{256} << 20;
  auto result = run_returning(
      limits,
      []() -> Result<std::string> {
        // 8 GB of address space in 64 MB blocks, never touched: fails only under the limit.
        std::vector<std::unique_ptr<char[]>> blocks;
        for (int i = 0; i < 128; ++i) blocks.emplace_back(new char[std::size_t{64} << 20]);
        return std::string("allocated");
      },
      "memory");
  ASSERT_FALSE(result.has_value());
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer's allocator aborts when mmap fails instead of throwing std::bad_alloc
  // (gcc 12), so here the limit shows as the child's abort.
  EXPECT_TRUE(contains(result.error().message, "memory: the decoder crashed on this stream"))
      << result.error().message;
  return;
#endif
  EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded);
  EXPECT_TRUE(contains(result.error().message, "more than 256 MB of memory"))
      << result.error().message;
}

TEST(Isolated, AChildThatCrashesIsAnErrorHere) {
  auto result = run_returning(
      {}, []() -> Result<std::string> { std::abort(); }, "crash");
  ASSERT_FALSE(result.has_value());
  EXPECT_EQ(result.error().code, ErrorCode::kBadInput);
  EXPECT_TRUE(contains(
      result.error().message,
      "crash: the decoder crashed on this stream (signal " + std::to_string(SIGABRT) + ")"))
      << result.error().message;
}

// ---------------------------------------------------------------------------------------------
// Draco streams.

TEST(DracoIsolation, ACraftedOrientationCountIsStoppedByTheCpuLimit) {
  const int cells = 12;
  const std::string stream = testing::textured_grid_stream(cells);
  ASSERT_FALSE(stream.empty());
  ASSERT_TRUE(detail::read_draco(stream, {}).has_value());

  // In-process, libdraco would allocate 256 MB and decode 2^31 bits for the right one
  // (about 5 s on one core); the child is stopped at 1 s of CPU time.
  ReadOptions options;
  options.decoder_cpu_seconds = 1;
  int stopped = 0;
  const std::vector<std::string> crafted = testing::crafted_orientation_streams(stream, cells);
  const int candidates = static_cast<int>(crafted.size());
  for (const std::string& bytes : crafted) {
    const auto start = std::chrono::steady_clock::now();
    auto mesh = detail::read_draco(bytes, options);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!mesh && mesh.error().code == ErrorCode::kLimitExceeded) {
      EXPECT_TRUE(contains(mesh.error().message, "Draco: decoding used more than 1 s of CPU time"))
          << mesh.error().message;
      EXPECT_LT(seconds, 20.0);
      ++stopped;
    }
  }
  EXPECT_GT(candidates, 0);
  EXPECT_GE(stopped, 1) << "no crafted count reached the CPU limit among " << candidates;
}

TEST(DracoIsolation, AHugeDeclaredPointCountIsStoppedByTheMemoryLimit) {
  const std::string honest = testing::point_cloud_declaring(10, 10);
  ASSERT_FALSE(honest.empty());
  auto points = read_points(honest, {});
  ASSERT_TRUE(points.has_value()) << points.error().message;
  EXPECT_EQ(points->size(), 10u);

  // 572 million declared points: libdraco asks for 2.3 GB before it reads any attribute data.
  // The child's address space allows 1 GiB plus 1 KiB per input byte.
  const std::string crafted = testing::point_cloud_declaring(10, 572391423);
  for (const auto& read : {std::function([&] { return read_points(crafted, {}); }),
                           std::function([&] { return detail::read_draco_points(crafted, {}); })}) {
    const auto start = std::chrono::steady_clock::now();
    auto result = read();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_FALSE(result.has_value());
    EXPECT_LT(seconds, 20.0);
#if defined(__SANITIZE_ADDRESS__)
    // AddressSanitizer's operator new aborts on a refused allocation instead of throwing
    // std::bad_alloc (gcc 12): here the limit shows as the child's abort.
    EXPECT_TRUE(contains(result.error().message, "the decoder crashed on this stream"))
        << result.error().message;
    continue;
#endif
    EXPECT_EQ(result.error().code, ErrorCode::kLimitExceeded) << result.error().message;
    EXPECT_TRUE(contains(result.error().message, "MB of memory")) << result.error().message;
  }
  // The same stream as a mesh is refused for what it is, before any decoding.
  auto mesh = detail::read_draco(crafted, {});
  ASSERT_FALSE(mesh.has_value());
  EXPECT_TRUE(contains(mesh.error().message, "point cloud has no faces")) << mesh.error().message;
}

// Isolated and in-process decoding agree: the same triangles or the same error.
void expect_same(std::string_view bytes) {
  ReadOptions in_process;
  in_process.isolate_decoder = false;
  auto here = detail::read_draco(bytes, in_process);
  auto there = detail::read_draco(bytes, {});
  ASSERT_EQ(here.has_value(), there.has_value()) << (here ? there.error() : here.error()).message;
  if (here) {
    ASSERT_EQ(here->mesh.positions, there->mesh.positions);
    ASSERT_EQ(here->mesh.faces, there->mesh.faces);
  } else {
    EXPECT_EQ(here.error().code, there.error().code);
    EXPECT_EQ(here.error().message, there.error().message);
  }
  auto points_here = detail::read_draco_points(bytes, in_process);
  auto points_there = detail::read_draco_points(bytes, {});
  ASSERT_EQ(points_here.has_value(), points_there.has_value());
  if (points_here) {
    ASSERT_EQ(points_here->positions, points_there->positions);
    ASSERT_EQ(points_here->normals, points_there->normals);
    ASSERT_EQ(points_here->classes, points_there->classes);
    ASSERT_EQ(points_here->radii, points_there->radii);
  } else {
    EXPECT_EQ(points_here.error().message, points_there.error().message);
  }
}

TEST(DracoIsolation, SameResultAsInProcessOnValidTruncatedAndCorruptedStreams) {
  std::vector<std::string> streams = {testing::textured_grid_stream(6)};
  PointSet points;
  std::mt19937 random(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  for (int i = 0; i < 40; ++i) {
    points.positions.emplace_back(uniform(random), uniform(random), uniform(random));
    points.normals.push_back(points.positions.back().normalized());
    points.classes.push_back(static_cast<VertexClass>(i % 3));
    points.radii.push_back(0.1f * static_cast<float>(i % 5 + 1));
  }
  auto written = detail::write_draco_points(points);
  ASSERT_TRUE(written.has_value());
  streams.push_back(*written);
  if (const auto path = testing::shared_file("meshes/hand.drc")) {
    streams.push_back(testing::file_bytes(*path));
  }
  for (const std::string& stream : streams) {
    expect_same(stream);
    for (std::size_t size = 0; size < stream.size(); size += 1 + stream.size() / 23) {
      expect_same(std::string_view(stream).substr(0, size));
    }
    for (int trial = 0; trial < 30; ++trial) {
      std::string mutated = stream;
      mutated[random() % mutated.size()] ^= static_cast<char>(1u << (random() % 8));
      expect_same(mutated);
    }
  }
}

TEST(DracoIsolation, LimitsStillApplyBeforeTheChildStarts) {
  const std::string stream = testing::textured_grid_stream(4);
  ReadOptions options;
  options.max_input_bytes = stream.size() - 1;
  auto mesh = detail::read_draco(stream, options);
  ASSERT_FALSE(mesh.has_value());
  EXPECT_EQ(mesh.error().code, ErrorCode::kLimitExceeded);
  EXPECT_TRUE(contains(mesh.error().message, "max_input_bytes")) << mesh.error().message;
  options = {};
  options.max_faces = 10;
  mesh = detail::read_draco(stream, options);
  ASSERT_FALSE(mesh.has_value());
  EXPECT_TRUE(contains(mesh.error().message, "faces exceed max_faces = 10"))
      << mesh.error().message;
}

}  // namespace
}  // namespace bluedart::core::io
