// `bluedart analyze`: spectral analysis (paper section 4) of point sets on a mesh, and the
// `--spectrum K` helper of `bluedart sample`.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bluedart/core/analysis/spectrum.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/io/spectrum_svg.h"
#include "bluedart/core/sampler.h"
#include "bluedart/proto/error.h"
#include "bluedart/proto/spectrum.h"
#include "bluedart/server/spectrum_wire.h"
#include "commands.h"

namespace bluedart::cli {
namespace {

constexpr const char* kAnalyzeHelp =
    "usage: bluedart analyze MESH POINTS... [--json OUT.json] [--svg OUT.svg] [options]\n"
    "\n"
    "Measures how blue point sets on the surface of MESH are: power spectrum, RAPS and\n"
    "anisotropy by differential domain analysis with geodesic distances (Dijkstra on a\n"
    "dithered longest-edge bisection of MESH), and rho = d_min / d_max, mean nearest-neighbour\n"
    "distance,\n"
    "low-frequency energy, main peak, mean anisotropy, coverage ratio. Frequencies are in\n"
    "1/d_max, d_max = sqrt(2 |M| / (sqrt(3) n)). Each POINTS file (PLY, XYZ, OBJ, OFF vertices)\n"
    "is one run; runs are averaged. White noise gives RAPS 1 at every frequency.\n"
    "MESH is a mesh file or builtin:NAME (see 'bluedart shapes').\n"
    "\n"
    "options:\n"
    "  --json PATH          write the spectrum JSON to PATH ('-' = stdout; the default when\n"
    "                       no --svg is given)\n"
    "  --svg PATH           write the spectrum picture (Figure 1 of the paper) to PATH\n"
    "  --power              include the 2-D power grids in the JSON\n"
    "  --title TEXT         title of the SVG (default: the file names)\n"
    "  --grid N             frequency samples per axis, odd (default 129)\n"
    "  --max-frequency F    largest frequency, 1/d_max (default 3)\n"
    "  --radius R           neighbourhood radius, d_max (default 3)\n"
    "  --edges-per-dmax E   grid resolution of the geodesics, edges per d_max (default 5)\n"
    "  --seed S             dither seed (default 0)\n"
    "  --no-dither          cut points at edge midpoints (with --domain levels: the paper's\n"
    "                       Table 1, left)\n"
    "  --domain D           geodesic grid: bisected (default; longest-edge bisection, well-\n"
    "                       shaped faces whatever MESH's triangles) or levels (the paper's\n"
    "                       midpoint subdivision levels, which keep MESH's slivers and fans)\n"
    "  --plain-edges        Dijkstra on the mesh edges only (no unfolded edges)\n"
    "  --tolerance T        largest point-to-surface distance, fraction of the bounding-box\n"
    "                       diagonal (default 1e-4)\n"
    "  --resolution R       tessellation of builtin shapes (default 24)\n"
    "  --threads N          worker threads (default 0: every core; range [0, 1024]);\n"
    "                       the figures are the same bytes for any N\n"
    "  -h, --help           this text\n"
    "\n"
    "exit codes: 0 ok, 1 usage, 2 bad input, 4 cannot write output\n";

struct AnalyzeCommand {
  std::string mesh;
  std::vector<std::string> points;
  std::string json_path;
  std::string svg_path;
  std::string title;
  bool include_power = false;
  int resolution = 24;
  core::SpectrumOptions options;
};

std::optional<int> parse(const Args& args, AnalyzeCommand& command) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    auto value = [&]() -> std::optional<std::string> {
      if (i + 1 >= args.size()) {
        print_error(arg + " needs a value");
        return std::nullopt;
      }
      return args[++i];
    };
    auto number = [&]() -> std::optional<double> {
      auto text = value();
      if (!text) return std::nullopt;
      return parse_number(arg, *text);
    };
    auto count = [&]() -> std::optional<unsigned long long> {
      auto text = value();
      if (!text) return std::nullopt;
      return parse_count(arg, *text);
    };
    if (arg == "-h" || arg == "--help") {
      std::fputs(kAnalyzeHelp, stdout);
      return kExitOk;
    } else if (arg == "--json") {
      auto text = value();
      if (!text) return kExitUsage;
      command.json_path = *text;
    } else if (arg == "--svg") {
      auto text = value();
      if (!text) return kExitUsage;
      command.svg_path = *text;
    } else if (arg == "--title") {
      auto text = value();
      if (!text) return kExitUsage;
      command.title = *text;
    } else if (arg == "--power") {
      command.include_power = true;
    } else if (arg == "--grid") {
      auto grid = count();
      if (!grid) return kExitUsage;
      command.options.grid_size = int(std::min<unsigned long long>(*grid, 1u << 20));
    } else if (arg == "--max-frequency") {
      auto f = number();
      if (!f) return kExitUsage;
      command.options.max_frequency = *f;
    } else if (arg == "--radius") {
      auto r = number();
      if (!r) return kExitUsage;
      command.options.neighborhood_radius = *r;
    } else if (arg == "--edges-per-dmax") {
      auto e = number();
      if (!e) return kExitUsage;
      command.options.edges_per_dmax = *e;
    } else if (arg == "--seed") {
      auto seed = count();
      if (!seed) return kExitUsage;
      command.options.subdivision.seed = *seed;
    } else if (arg == "--no-dither") {
      command.options.subdivision.dithered = false;
    } else if (arg == "--plain-edges") {
      command.options.use_unfolded_edges = false;
    } else if (arg == "--domain") {
      auto text = value();
      if (!text) return kExitUsage;
      if (*text == "bisected") {
        command.options.domain = core::SpectrumDomain::kBisected;
      } else if (*text == "levels") {
        command.options.domain = core::SpectrumDomain::kSubdivisionLevels;
      } else {
        print_error("--domain must be bisected or levels, got '" + std::string(*text) + "'");
        return kExitUsage;
      }
    } else if (arg == "--tolerance") {
      auto t = number();
      if (!t) return kExitUsage;
      command.options.surface_tolerance = *t;
    } else if (arg == "--resolution") {
      auto r = count();
      if (!r) return kExitUsage;
      if (*r < 1 || *r > 512) {
        print_error("--resolution must be in [1, 512], got " + std::to_string(*r));
        return kExitUsage;
      }
      command.resolution = int(*r);
    } else if (arg == "--threads") {
      auto threads = count();
      if (!threads) return kExitUsage;
      if (*threads > 1024) {
        print_error("--threads must be in [0, 1024], got " + std::to_string(*threads));
        return kExitUsage;
      }
      command.options.threads = unsigned(*threads);
    } else if (!arg.empty() && arg[0] == '-' && arg != "-") {
      print_error("unknown option '" + arg + "' (see 'bluedart analyze --help')");
      return kExitUsage;
    } else if (command.mesh.empty()) {
      command.mesh = arg;
    } else {
      command.points.push_back(arg);
    }
  }
  if (command.mesh.empty()) {
    print_error("missing MESH (a mesh file or builtin:NAME)");
    return kExitUsage;
  }
  if (command.points.empty()) {
    print_error("missing POINTS (one or more point files, one run each)");
    return kExitUsage;
  }
  if (command.json_path.empty() && command.svg_path.empty()) command.json_path = "-";
  if (auto valid = core::validate(command.options); !valid) {
    print_error(valid.error().message);
    return kExitUsage;
  }
  return std::nullopt;
}

