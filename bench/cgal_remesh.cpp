// CGAL's isotropic remeshing as the peer of `bluedart remesh`, for bench/remesh_bench.sh.
// A standalone program: the script compiles it with g++ against Debian's header-only
// libcgal-dev (5.5); it is not part of the CMake build or CI.
//
// usage: cgal_remesh INPUT N OUT.off [--iterations K] [--sharp-degrees D]
//   INPUT  OFF, OBJ, PLY or STL (CGAL's readers; a polygon soup is repaired and oriented,
//          polygons are triangulated)
//   N      vertex count wanted; the target edge length is the one an equilateral mesh of the
//          input's area would have at N vertices: A = N * sqrt(3)/2 * L^2, so
//          L = sqrt(2 A / (sqrt(3) N)) (each vertex owns two triangles of area sqrt(3)/4 L^2)
//   --iterations K      isotropic_remeshing iterations (default 5)
//   --sharp-degrees D   edges whose dihedral angle exceeds D degrees are constrained, and
//                       are split and collapsed along their polyline (protect_constraints
//                       false, default 60)
// Prints one JSON object on stdout: the target edge length, the sharp edge count, the output
// counts and the wall time of detect_sharp_edges and of the isotropic_remeshing call (ms).
// exit codes: 0 ok, 1 usage, 2 cannot read INPUT, 4 cannot write OUT
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/triangulate_faces.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/IO/polygon_mesh_io.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
using EdgeIndex = boost::graph_traits<Mesh>::edge_descriptor;
namespace pmp = CGAL::Polygon_mesh_processing;

constexpr int kExitOk = 0;
constexpr int kExitUsage = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitCannotWrite = 4;

int usage(const char* message) {
  std::fprintf(stderr,
               "cgal_remesh: %s\nusage: cgal_remesh INPUT N OUT.off [--iterations K] "
               "[--sharp-degrees D]\n",
               message);
  return kExitUsage;
}

double elapsed_ms(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

int run(int argc, char** argv) {
  if (argc < 4) return usage("missing arguments");
  const std::string input_path = argv[1];
  const long target_count = std::strtol(argv[2], nullptr, 10);
  const std::string output_path = argv[3];
  if (target_count < 4) return usage("N must be an integer >= 4");
  int iterations = 5;
  double sharp_degrees = 60.0;
  for (int index = 4; index < argc; ++index) {
    const std::string flag = argv[index];
    if (index + 1 >= argc) return usage(("missing value after " + flag).c_str());
    const char* value = argv[++index];
    if (flag == "--iterations") {
      iterations = std::atoi(value);
      if (iterations < 1 || iterations > 100) return usage("--iterations must be in [1, 100]");
    } else if (flag == "--sharp-degrees") {
      sharp_degrees = std::atof(value);
      if (!(sharp_degrees > 0 && sharp_degrees < 180)) {
        return usage("--sharp-degrees must be in (0, 180)");
      }
    } else {
      return usage(("unknown option " + flag).c_str());
    }
  }

  Mesh mesh;
  if (!CGAL::IO::read_polygon_mesh(input_path, mesh) || mesh.number_of_faces() == 0) {
    std::fprintf(stderr, "cgal_remesh: cannot read a polygon mesh from %s\n", input_path.c_str());
    return kExitBadInput;
  }
  if (!CGAL::is_triangle_mesh(mesh)) pmp::triangulate_faces(mesh);
  const std::size_t input_vertices = mesh.number_of_vertices();
  const std::size_t input_faces = mesh.number_of_faces();

  const double area = CGAL::to_double(pmp::area(mesh));
  const double edge_length =
      std::sqrt(2.0 * area / (std::sqrt(3.0) * static_cast<double>(target_count)));

  auto sharp = mesh.add_property_map<EdgeIndex, bool>("e:sharp", false).first;
  const auto detect_start = std::chrono::steady_clock::now();
  pmp::detect_sharp_edges(mesh, sharp_degrees, sharp);
  const double detect_ms = elapsed_ms(detect_start);
  std::size_t sharp_edges = 0;
  for (EdgeIndex edge : edges(mesh)) sharp_edges += sharp[edge] ? 1 : 0;

  const auto remesh_start = std::chrono::steady_clock::now();
  pmp::isotropic_remeshing(faces(mesh), edge_length, mesh,
                           CGAL::parameters::number_of_iterations(iterations)
                               .edge_is_constrained_map(sharp)
                               .protect_constraints(false));
  const double remesh_ms = elapsed_ms(remesh_start);
  mesh.collect_garbage();

  std::ofstream out(output_path);
  if (!out || !CGAL::IO::write_OFF(out, mesh, CGAL::parameters::stream_precision(17))) {
    std::fprintf(stderr, "cgal_remesh: cannot write %s\n", output_path.c_str());
    return kExitCannotWrite;
  }
  std::printf(
      "{\"input_vertices\": %zu, \"input_faces\": %zu, \"area\": %.17g, "
      "\"target_edge_length\": %.17g, \"iterations\": %d, \"sharp_degrees\": %g, "
      "\"sharp_edges\": %zu, \"vertices\": %zu, \"faces\": %zu, \"detect_ms\": %.3f, "
      "\"remesh_ms\": %.3f}\n",
      input_vertices, input_faces, area, edge_length, iterations, sharp_degrees, sharp_edges,
      static_cast<std::size_t>(mesh.number_of_vertices()),
      static_cast<std::size_t>(mesh.number_of_faces()), detect_ms, remesh_ms);
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "cgal_remesh: %s\n", error.what());
    return kExitBadInput;
  }
}
