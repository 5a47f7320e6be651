// Draco decoding in a child process (ReadOptions::isolate_decoder, the default) against
// decoding in this process, on tori of growing size encoded here with Draco's default level-7
// settings. Each decode is the first in a fresh child of this benchmark, so neither side
// profits from a warm heap; rows alternate the two modes and report medians. Read the ratio:
// these machines are shared and noisy.
//
// usage: bluedart_decode_bench [--repeats N]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "bluedart/core/io/mesh_io.h"
#include "crafted_draco.h"  // tests/support: the Draco encoding of a textured grid

namespace {

using namespace bluedart::core;

// A torus of 2 n^2 triangles with texture coordinates, encoded with Draco's level-7 settings.
std::string torus_stream(int n) {
  return bluedart::testing::encode_textured_grid(n, [n](int i, int j) {
    const double u = 2 * std::numbers::pi * (i % n) / n, v = 2 * std::numbers::pi * (j % n) / n;
    return std::array<float, 5>{float((3 + std::cos(v)) * std::cos(u)),
                                float((3 + std::cos(v)) * std::sin(u)), float(std::sin(v)),
                                float(i) / n, float(j) / n};
  });
}

// Milliseconds of one read_mesh call made first thing in a fresh child of this process; < 0 on
// failure.
double first_decode_ms(const std::string& stream, bool isolate) {
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    io::ReadOptions options;
    options.isolate_decoder = isolate;
    const auto start = std::chrono::steady_clock::now();
    const bool ok = io::read_mesh(stream, options).has_value();
    double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!ok) ms = -1;
    const bool written = ::write(fds[1], &ms, sizeof(ms)) == sizeof(ms);
    ::_exit(written ? 0 : 1);
  }
  ::close(fds[1]);
  double ms = -1;
  if (::read(fds[0], &ms, sizeof(ms)) != sizeof(ms)) ms = -1;
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return ms;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int repeats = 5;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr, "usage: bluedart_decode_bench [--repeats N]\n");
      return 1;
    }
  }
  std::printf("%10s %10s %12s %12s %8s %10s\n", "faces", "drc_bytes", "in_proc_ms", "isolated_ms",
              "ratio", "extra_ms");
  for (int n : {60, 300, 1000}) {
    const std::string stream = torus_stream(n);
    if (stream.empty()) {
      std::fprintf(stderr, "encoding the %d x %d torus failed\n", n, n);
      return 1;
    }
    std::vector<double> here, there;
    for (int r = 0; r < repeats; ++r) {
      here.push_back(first_decode_ms(stream, false));
      there.push_back(first_decode_ms(stream, true));
    }
    const double a = median(here), b = median(there);
    if (a < 0 || b < 0) {
      std::fprintf(stderr, "decoding the %d x %d torus failed\n", n, n);
      return 1;
    }
    std::printf("%10d %10zu %12.1f %12.1f %8.2f %10.1f\n", 2 * n * n, stream.size(), a, b, b / a,
                b - a);
    std::fflush(stdout);
  }
  std::printf(
      "\nin_proc: isolate_decoder = false; isolated: the default (fork, limits, pipe).\n"
      "Each figure is the median of %d first calls in fresh processes.\n",
      repeats);
  return 0;
}
