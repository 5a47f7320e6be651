#pragma once
// The subcommands of the bluedart CLI, one per cmd_*.cpp.

#include <string>

#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/mesh.h"
#include "bluedart/core/point_set.h"
#include "bluedart/core/sampler.h"
#include "cli.h"

namespace bluedart::cli {

/// `bluedart sample INPUT -n N -o OUT [...]` (cmd_sample.cpp).
int run_sample(const Args& args);
/// `bluedart remesh INPUT -n N -o OUT [...]` (cmd_remesh.cpp).
int run_remesh(const Args& args);
/// `bluedart shapes`: lists the built-in shapes (cmd_sample.cpp).
int run_shapes(const Args& args);

/// Reads a mesh file or builds `builtin:NAME` at `resolution` (cmd_sample.cpp), with what the
/// file carries besides triangles when `read_attributes` (images decoded; a built-in shape has
/// none), images claiming more than `max_image_pixels` left undecoded, the file decoded on
/// `threads` threads (0: every core).
core::Result<core::io::LoadedMesh> load_input(
    const std::string& input, int resolution, bool read_attributes,
    std::size_t max_image_pixels = core::io::ReadOptions{}.max_image_pixels, unsigned threads = 0);
/// load_input's triangles only.
core::Result<core::TriangleMesh> load_input_mesh(const std::string& input, int resolution);

/// `bluedart analyze MESH POINTS... [--json OUT] [--svg OUT]`: spectral analysis of point
/// files on a mesh, one run per file, averaged (cmd_analyze.cpp).
int run_analyze(const Args& args);

/// Where the spectrum of `bluedart sample --spectrum K` goes (cmd_analyze.cpp).
struct SpectrumOutputs {
  std::string json_path;  ///< spectrum JSON; "-" = stdout; empty = none
  std::string svg_path;   ///< Figure-1 style SVG; empty = none
  std::string title;      ///< SVG title
};

/// For `bluedart sample ... --spectrum K [--svg OUT.svg]`: samples K runs with seeds
/// seed .. seed+K-1 (`first`, when given, is the run of `options.seed`, reused), analyzes them
/// (core::analyze, averaged), writes `outputs` and prints a one-line summary on stderr.
/// Returns an exit code (errors printed).
int run_sample_spectrum(const core::TriangleMesh& mesh, const core::SampleOptions& options,
                        int runs, const core::PointSet* first, const SpectrumOutputs& outputs);
/// `bluedart submit INPUT --server URL -n N -o OUT [...]` (cmd_remote.cpp).
int run_submit(const Args& args);
/// `bluedart status ID [--server URL]` (cmd_remote.cpp).
int run_status(const Args& args);
/// `bluedart cancel ID [--server URL]` (cmd_remote.cpp).
int run_cancel(const Args& args);
/// `bluedart jobs [--state S] [--limit N] [--cursor C]`: one page of the token's jobs
/// (cmd_remote.cpp).
int run_jobs(const Args& args);

}  // namespace bluedart::cli
