// `bluedart remesh`: the samples of `bluedart sample` as the vertices of a triangle mesh
// (core::remesh), with the samples' attributes on the vertices, written by extension.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/remesh/remesh.h"
#include "bluedart/proto/error.h"
#include "commands.h"
#include "report_json.h"
#include "sampling_flags.h"

namespace bluedart::cli {
namespace {

constexpr const char* kRemeshHelp =
    "usage: bluedart remesh INPUT -n N -o OUT.glb [options]\n"
    "\n"
    "Remeshes the surface of INPUT into a triangle mesh of about N vertices: blue-noise\n"
    "samples (the same as 'bluedart sample', features kept) connected by their restricted\n"
    "Delaunay triangulation on the surface, then Delaunay flips and optional smoothing.\n"
    "Corners stay vertices, creases chains of edges, boundaries boundaries.\n"
    "INPUT is a mesh file (OBJ, PLY, OFF, glTF/GLB, Draco .drc) or builtin:NAME.\n"
    "OUT is written by extension: .glb (TRIANGLES with NORMAL and the vertices' attributes),\n"
    ".ply (binary, the vertex properties of 'sample' and a face list), .obj (v, vn, vt),\n"
    ".off.\n"
    "\n"
    "options:\n"
    "  -n, --vertices N     number of vertices wanted (required; repairs may add a few)\n"
    "  -o, --output PATH    output file (required)\n"
    "  --flips K            Delaunay flip sweeps (default 20; range [0, 100]; 0: none)\n"
    "  --smooth K           tangential smoothing iterations, vertices kept on the surface\n"
    "                       and crease vertices on their crease (default 0; range [0, 50])\n"
    "  --no-hausdorff       skip the Hausdorff distance to the input in the report\n"
    "  --json               print the remesh report as one JSON object on stdout\n"
    "  --report PATH        write the remesh report as JSON to PATH\n"
    "%s"
    "  -h, --help           this text\n"
    "\n"
    "A summary line goes to stderr; progress too, when it is a terminal.\n"
    "exit codes: 0 ok, 1 usage, 2 bad input, 4 cannot write output\n";

struct RemeshCommand {
  std::string input;
  std::string output;
  core::io::Format output_format = core::io::Format::kUnknown;
  bool print_json = false;
  std::string report_path;
  SamplingFlags sampling;  // -n and the flags `sample` shares
  core::RemeshOptions options;
};

// Parses the arguments; returns an exit code on error or help.
std::optional<int> parse(const Args& args, RemeshCommand& command) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    auto value = [&]() -> std::optional<std::string> {
      if (i + 1 >= args.size()) {
        print_error(arg + " needs a value");
        return std::nullopt;
      }
      return args[++i];
    };
    // A count in [0, high] for `arg`, the error naming it.
    auto bounded = [&](unsigned long long high) -> std::optional<int> {
      auto text = value();
      if (!text) return std::nullopt;
      auto count = parse_count(arg, *text);
      if (!count) return std::nullopt;
      if (*count > high) {
        print_error(arg + " must be in [0, " + std::to_string(high) + "], got " + *text);
        return std::nullopt;
      }
      return static_cast<int>(*count);
    };
    switch (parse_sampling_flag(args, i, "--vertices", command.sampling)) {
      case FlagParse::kTaken: continue;
      case FlagParse::kBad: return kExitUsage;
      case FlagParse::kNotSampling: break;
    }
    if (arg == "-h" || arg == "--help") {
      std::printf(kRemeshHelp, kSamplingFlagsHelp);
      return kExitOk;
    } else if (arg == "-o" || arg == "--output") {
      auto text = value();
      if (!text) return kExitUsage;
      command.output = *text;
    } else if (arg == "--flips") {
      auto sweeps = bounded(100);
      if (!sweeps) return kExitUsage;
      command.options.flip_sweeps = *sweeps;
    } else if (arg == "--smooth") {
      auto iterations = bounded(50);
      if (!iterations) return kExitUsage;
      command.options.smoothing_iterations = *iterations;
    } else if (arg == "--no-hausdorff") {
      command.options.measure_hausdorff = false;
    } else if (arg == "--json") {
      command.print_json = true;
    } else if (arg == "--report") {
      auto text = value();
      if (!text) return kExitUsage;
      command.report_path = *text;
    } else if (!take_input_argument(arg, "remesh", command.input)) {
      return kExitUsage;
    }
  }
  if (command.input.empty()) {
    print_error("missing INPUT (a mesh file or builtin:NAME)");
    return kExitUsage;
  }
  if (!command.sampling.count) {
    print_error("missing -n N (the number of vertices)");
    return kExitUsage;
  }
  if (*command.sampling.count < 1) {
    print_error("-n must be at least 1 vertex, got 0");
    return kExitUsage;
  }
  if (command.output.empty()) {
    print_error("missing -o OUT (the output file)");
    return kExitUsage;
  }
  const std::string extension = std::filesystem::path(command.output).extension().string();
  command.output_format = core::io::format_from_extension(extension);
  if (command.output_format != core::io::Format::kGlb &&
      command.output_format != core::io::Format::kPly &&
      command.output_format != core::io::Format::kObj &&
      command.output_format != core::io::Format::kOff) {
    print_error("-o '" + command.output + "': cannot write a mesh as '" +
                (extension.empty() ? std::string("(no extension)") : extension) +
                "'; use .glb, .ply, .obj or .off");
    return kExitUsage;
  }
  command.sampling.options.target_count = *command.sampling.count;
  command.options.sampling = command.sampling.options;
  if (auto valid = core::validate(command.options); !valid) {
    print_error(valid.error().message);
    return kExitUsage;
  }
  return std::nullopt;
}

