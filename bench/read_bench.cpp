// Mesh reading on several threads (ReadOptions::threads) against one, on files given on the
// command line: each file's bytes are loaded once, then read_mesh runs on them with every
// thread count in turn, the counts alternated over the repeats, and the medians printed with
// their ratio to one thread. Every read must give the same mesh (positions and faces hashed),
// or the program fails. Read the ratios: these machines are shared and noisy.
//
// usage: bluedart_read_bench FILE... [--threads 1,2] [--repeats N]
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "bluedart/core/io/mesh_io.h"

namespace {

using namespace bluedart::core;

// FNV-1a over the positions' and faces' bytes.
std::uint64_t mesh_hash(const TriangleMesh& mesh) {
  std::uint64_t hash = 1469598103934665603ull;
  const auto add = [&](const void* data, std::size_t size) {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 1099511628211ull;
  };
  add(mesh.positions.data(), mesh.positions.size() * sizeof(mesh.positions[0]));
  add(mesh.faces.data(), mesh.faces.size() * sizeof(mesh.faces[0]));
  return hash;
}

std::vector<unsigned> parse_counts(const char* text) {
  std::vector<unsigned> counts;
  for (const char* p = text; *p;) {
    char* end = nullptr;
    const unsigned long value = std::strtoul(p, &end, 10);
    if (end == p || value == 0 || value > 1024) {
      std::fprintf(stderr, "--threads expects a list like 1,2 of counts in [1, 1024], got '%s'\n",
                   text);
      std::exit(1);
    }
    counts.push_back(static_cast<unsigned>(value));
    p = *end == ',' ? end + 1 : end;
  }
  return counts;
}

// CPU milliseconds this process has used, all threads.
double cpu_ms() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return now.tv_sec * 1e3 + now.tv_nsec / 1e6;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> files;
  std::vector<unsigned> thread_counts = {1, 2};
  int repeats = 3;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc) {
      thread_counts = parse_counts(argv[++i]);
    } else if (std::strcmp(argv[i], "--repeats") == 0 && i + 1 < argc) {
      repeats = std::max(1, std::atoi(argv[++i]));
    } else if (argv[i][0] == '-') {
      std::fprintf(stderr, "usage: %s FILE... [--threads 1,2] [--repeats N]\n", argv[0]);
      return 1;
    } else {
      files.push_back(argv[i]);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr, "usage: %s FILE... [--threads 1,2] [--repeats N]\n", argv[0]);
    return 1;
  }
  std::printf(
      "| file | MB | faces | threads | read ms (median of %d) | CPU ms | speedup over the first "
      "count |\n",
      repeats);
  std::printf("|---|---|---|---|---|---|---|\n");
  for (const std::string& file : files) {
    io::ReadOptions limits;
    limits.max_input_bytes = std::size_t{1} << 34;
    auto bytes = io::read_file_bytes(file, limits.max_input_bytes);
    if (!bytes) {
      std::fprintf(stderr, "%s: %s\n", file.c_str(), bytes.error().message.c_str());
      return 2;
    }
    std::vector<std::vector<double>> times(thread_counts.size()), cpu(thread_counts.size());
    std::uint64_t expected = 0;
    std::size_t faces = 0;
    for (int round = 0; round < repeats; ++round) {
      for (std::size_t t = 0; t < thread_counts.size(); ++t) {
        // Alternate the order each round so neither count always runs on a warm cache.
        const std::size_t k = round % 2 == 0 ? t : thread_counts.size() - 1 - t;
        io::ReadOptions options = limits;
        options.max_vertices = options.max_faces = std::size_t{1} << 32;
        options.read_attributes = false;
        options.threads = thread_counts[k];
        const auto start = std::chrono::steady_clock::now();
        const double cpu_start = cpu_ms();
        auto loaded = io::read_mesh(*bytes, options);
        const double ms =
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                .count();
        const double cpu_used = cpu_ms() - cpu_start;
        if (!loaded) {
          std::fprintf(stderr, "%s: %s\n", file.c_str(), loaded.error().message.c_str());
          return 2;
        }
        const std::uint64_t hash = mesh_hash(loaded->mesh);
        if (round == 0 && t == 0) {
          expected = hash;
          faces = loaded->mesh.faces.size();
        } else if (hash != expected) {
          std::fprintf(stderr, "%s: %u threads read a different mesh\n", file.c_str(),
                       thread_counts[k]);
          return 3;
        }
        times[k].push_back(ms);
        cpu[k].push_back(cpu_used);
      }
    }
    const double base = median(times[0]);
    for (std::size_t t = 0; t < thread_counts.size(); ++t) {
      const double ms = median(times[t]);
      std::printf("| %s | %.1f | %zu | %u | %.0f | %.0f | %.2f |\n", file.c_str(),
                  static_cast<double>(bytes->size()) / 1e6, faces, thread_counts[t], ms,
                  median(cpu[t]), base / ms);
    }
  }
  return 0;
}
