// `bluedart sample`: local sampling of a mesh file or a built-in shape.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "bluedart/core/attributes/attribute_transfer.h"
#include "bluedart/core/io/mesh_io.h"
#include "bluedart/core/mesh/shapes.h"
#include "bluedart/core/sampler.h"
#include "bluedart/proto/error.h"
#include "bluedart/server/attribute_wire.h"
#include "commands.h"
#include "report_json.h"
#include "sampling_flags.h"

namespace bluedart::cli {
namespace {

constexpr const char* kSampleHelp =
    "usage: bluedart sample INPUT -n N -o OUT.ply [options]\n"
    "\n"
    "Resamples the surface of INPUT into N blue-noise points, keeping sharp features.\n"
    "INPUT is a mesh file (OBJ, PLY, OFF, glTF/GLB, Draco .drc; the format is read from the\n"
    "bytes) or builtin:NAME (see 'bluedart shapes').\n"
    "OUT is written by extension: .ply (x y z nx ny nz class radius), .glb, .drc, .xyz\n"
    "(positions and normals only: no attributes).\n"
    "\n"
    "options:\n"
    "  -n, --samples N      number of samples wanted (required; 1..10000000)\n"
    "  -o, --output PATH    output file (required)\n"
    "%s"
    "  --json               print the run report as one JSON object on stdout\n"
    "  --spectrum K         also sample K runs (seeds S..S+K-1) and analyze them, averaged\n"
    "  --svg OUT.svg        with --spectrum: the power spectrum, RAPS and anisotropy plot\n"
    "  --spectrum-json OUT  with --spectrum: the spectrum report as JSON ('-' for stdout)\n"
    "  -h, --help           this text\n"
    "\n"
    "Progress goes to stderr when it is a terminal.\n"
    "exit codes: 0 ok, 1 usage, 2 bad input, 4 cannot write output\n";

struct SampleCommand {
  std::string input;
  std::string output;
  bool print_json = false;
  int spectrum_runs = 0;
  std::string svg_path;
  std::string spectrum_json_path;
  SamplingFlags sampling;  // -n and the flags `remesh` shares
};

// Parses the arguments; returns an exit code on error or help.
std::optional<int> parse(const Args& args, SampleCommand& command) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    auto value = [&](std::string_view name) -> std::optional<std::string> {
      if (i + 1 >= args.size()) {
        print_error(std::string(name) + " needs a value");
        return std::nullopt;
      }
      return args[++i];
    };
    switch (parse_sampling_flag(args, i, "--samples", command.sampling)) {
      case FlagParse::kTaken: continue;
      case FlagParse::kBad: return kExitUsage;
      case FlagParse::kNotSampling: break;
    }
    if (arg == "-h" || arg == "--help") {
      std::printf(kSampleHelp, kSamplingFlagsHelp);
      return kExitOk;
    } else if (arg == "-o" || arg == "--output") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      command.output = *text;
    } else if (arg == "--spectrum") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      auto runs = parse_count(arg, *text);
      if (!runs) return kExitUsage;
      if (*runs < 1 || *runs > 64) {
        print_error("--spectrum expects a number of runs in [1, 64], got " + *text);
        return kExitUsage;
      }
      command.spectrum_runs = static_cast<int>(*runs);
    } else if (arg == "--svg") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      command.svg_path = *text;
    } else if (arg == "--spectrum-json") {
      auto text = value(arg);
      if (!text) return kExitUsage;
      command.spectrum_json_path = *text;
    } else if (arg == "--json") {
      command.print_json = true;
    } else if (!take_input_argument(arg, "sample", command.input)) {
      return kExitUsage;
    }
  }
  if (command.input.empty()) {
    print_error("missing INPUT (a mesh file or builtin:NAME)");
    return kExitUsage;
  }
  if (!command.sampling.count) {
    print_error("missing -n N (the number of samples)");
    return kExitUsage;
  }
  if (command.output.empty()) {
    print_error("missing -o OUT (the output file)");
    return kExitUsage;
  }
  if (command.spectrum_runs == 0 &&
      (!command.svg_path.empty() || !command.spectrum_json_path.empty())) {
    print_error("--svg and --spectrum-json need --spectrum K");
    return kExitUsage;
  }
  if (command.print_json && command.spectrum_json_path == "-") {
    print_error("--json and --spectrum-json - would both write to stdout");
    return kExitUsage;
  }
  core::SampleOptions& options = command.sampling.options;
  options.target_count = *command.sampling.count;
  if (auto valid = core::validate(options); !valid) {
    print_error(valid.error().message);
    return kExitUsage;
  }
  return std::nullopt;
}

}  // namespace

