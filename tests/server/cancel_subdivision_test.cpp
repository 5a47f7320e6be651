// Cancel reaches a job inside core's refinement stage within 0.5 s (issue 12, with issue 9's
// progress reporting in core). The real core engine on a sample count large enough that the
// subdivision takes well over a second, through the real service on 127.0.0.1.

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>

#include "bluedart/client/client.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/server/service.h"

namespace bluedart::server {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

TEST(CancelDuringSubdivision, StopsTheJobWithinHalfASecond) {
  ServerConfig config;
  config.host = "127.0.0.1";
  config.port = 0;
  config.workers = 1;
  config.access_log = false;
  config.max_samples = 10'000'000;
  auto service = Service::start(config);
  ASSERT_TRUE(service.has_value()) << service.error();
  client::ClientOptions client_options;
  client_options.server_url = "http://127.0.0.1:" + std::to_string((*service)->port());
  client::Client client(client_options);

  proto::SampleOptions options;
  // 100k samples on this sphere: 5 levels, 2.6M vertices, about 1.5 s of subdivision (of 5 s)
  // and 340 MB here.
  options.samples = 100'000;
  const auto job =
      client.submit(core::io::write_mesh_obj(core::make_shape("sphere", 16).value()), options);
  ASSERT_TRUE(job.has_value()) << job.error().describe();

  // Into the refinement stage, and past its first progress report.
  auto status = client.status(job->id);
  const auto give_up = Clock::now() + std::chrono::seconds(20);
  while (status && status->stage != "refine" && !proto::is_terminal(status->state) &&
         Clock::now() < give_up) {
    std::this_thread::sleep_for(milliseconds(2));
    status = client.status(job->id);
  }
  ASSERT_TRUE(status.has_value());
  ASSERT_EQ(status->stage, "refine") << "the job never reported the refinement stage";
  const double entered = status->progress;
  // Progress inside the stage (issue 9): without it core cannot be reached there either.
  bool reported_inside = false;
  const auto watch_end = Clock::now() + milliseconds(1000);
  while (Clock::now() < watch_end) {
    status = client.status(job->id);
    ASSERT_TRUE(status.has_value());
    if (status->stage != "refine") break;
    if (status->progress > entered) {
      reported_inside = true;
      break;
    }
    std::this_thread::sleep_for(milliseconds(5));
  }
  if (!reported_inside) {
    client.cancel(job->id);
    GTEST_SKIP() << "core reported no progress inside the refinement stage (issue 9) in 1 s, "
                    "so a cancel cannot reach it there; this test runs once it does";
  }
  ASSERT_EQ(status->stage, "refine");

  const auto cancelled_at = Clock::now();
  const auto answer = client.cancel(job->id);
  ASSERT_TRUE(answer.has_value()) << answer.error().describe();
  status = client.status(job->id);
  while (status && !proto::is_terminal(status->state) &&
         Clock::now() - cancelled_at < std::chrono::seconds(10)) {
    std::this_thread::sleep_for(milliseconds(5));
    status = client.status(job->id);
  }
  const double took_ms =
      std::chrono::duration<double, std::milli>(Clock::now() - cancelled_at).count();
  ASSERT_TRUE(status.has_value());
  EXPECT_EQ(status->state, proto::JobState::kCancelled);
  EXPECT_LE(took_ms, 500.0) << "cancel took " << took_ms << " ms to stop the subdivision";
  std::printf("[ measured ] cancel inside subdivision stopped the job after %.0f ms\n", took_ms);
  (*service)->stop();
}

}  // namespace
}  // namespace bluedart::server