// Writes `text` to `path` ("-" = stdout). Returns false (error printed) when it cannot.
bool write_text(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text;
    std::cout.flush();
    return bool(std::cout);
  }
  std::ofstream file(path, std::ios::binary);
  file << text;
  file.close();
  if (!file) {
    print_error("cannot write '" + path + "'");
    return false;
  }
  return true;
}

void print_summary(const core::Spectrum& spectrum) {
  const core::SpectrumStats& stats = spectrum.average.stats;
  std::fprintf(stderr,
               "bluedart: %zu run(s), %zu points%s: rho %.3f, mean NN %.3f d_max, "
               "low-frequency energy %.3f, peak %.2f at %.2f/d_max, anisotropy %.1f dB, "
               "coverage %.2f (M_sub %zu vertices, %.0f + %.0f ms)\n",
               spectrum.runs.size(), stats.point_count, spectrum.runs.size() > 1 ? " (mean)" : "",
               stats.rho, stats.mean_nn_distance, stats.low_frequency_energy, stats.peak_height,
               stats.peak_frequency, stats.anisotropy_mean_db, stats.coverage_ratio,
               spectrum.report.sub_vertices, spectrum.report.setup_ms, spectrum.report.analysis_ms);
}

// Writes JSON and SVG; returns an exit code.
int write_outputs(const core::Spectrum& spectrum, const SpectrumOutputs& outputs,
                  bool include_power) {
  if (!outputs.json_path.empty()) {
    if (!write_text(
            outputs.json_path,
            proto::to_text(proto::to_json(server::to_wire(spectrum, include_power))) + "\n")) {
      return kExitCannotWrite;
    }
  }
  if (!outputs.svg_path.empty()) {
    core::io::SpectrumSvgOptions svg;
    svg.title = outputs.title;
    if (!write_text(outputs.svg_path, core::io::render_spectrum_svg(spectrum, svg))) {
      return kExitCannotWrite;
    }
  }
  return kExitOk;
}