// `value` with `decimals` digits after the point ("31.3"), for the summary.
std::string fixed(double value, int decimals) {
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}

// Three significant digits ("0.0123"), for figures that span decades.
std::string significant(double value) {
  char text[64];
  std::snprintf(text, sizeof text, "%.3g", value);
  return text;
}

}  // namespace

int run_remesh(const Args& args) {
  RemeshCommand command;
  if (auto exit = parse(args, command)) return *exit;

  auto loaded = load_sampling_input(command.input, command.sampling);
  if (!loaded) {
    print_error(loaded.error().message);
    return exit_code_for(loaded.error());
  }
  const bool show_progress = stderr_is_terminal();
  if (show_progress) {
    command.options.sampling.progress = [](const core::Progress& progress) {
      draw_progress(core::to_string(progress.stage), progress.fraction);
      return true;
    };
  }
  auto result = core::remesh(loaded->mesh, command.options);
  if (show_progress) end_progress();
  if (!result) {
    print_error(command.input + ": " + with_limit_flag(result.error()));
    return exit_code_for(result.error());
  }
  // The vertices carry the samples' record: the attribute stage runs on them as on points.
  auto transferred = transfer_sample_attributes(*loaded, command.sampling, result->mesh.vertices);
  if (!transferred) {
    print_error(command.input + ": " + transferred.error().message);
    return exit_code_for(transferred.error());
  }
  const core::RemeshReport& report = result->report;
  core::io::Metadata metadata =
      sampling_metadata(command.sampling, report.sampling, *transferred, *loaded);
  metadata["flip_sweeps"] = std::to_string(command.options.flip_sweeps);
  metadata["smoothing_iterations"] = std::to_string(command.options.smoothing_iterations);
  if (auto written =
          core::io::write_mesh_file(result->mesh, command.output, command.output_format, metadata);
      !written) {
    print_error(written.error().message);
    return written.error().code == core::ErrorCode::kIoError ? kExitCannotWrite
                                                             : exit_code_for(written.error());
  }

  nlohmann::json json = remesh_report_to_json(report);
  json["input"] = command.input;
  json["output"] = command.output;
  json["attributes"] = attribute_report_to_json(*transferred);
  if (!command.report_path.empty()) {
    std::ofstream file(command.report_path, std::ios::binary);
    file << proto::to_text(json) << '\n';
    if (!file.flush()) {
      print_error("--report '" + command.report_path + "': cannot write");
      return kExitCannotWrite;
    }
  }
  if (command.print_json) std::cout << proto::to_text(json) << std::endl;

  const std::size_t angles = 3 * report.face_count;
  const double below_30_percent =
      angles == 0 ? 0.0 : 100.0 * static_cast<double>(report.angles_below_30) / angles;
  const std::string hausdorff =
      command.options.measure_hausdorff
          ? significant(100.0 * report.hausdorff_over_diagonal) + "% of the diagonal"
          : std::string("not measured");
  // More than one round: the repairs' vertices were taken off the samples (remesh.h).
  const std::string rounds = report.count_rounds > 1
                                 ? "; " + std::to_string(report.count_rounds) + " count rounds (" +
                                       std::to_string(report.sampling.requested_count) + " samples)"
                                 : std::string();
  // Out of the tolerance after the rounds: the repairs of this input need more vertices than
  // the rounds could take off the samples (remesh.h).
  const core::SampleOptions& asked = command.options.sampling;
  const auto wanted = static_cast<long long>(asked.target_count);
  const long long allowed =
      asked.exact_count
          ? 0
          : std::max<long long>(1, static_cast<long long>(asked.count_tolerance * wanted));
  if (std::llabs(static_cast<long long>(report.vertex_count) - wanted) > allowed) {
    std::fprintf(stderr,
                 "bluedart: note: %zu vertices where %lld were asked (%s): the repairs of this "
                 "input (parts too small or thin for the spacing) add more than the count rounds "
                 "could take off the samples; it needs at least %zu (its components)\n",
                 report.vertex_count, wanted, asked.exact_count ? "exactly" : "within tolerance",
                 report.vertex_floor);
  }
  std::fprintf(stderr,
               "bluedart: %zu vertices (%llu asked), %zu faces; min angle %s deg, %s%% of angles "
               "< 30 deg; Hausdorff %s; repairs: %zu added vertices, %zu dropped triangles, "
               "%zu filled holes%s; %.0f ms; wrote %s\n",
               report.vertex_count, *command.sampling.count, report.face_count,
               fixed(report.min_angle_degrees, 1).c_str(), fixed(below_30_percent, 2).c_str(),
               hausdorff.c_str(), report.added_vertices, report.dropped_triangles,
               report.filled_holes, rounds.c_str(), report.total_ms, command.output.c_str());
  return kExitOk;
}

}  // namespace bluedart::cli
