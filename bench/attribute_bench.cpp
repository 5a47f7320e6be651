// The attribute stage's cost beside the sampling it follows (issue 21): for each textured
// input, sample() at N and then transfer_attributes on the same set, timed in the same
// process, best of `repeats`. Prints the transfer's share of the sampling time and the bytes a
// sample's attributes add in memory. Usage: bluedart_attribute_bench [N] [repeats] [files...]
// (default: 100000 samples, 3 repeats, the shared Avocado and Cesium Milk Truck).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/sampler.h"

using namespace bluedart::core;

namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t count = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 100000;
  const int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  std::vector<std::string> files;
  for (int i = 3; i < argc; ++i) files.push_back(argv[i]);
  if (files.empty()) {
    const std::string root = BLUEDART_SHARED_DATA_DIR;
    files = {root + "/gltf/Avocado/glTF/Avocado.gltf",
             root + "/gltf/CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb"};
  }
  std::printf("%-22s %8s %9s %11s %11s %8s %9s %11s\n", "input", "faces", "samples", "sample ms",
              "transfer ms", "share", "lookups", "B/sample");
  for (const std::string& file : files) {
    auto loaded = io::read_mesh_file(file);
    if (!loaded) {
      std::fprintf(stderr, "%s: %s (skipped)\n", file.c_str(), loaded.error().message.c_str());
      continue;
    }
    SampleOptions options;
    options.target_count = count;
    double best_sample = 1e300, best_transfer = 1e300;
    std::size_t samples = 0, lookups = 0, extra_bytes = 0;
    for (int r = 0; r < repeats; ++r) {
      auto start = std::chrono::steady_clock::now();
      auto set = sample(loaded->mesh, options);
      const double sample_ms = ms_since(start);
      if (!set) {
        std::fprintf(stderr, "%s: %s\n", file.c_str(), set.error().message.c_str());
        return 1;
      }
      start = std::chrono::steady_clock::now();
      auto report = transfer_attributes(loaded->mesh, loaded->attributes, {}, set->points);
      const double transfer_ms = ms_since(start);
      if (!report) {
        std::fprintf(stderr, "%s: %s\n", file.c_str(), report.error().message.c_str());
        return 1;
      }
      best_sample = std::min(best_sample, sample_ms);
      best_transfer = std::min(best_transfer, transfer_ms);
      const PointSet& points = set->points;
      samples = points.size();
      lookups = report->texture_lookups;
      extra_bytes = points.source_faces.size() * sizeof(std::uint32_t) +
                    points.barycentrics.size() * sizeof(Eigen::Vector3f) +
                    points.texcoords.size() * sizeof(Eigen::Vector2f) +
                    points.colors.size() * sizeof(Eigen::Vector4f) +
                    points.materials.size() * sizeof(std::uint32_t);
    }
    std::string name = file.substr(file.find_last_of('/') + 1);
    std::printf("%-22s %8zu %9zu %11.1f %11.2f %7.2f%% %9zu %11.1f\n", name.c_str(),
                loaded->mesh.faces.size(), samples, best_sample, best_transfer,
                100.0 * best_transfer / best_sample, lookups,
                samples ? static_cast<double>(extra_bytes) / samples : 0.0);
  }
  return 0;
}