std::function<bool(double)> progress_bar(const char* label) {
  if (!stderr_is_terminal()) return {};
  return [label](double fraction) {
    draw_progress(label, fraction);
    return true;
  };
}

}  // namespace

int run_analyze(const Args& args) {
  AnalyzeCommand command;
  if (auto exit = parse(args, command)) return *exit;

  auto mesh = load_input_mesh(command.mesh, command.resolution);
  if (!mesh) {
    print_error(mesh.error().message);
    return exit_code_for(mesh.error());
  }
  std::vector<core::PointSet> runs;
  for (const std::string& path : command.points) {
    auto points = core::io::read_points_file(path);
    if (!points) {
      print_error(points.error().message);  // names the file
      return exit_code_for(points.error());
    }
    runs.push_back(std::move(*points));
  }
  command.options.progress = progress_bar("analyze");
  auto spectrum = core::analyze(*mesh, runs, command.options);
  if (command.options.progress) end_progress();
  if (!spectrum) {
    // Name the file of a failing run ("run 2, point 17: ..." -> "b.ply: run 2, ...").
    std::string message = spectrum.error().message;
    if (message.rfind("run ", 0) == 0) {
      const std::size_t index = std::strtoul(message.c_str() + 4, nullptr, 10);
      if (index < command.points.size()) message = command.points[index] + ": " + message;
    }
    print_error(message);
    return exit_code_for(spectrum.error());
  }
  std::string title = command.title;
  if (title.empty()) {
    title =
        command.points.front() +
        (command.points.size() > 1 ? " (+" + std::to_string(command.points.size() - 1) + " runs)"
                                   : std::string()) +
        " on " + command.mesh;
  }
  print_summary(*spectrum);
  return write_outputs(*spectrum, {command.json_path, command.svg_path, title},
                       command.include_power);
}

int run_sample_spectrum(const core::TriangleMesh& mesh, const core::SampleOptions& options,
                        int runs, const core::PointSet* first, const SpectrumOutputs& outputs) {
  if (runs < 1 || runs > 64) {
    print_error("--spectrum expects a number of runs in [1, 64], got " + std::to_string(runs));
    return kExitUsage;
  }
  std::vector<core::PointSet> sets;
  for (int k = 0; k < runs; ++k) {
    if (k == 0 && first != nullptr) {
      sets.push_back(*first);
      continue;
    }
    core::SampleOptions run_options = options;
    run_options.seed = options.seed + std::uint64_t(k);
    run_options.progress = {};
    auto sampled = core::sample(mesh, run_options);
    if (!sampled) {
      print_error("spectrum run " + std::to_string(k) + " (seed " +
                  std::to_string(run_options.seed) + "): " + sampled.error().message);
      return exit_code_for(sampled.error());
    }
    sets.push_back(std::move(sampled->points));
  }
  core::SpectrumOptions spectrum_options;
  spectrum_options.progress = progress_bar("spectrum");
  auto spectrum = core::analyze(mesh, sets, spectrum_options);
  if (spectrum_options.progress) end_progress();
  if (!spectrum) {
    print_error(spectrum.error().message);
    return exit_code_for(spectrum.error());
  }
  print_summary(*spectrum);
  return write_outputs(*spectrum, outputs, false);
}

}  // namespace bluedart::cli