core::Result<core::io::LoadedMesh> load_input(const std::string& input, int resolution,
                                              bool read_attributes, std::size_t max_image_pixels,
                                              unsigned threads) {
  constexpr std::string_view kBuiltin = "builtin:";
  if (input.starts_with(kBuiltin)) {
    auto shape = core::make_shape(std::string_view(input).substr(kBuiltin.size()), resolution);
    if (!shape) {
      return core::make_error(shape.error().code, input + ": " + shape.error().message);
    }
    core::io::LoadedMesh loaded;  // no attributes: a built-in shape's samples carry face only
    loaded.mesh = std::move(*shape);
    return loaded;
  }
  core::io::ReadOptions options;
  options.read_attributes = read_attributes;
  options.max_image_pixels = max_image_pixels;
  options.threads = threads;
  return core::io::read_mesh_file(input, options);  // its errors name the file
}

core::Result<core::TriangleMesh> load_input_mesh(const std::string& input, int resolution) {
  auto loaded = load_input(input, resolution, false);
  if (!loaded) return std::unexpected(loaded.error());
  return std::move(loaded->mesh);
}

int run_sample(const Args& args) {
  SampleCommand command;
  if (auto exit = parse(args, command)) return *exit;

  const core::io::Format output_format =
      core::io::format_from_extension(std::filesystem::path(command.output).extension().string());
  if (output_format != core::io::Format::kPly && output_format != core::io::Format::kGlb &&
      output_format != core::io::Format::kDraco && output_format != core::io::Format::kXyz) {
    print_error("cannot tell the output format of '" + command.output +
                "': use .ply, .glb, .drc or .xyz");
    return kExitUsage;
  }

  auto loaded = load_sampling_input(command.input, command.sampling);
  if (!loaded) {
    print_error(loaded.error().message);
    return exit_code_for(loaded.error());
  }
  const core::TriangleMesh* mesh = &loaded->mesh;
  core::SampleOptions& options = command.sampling.options;

  const bool show_progress = stderr_is_terminal();
  if (show_progress) {
    options.progress = [](const core::Progress& progress) {
      draw_progress(core::to_string(progress.stage), progress.fraction);
      return true;
    };
  }
  auto result = core::sample(*mesh, options);
  if (show_progress) end_progress();
  if (!result) {
    print_error(command.input + ": " + with_limit_flag(result.error()));
    return exit_code_for(result.error());
  }
  auto transferred = transfer_sample_attributes(*loaded, command.sampling, result->points);
  if (!transferred) {
    print_error(command.input + ": " + transferred.error().message);
    return exit_code_for(transferred.error());
  }
  const core::io::Metadata metadata =
      sampling_metadata(command.sampling, result->report, *transferred, *loaded);
  if (auto written =
          core::io::write_points_file(result->points, command.output, output_format, metadata);
      !written) {
    print_error(written.error().message);
    return kExitCannotWrite;
  }

  const core::SampleReport& report = result->report;
  if (command.print_json) {
    nlohmann::json json = report_to_json(report);
    json["input"] = command.input;
    json["output"] = command.output;
    json["attributes"] = attribute_report_to_json(*transferred);
    std::cout << proto::to_text(json) << std::endl;
  } else {
    std::fprintf(stderr,
                 "bluedart: %zu samples (%zu corner, %zu sharp, %zu smooth) of %zu requested "
                 "in %.0f ms, %d pass(es); wrote %s\n",
                 report.output_count, report.count_per_class[2], report.count_per_class[1],
                 report.count_per_class[0], report.requested_count, report.timings.total_ms,
                 report.passes, command.output.c_str());
  }
  if (command.spectrum_runs > 0) {
    SpectrumOutputs outputs;
    outputs.json_path = command.spectrum_json_path;
    outputs.svg_path = command.svg_path;
    outputs.title = command.input + ", " + std::to_string(report.output_count) + " samples, " +
                    std::to_string(command.spectrum_runs) + " run(s)";
    options.progress = {};
    return run_sample_spectrum(*mesh, options, command.spectrum_runs, &result->points, outputs);
  }
  return kExitOk;
}

int run_shapes(const Args& args) {
  if (!args.empty() && (args[0] == "-h" || args[0] == "--help")) {
    std::puts("usage: bluedart shapes\nLists the built-in shapes usable as builtin:NAME.");
    return kExitOk;
  }
  for (const std::string& name : core::shape_names()) std::puts(name.c_str());
  return kExitOk;
}

}  // namespace bluedart::cli
